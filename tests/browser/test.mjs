// Browser test of the demo page: serves dist/ on loopback and drives Debian's
// Chromium (headless, through playwright-core) on the WebGL2 and the WebGPU
// path. For each: the page reaches its first frame with no console or page
// error; the canvas is not blank; `casimir.state()` answers with the expected
// backend; loading the issue's Case II hash converges towards the major axis
// with H constant (gauss4, relative drift ≤ 1e-12); a malformed hash is named in
// the panel's messages and the run keeps going; a screenshot is saved to
// tests/browser/out/ and compared loosely (ImageMagick RMSE) with
// tests/browser/reference-<path>.png (UPDATE_SNAPSHOTS=1 rewrites it; a missing
// reference fails); 50 hostile hashes, each through setHash and through
// navigation, leave state() valid, the frames coming and no page error;
// `#cloud=20000` runs the cloud on the GPU path under WebGPU and the CPU path
// under WebGL2, and its settled fraction grows; #fates=on shows the fate map
// (its levels timed; 64×128 within a minute on WebGL2, the whole map to
// 512×1024 within seven on WebGPU, computed on the GPU path). Once, on the WebGL2 path, the
// page as people use it: on a 390×844 touch phone the panel is a drawer and the
// 3D view covers ≥ 60 % of the screen, a one-finger drag changes camera.yaw and
// a pinch lowers camera.distance, two fingers moved together pan
// (camera.target moves, yaw stays); on 820×1180 and 768×1024 touch tablets
// the layout is "tablet" with the views stacked over ≥ 60 % and the pointer
// coarse; exportFile("csv" | "json" | "png") each
// download a file that parses, exportFile("csv", 20 | "steps") holds that
// many rows, says so in its first line and keeps samples= in the link, and
// exportFile("csv", 0) is refused; every gallery link loads without notices;
// #system=lotka-volterra reports its stable equilibrium; #rn=heavy-top runs
// on R^6 with H and |Γ|² kept; colorScheme "dark"
// gives theme "dark" and theme=light overrides it.
// Each path fetches its own module only (the WebGPU build or the WebGL2 build)
// and its gzipped bytes stay within the limit (1.6 MB WebGPU, 2.5 MB WebGL2).
// Prints the time from navigation to first frame for each path.
import { spawn, execFileSync } from "node:child_process";
import { mkdirSync, existsSync, copyFileSync } from "node:fs";
import path from "node:path";
import { fileURLToPath } from "node:url";
import { chromium } from "playwright-core";
import { COMMON, PATHS, EXECUTABLE } from "./chromium.mjs";

const here = path.dirname(fileURLToPath(import.meta.url));
const root = path.resolve(here, "../..");
const outDir = path.join(here, "out");
mkdirSync(outDir, { recursive: true });
const port = 18000 + Math.floor(Math.random() * 2000);
const base = `http://127.0.0.1:${port}/`;
const CASE_II = "#case=II&inertia=4,1.5,1&x0=0.2,-0.1,0.15&m0=0.25&gain=1&integrator=gauss4&dt=0.05";
const RMSE_LIMIT = 0.12;
// The module each path downloads (served gzipped, as scripts/serve.py and any
// static host do) and the issue's limit on its bytes.
const MODULE = {
  webgpu: { file: "casimir_bg.wasm", limit: 1.6e6 },
  webgl2: { file: "casimir-webgl_bg.wasm", limit: 2.5e6 },
};

const server = spawn("python3", [path.join(root, "scripts/serve.py"), "--port", String(port), path.join(root, "dist")], { stdio: "inherit" });
const failures = [];
const check = (ok, what) => {
  console.log(`${ok ? "ok  " : "FAIL"} ${what}`);
  if (!ok) failures.push(what);
};
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

async function waitFor(page, fn, arg, timeout, what) {
  try {
    await page.waitForFunction(fn, arg, { timeout, polling: 200 });
    return true;
  } catch (_) {
    check(false, `${what} (timed out after ${timeout / 1000} s)`);
    return false;
  }
}

function uniqueColours(file) {
  return Number(execFileSync("convert", [file, "-format", "%k", "info:"]).toString().trim());
}

// The momentum view's part of a 1280 × 800 page (the panel is to its left,
// the body view to its right, the plots below).
const VIEW_3D = "560x460+350+40";

function crop(file, geometry, name) {
  const out = path.join(outDir, name);
  execFileSync("convert", [file, "-crop", geometry, "+repage", out]);
  return out;
}

function rmse(a, b) {
  try {
    execFileSync("compare", ["-metric", "RMSE", a, b, "null:"], { stdio: ["ignore", "ignore", "pipe"] });
    return 0;
  } catch (e) {
    const text = String(e.stderr);
    const m = text.match(/\(([\d.e+-]+)\)/);
    return m ? Number(m[1]) : 1;
  }
}

// 50 hostile hashes: Unicode, broken percent-escapes, values that overflow,
// 10 000-character values, 1 500 parts, runs that blow up or stall.
const HOSTILE = [
  "x0=%a\u00e9", "case=%🙂", "x0=%中,1,1", "case=中文", "x0=🙂,🙂,🙂", "case=I\u202e", "x0=\u0000,1,1",
  "%", "%%", "%zz", "x0=%2", "x0=1%2C2%2", "x0=%+4,1,1", "inertia=%", "%e9%e9=1", "case=%E2%82",
  "x0=1e308,1e308,1e308", "inertia=1e308,1e308,1e308", "inertia=4,1.5,1e-310", "case=III&m0=1e200",
  "case=I-C1&m0=1e200", "x0=1e155,0,0", "x0=1e100,0,0", "gain=1e308", "dt=1e308", "rtol=1e300",
  "atol=1e300", "rtol=1e-300", "x0=-1e308,1e308,-1e308", "m0=nan&case=III", "inertia=inf,1,1",
  "x0=" + "9".repeat(10000), "case=" + "I".repeat(10000), "k".repeat(10000) + "=1",
  "x0=" + "1,".repeat(5000) + "1", Array(1500).fill("a=1").join("&"), Array(1500).fill("x0=1,2,3").join("&"),
  Array(1500).fill("&").join(""), "=".repeat(3000), "integrator=rk4&dt=200", "integrator=rk4&dt=1e-17",
  "integrator=gauss4&dt=1e-9", "gain=1e10", "x0=1e5,0.2,0.175", "integrator=midpoint&dt=50",
  "case=III&m0=0.1&x0=0.5,0.1,-0.08", "inertia=1,1,1", "inertia=2,2,1&case=II", "inertia=1,2,4", "x0=0,0,0",
];

async function hostileHashes(page, name, errors) {
  check(HOSTILE.length === 50, `${name}: 50 hostile hashes`);
  let bad = [];
  for (const [i, h] of HOSTILE.entries()) {
    for (const how of ["setHash", "navigation"]) {
      const before = await page.evaluate(() => window.casimir.state().frames);
      if (how === "setHash") {
        await page.evaluate((text) => window.casimir.setHash(text), h);
      } else {
        await page.evaluate((text) => { location.hash = "#" + text; }, h);
      }
      // Valid state, and frames keep coming (a run paused by its own error
      // message draws on demand only, so there the message must be set).
      let ok = false;
      for (let k = 0; k < 60 && !ok; k++) {
        await sleep(50);
        try {
          ok = await page.evaluate((n) => {
            const s = window.casimir.state();
            return !!s && typeof s.t === "number" && Number.isFinite(s.t) && Array.isArray(s.notices) &&
              s.notices.length <= 8 && s.x.every(Number.isFinite) && (s.frames > n + 1 || typeof s.error === "string");
          }, before);
        } catch (e) {
          bad.push(`#${i} via ${how}: ${String(e).slice(0, 120)}`);
          break;
        }
      }
      if (!ok) bad.push(`#${i} via ${how}`);
    }
  }
  check(bad.length === 0, `${name}: after each hostile hash (setHash and navigation) state() is valid and frames keep coming${bad.length ? ": " + bad.join(", ") : ""}`);
  const relevant = errors.filter((e) => !/favicon/.test(e));
  check(relevant.length === 0, `${name}: 0 page errors after the hostile hashes${relevant.length ? ": " + relevant.slice(0, 3).join(" | ") : ""}`);
}

async function runPath(name) {
  console.log(`\n== ${name}`);
  const browser = await chromium.launch({
    executablePath: EXECUTABLE,
    headless: true,
    args: [...COMMON, ...PATHS[name]],
  });
  const page = await browser.newPage({ viewport: { width: 1280, height: 800 }, deviceScaleFactor: 1 });
  const errors = [];
  const foreign = [];
  page.on("console", (m) => { if (m.type() === "error") errors.push(m.text()); });
  page.on("pageerror", (e) => errors.push(String(e)));
  page.on("request", (r) => { if (!r.url().startsWith(base) && !r.url().startsWith("data:")) foreign.push(r.url()); });
  // Every module the page fetches, with the bytes that came over the wire.
  // The response's Content-Length is the body as sent (gzipped where the
  // server sends it so); Playwright's "requestfinished" did not always come.
  const modules = [];
  page.on("response", (r) => {
    if (!r.url().endsWith(".wasm")) return;
    const headers = r.headers();
    modules.push({ file: path.basename(r.url()), bytes: Number(headers["content-length"]), encoding: headers["content-encoding"] || "none" });
  });
  try {
    await page.goto(base, { waitUntil: "load" });
    if (!(await waitFor(page, () => window.casimir && window.casimir.state() && window.casimir.state().frames > 2, null, 180000, `${name}: first frame`))) {
      const msg = await page.evaluate(() => window.casimirError || "");
      if (msg) console.log(`   page says: ${msg}`);
      return;
    }
    const firstFrame = await page.evaluate(() => window.casimir.firstFrameMs);
    const timings = await page.evaluate(() => window.casimir.timings);
    console.log(`   navigation to first frame: ${Math.round(firstFrame)} ms (${Object.entries(timings).map(([k, v]) => `${k} ${v}`).join(", ")})`);
    // The download: one module, of this path's backend, within its limit.
    const want = MODULE[name];
    const got = modules;
    const fetched = got.map((m) => `${m.file} ${(m.bytes / 1e6).toFixed(2)} MB, ${m.encoding}`).join(", ");
    check(got.length === 1 && got[0].file === want.file && got[0].bytes <= want.limit,
      `${name}: fetches ${want.file} only, ≤ ${want.limit / 1e6} MB over the wire (${fetched})`);
    const state = await page.evaluate(() => window.casimir.state());
    check(state && typeof state.t === "number" && state.x.length === 3 && state.inertia.length === 3 &&
      typeof state.H === "number" && typeof state.frames === "number", `${name}: casimir.state() answers`);
    check(state.backend === name, `${name}: backend is ${name} (got ${state.backend})`);
    check(state.case === "I", `${name}: the default page runs the paper's Case I`);
    // Let the first frames settle (fonts, the 3D texture) before the picture.
    await waitFor(page, () => window.casimir.state().frames > 10, null, 60000, `${name}: ten frames`);
    const shot = path.join(outDir, `${name}.png`);
    await page.screenshot({ path: shot });
    const colours = uniqueColours(shot);
    check(colours > 500, `${name}: the canvas is not blank (${colours} colours)`);
    const reference = path.join(here, `reference-${name}.png`);
    if (process.env.UPDATE_SNAPSHOTS) {
      copyFileSync(shot, reference);
      console.log(`   wrote ${path.relative(root, reference)}`);
    } else if (!existsSync(reference)) {
      // A missing reference is a failure, never a pass.
      check(false, `${name}: no reference ${path.relative(root, reference)} (run with UPDATE_SNAPSHOTS=1 to create it)`);
    } else {
      const e = rmse(reference, shot);
      check(e <= RMSE_LIMIT, `${name}: screenshot matches the reference loosely (RMSE ${e.toFixed(3)} ≤ ${RMSE_LIMIT})`);
      // The whole page's RMSE and colours would pass a blank 3D view beside a
      // drawn panel: the momentum view alone (the ellipsoid, the sphere, the
      // trail) must be drawn and match the reference's.
      const view = crop(shot, VIEW_3D, `${name}-view.png`);
      const viewColours = uniqueColours(view);
      const ev = rmse(crop(reference, VIEW_3D, `${name}-view-reference.png`), view);
      check(viewColours > 1000 && ev <= RMSE_LIMIT,
        `${name}: the momentum view is drawn (${viewColours} colours) and matches the reference's (RMSE ${ev.toFixed(3)} ≤ ${RMSE_LIMIT})`);
    }

    // The issue's Case II link: towards the major axis, H constant.
    await page.evaluate((h) => window.casimir.setHash(h), CASE_II);
    const s0 = await page.evaluate(() => window.casimir.state());
    // One frame may pass before the state is read: at most 0.1 s × 10 t/s.
    check(s0.case === "II" && s0.integrator === "gauss4" && s0.t <= 1.0 + 1e-9, `${name}: setHash applies the Case II link (t = ${s0.t})`);
    await waitFor(page, () => window.casimir.state().t > 75, null, 120000, `${name}: Case II reaches t = 75`);
    const sHalf = await page.evaluate(() => window.casimir.state());
    await waitFor(page, () => window.casimir.state().t > 150, null, 120000, `${name}: Case II reaches t = 150`);
    const s1 = await page.evaluate(() => window.casimir.state());
    const limit = Math.sqrt(2 * 4 * s1.H0);
    const dist = (s) => Math.hypot(s.x[0] - limit, s.x[1], s.x[2]);
    const [d0, dHalf, d1] = [dist(s0), dist(sHalf), dist(s1)];
    console.log(`   Case II: |x − (√(2I₁H), 0, 0)| ${d0.toExponential(2)} (t = ${s0.t.toFixed(1)}) → ${dHalf.toExponential(2)} (t = ${sHalf.t.toFixed(1)}) → ${d1.toExponential(2)} (t = ${s1.t.toFixed(1)})`);
    check(dHalf < d0 && d1 < 0.5 * dHalf && d1 < 0.1 * d0, `${name}: Case II converges towards the major axis`);
    const drift = Math.abs(s1.H - s1.H0) / s1.H0;
    check(drift <= 1e-12, `${name}: H constant with gauss4 (relative drift ${drift.toExponential(2)})`);
    const url = page.url();
    check(url.includes("case=II") && url.includes("integrator=gauss4"), `${name}: the URL hash is rewritten (${url.slice(base.length)})`);

    // A malformed hash: named in the panel's messages, the run keeps going.
    await page.evaluate(() => window.casimir.setHash("#case=II&inertia=4,oops,1&x0=0.2,-0.1,0.15"));
    const m0 = await page.evaluate(() => window.casimir.state());
    check(m0.notices.some((n) => n.includes("inertia")), `${name}: the malformed part is named (${m0.notices.join(" | ")})`);
    check(m0.case === "II" && m0.inertia[1] === 1.5, `${name}: the rest applies, the bad part falls back to its default`);
    await sleep(1500);
    const m1 = await page.evaluate(() => window.casimir.state());
    check(m1.frames > m0.frames && m1.t > m0.t, `${name}: still running after the malformed hash`);
    // The cloud: the GPU path where the adapter computes (WebGPU), the CPU
    // path on WebGL2; the fraction settled grows.
    await page.evaluate(() => window.casimir.setHash("#case=I&inertia=4,1.5,1&x0=-0.1,0.2,0.175&cloud=20000"));
    const wantPath = name === "webgpu" ? "gpu" : "cpu";
    await waitFor(page, () => { const c = window.casimir.state().cloud; return c && c.t > 20; }, null, 120000, `${name}: the cloud reaches t = 20`);
    const c0 = await page.evaluate(() => window.casimir.state().cloud);
    check(c0 && c0.path === wantPath && c0.n > 0, `${name}: #cloud=20000 runs on the ${wantPath} path (${JSON.stringify(c0)})`);
    check(!c0 || c0.path === "cpu" || c0.n === 20000, `${name}: the GPU path keeps all 20 000 particles`);
    // On a CPU WebGL2 (SwiftShader) a frame with the cloud can take 0.5 s.
    // With 15 ms of cloud work a frame the cloud's clock ran at ~0.65 t/s
    // there (a 2-core machine) and took 380 s to pass t ≈ 180, where 5 % has
    // settled; a slow frame now lends the cloud a quarter of its time
    // (cloud::CPU_FRAME_SHARE). The wait allows 8 minutes all the same.
    const settleStart = Date.now();
    await waitFor(page, (s) => { const c = window.casimir.state().cloud; return c && c.settled > s + 0.05; }, c0 ? c0.settled : 0, 480000, `${name}: the settled fraction grows`);
    console.log(`   the settled fraction grew by 5 points in ${((Date.now() - settleStart) / 1000).toFixed(0)} s`);
    const c1 = await page.evaluate(() => window.casimir.state().cloud);
    console.log(`   cloud (${c1.path}, n = ${c1.n}${c1.capped_from ? ", capped from " + c1.capped_from : ""}): settled ${(100 * c0.settled).toFixed(1)} % at t = ${c0.t.toFixed(1)} → ${(100 * c1.settled).toFixed(1)} % at t = ${c1.t.toFixed(1)}, ${JSON.stringify(c1.fractions)}`);
    // A start that lies near the middle axis's stable manifold may come
    // within the settle tolerance of that saddle (one particle of 19 200 did
    // under a capped CPU cloud): at most 0.1 % elsewhere than the minor axis.
    const elsewhere = Object.entries(c1.fractions).filter(([k]) => k !== "+3" && k !== "-3").reduce((a, [, f]) => a + f, 0);
    check(c1.settled > c0.settled && elsewhere <= 1e-3 && (c1.fractions["+3"] || 0) + (c1.fractions["-3"] || 0) > 0.04, `${name}: the cloud settles on the minor axis ends (elsewhere ${(100 * elsewhere).toFixed(3)} %)`);
    check(page.url().includes("cloud=20000"), `${name}: the URL keeps the cloud`);
    // A typed system's cloud takes the same path: on WebGPU its formulas
    // compiled to WGSL; its particles settle on the stable equilibrium.
    await page.evaluate(() => window.casimir.setHash("#system=lotka-volterra&cloud=2000&seed=ball:0.3"));
    await waitFor(page, () => { const c = window.casimir.state().cloud; return c && c.t > 2; }, null, 120000, `${name}: the typed cloud runs`);
    const t0 = await page.evaluate(() => window.casimir.state().cloud);
    check(t0 && t0.path === wantPath && t0.n > 0, `${name}: a typed system's cloud runs on the ${wantPath} path (${JSON.stringify(t0)})`);
    console.log(`   typed cloud (${t0.path}, n = ${t0.n}${t0.capped_from ? ", capped from " + t0.capped_from : ""})`);
    if (wantPath === "gpu") {
      await waitFor(page, () => { const c = window.casimir.state().cloud; return c && c.settled > 0.5; }, null, 180000, `${name}: the typed cloud settles on the GPU`);
      const t1 = await page.evaluate(() => window.casimir.state().cloud);
      console.log(`   typed cloud (gpu, n = ${t1.n}): settled ${(100 * t1.settled).toFixed(1)} % at t = ${t1.t.toFixed(1)}`);
    }
    // A system on ℝⁿ's cloud takes the same path: on WebGPU its formulas
    // and field compiled to WGSL (the browser's own WGSL compiler takes the
    // generated shader); on WebGL2 the CPU, capped to the machine.
    await page.evaluate(() => window.casimir.setHash("#rn=heavy-top&cloud=2000&seed=ball:0.3"));
    await waitFor(page, () => { const c = window.casimir.state().cloud; return c && c.t > 2; }, null, 120000, `${name}: the R^n cloud runs`);
    const r0 = await page.evaluate(() => window.casimir.state().cloud);
    check(r0 && r0.path === wantPath && r0.n > 0 && !r0.gpu_refused, `${name}: a system on R^n's cloud runs on the ${wantPath} path (${JSON.stringify(r0)})`);
    console.log(`   R^n cloud (${r0.path}, n = ${r0.n}${r0.capped_from ? ", capped from " + r0.capped_from : ""}) at t = ${r0.t.toFixed(1)}: ${JSON.stringify(r0.fractions)}`);
    // The fate map from the link: each level shown as it completes, timed.
    // With FATE_MAP_WAIT_S the levels are followed that long (or to the end).
    await page.evaluate(() => window.casimir.setHash("#case=I&fates=on"));
    const fateStart = Date.now();
    const levels = [];
    let stopped = null;
    // On WebGPU the levels go to the GPU as batches (here SwiftShader,
    // compute emulated on the CPU), each ending when all its starts have
    // settled: the whole map, to 512×1024, took 62 s here (tests/browser/
    // fate_map.mjs), and the check asks for it within 7 minutes. On WebGL2
    // the CPU classifies a slice per frame: 64×128 within a minute.
    const wantLevel = name === "webgpu" ? "512×1024" : "64×128";
    const waitS = Number(process.env.FATE_MAP_WAIT_S || (name === "webgpu" ? 420 : 60));
    while ((Date.now() - fateStart) / 1000 < waitS) {
      const f = await page.evaluate(() => window.casimir.state().fate_map);
      const key = f.done ? f.done.join("×") : null;
      if (key && !levels.find((l) => l.key === key)) levels.push({ key, s: (Date.now() - fateStart) / 1000 });
      stopped = f.stopped;
      if (f.finished || f.stopped || (!process.env.FATE_MAP_WAIT_S && levels.some((l) => l.key === wantLevel))) break;
      await sleep(500);
    }
    console.log(`   fate map levels: ${levels.map((l) => `${l.key} at ${l.s.toFixed(1)} s`).join(", ")}`);
    check(levels.some((l) => l.key === wantLevel), `${name}: #fates=on shows the fate map, ${wantLevel} within ${waitS} s (${levels.map((l) => l.key).join(", ")}${stopped ? "; " + stopped : ""})`);
    check(page.url().includes("fates=on"), `${name}: the URL keeps fates=on`);
    const fm = await page.evaluate(() => window.casimir.state().fate_map);
    check(fm.path === wantPath && !fm.gpu_error, `${name}: the fate map is computed on the ${wantPath} path (${fm.path}${fm.gpu_error ? ", " + fm.gpu_error : ""})`);
    // Theorem 3.4's certified caps about both minor ends, each bounded at a
    // middle-axis end and smaller than its measured basin.
    const certified = (await page.evaluate(() => window.casimir.state().fate_map)).certified || [];
    console.log(`   certified: ${certified.map((c) => `${c.fate} C < ${c.casimir_bound.toFixed(6)} through ${c.through}, ${(100 * c.fraction).toFixed(1)} % (basin ${(100 * c.basin).toFixed(1)} %)`).join("; ")}`);
    check(certified.length === 2 && certified.every((c) => /^[+-]2$/.test(c.through) && c.fraction > 0.05 && c.fraction < c.basin), `${name}: the fate map reports Theorem 3.4's two certified caps`);
    await page.evaluate(() => window.casimir.setHash("#case=I"));
    check((await page.evaluate(() => window.casimir.state().cloud)) === null, `${name}: a hash without cloud removes it`);
    await hostileHashes(page, name, errors);
    check(foreign.length === 0, `${name}: no request leaves the page's origin ${foreign.join(" ")}`);
    const relevant = errors.filter((e) => !/favicon/.test(e));
    check(relevant.length === 0, `${name}: no console or page error${relevant.length ? ": " + relevant.join(" | ") : ""}`);
  } finally {
    await browser.close();
  }
}

// The page as people use it (once, on the WebGL2 path): a 390×844 phone with
// touch, exports, the dark theme, every gallery link, a custom system.
async function asPeopleUseIt() {
  const name = "webgl2";
  console.log(`\n== the page as people use it (${name})`);
  const browser = await chromium.launch({
    executablePath: EXECUTABLE,
    headless: true,
    args: [...COMMON, ...PATHS[name]],
  });
  const errors = [];
  const watch = (page) => {
    page.on("console", (m) => { if (m.type() === "error") errors.push(m.text()); });
    page.on("pageerror", (e) => errors.push(String(e)));
  };
  const ready = (page, what) => waitFor(page, () => window.casimir && window.casimir.state() && window.casimir.state().frames > 5, null, 180000, what);
  try {
    // A phone: the 3D view covers most of the screen; one finger orbits, two pinch.
    const phone = await browser.newContext({ viewport: { width: 390, height: 844 }, deviceScaleFactor: 2, isMobile: true, hasTouch: true });
    const page = await phone.newPage();
    watch(page);
    await page.goto(base, { waitUntil: "load" });
    if (!(await ready(page, "phone: first frames"))) return;
    const s = await page.evaluate(() => window.casimir.state());
    const [w, h] = s.layout.view;
    const share = (w * h) / (390 * 844);
    check(s.layout.panel === "drawer", `phone: the panel is a drawer (${s.layout.panel})`);
    check(share >= 0.6, `phone: the 3D view covers ${(100 * share).toFixed(0)} % of the screen (≥ 60 %)`);
    const cdp = await phone.newCDPSession(page);
    const touch = (type, points) => cdp.send("Input.dispatchTouchEvent", { type, touchPoints: points.map(([x, y], id) => ({ x, y, id })) });
    const yaw0 = s.camera.yaw;
    await touch("touchStart", [[195, 420]]);
    for (let i = 1; i <= 8; i++) { await touch("touchMove", [[195 + 12 * i, 420]]); await sleep(30); }
    await touch("touchEnd", []);
    await sleep(300);
    const yaw1 = (await page.evaluate(() => window.casimir.state().camera)).yaw;
    check(Math.abs(yaw1 - yaw0) > 0.05, `phone: a one-finger drag changes camera.yaw (${yaw0.toFixed(3)} → ${yaw1.toFixed(3)})`);
    const d0 = (await page.evaluate(() => window.casimir.state().camera)).distance;
    await touch("touchStart", [[150, 420], [240, 420]]);
    for (let i = 1; i <= 8; i++) { await touch("touchMove", [[150 - 10 * i, 420], [240 + 10 * i, 420]]); await sleep(30); }
    await touch("touchEnd", []);
    await sleep(300);
    const d1 = (await page.evaluate(() => window.casimir.state().camera)).distance;
    check(d1 < d0, `phone: a pinch lowers camera.distance (${d0.toFixed(3)} → ${d1.toFixed(3)})`);
    // Two fingers moved together pan: the target moves, the orbit stays.
    const c0 = await page.evaluate(() => window.casimir.state().camera);
    await touch("touchStart", [[150, 420], [240, 420]]);
    for (let i = 1; i <= 8; i++) { await touch("touchMove", [[150 + 10 * i, 420 + 6 * i], [240 + 10 * i, 420 + 6 * i]]); await sleep(30); }
    await touch("touchEnd", []);
    await sleep(300);
    const c1 = await page.evaluate(() => window.casimir.state().camera);
    const moved = Math.hypot(...c1.target.map((v, k) => v - c0.target[k]));
    check(moved > 0.05 && Math.abs(c1.yaw - c0.yaw) < 1e-6, `phone: two fingers moved together pan (target moved ${moved.toFixed(3)}, yaw ${c0.yaw.toFixed(3)} → ${c1.yaw.toFixed(3)})`);
    await phone.close();

    // Tablets in portrait: the views stacked over ≥ 60 % of the screen, the
    // panel a drawer, the pointer coarse (touch-sized controls).
    for (const [tw, th] of [[820, 1180], [768, 1024]]) {
      const tablet = await browser.newContext({ viewport: { width: tw, height: th }, deviceScaleFactor: 2, isMobile: true, hasTouch: true });
      const tpage = await tablet.newPage();
      watch(tpage);
      await tpage.goto(base, { waitUntil: "load" });
      if (!(await ready(tpage, `tablet ${tw}×${th}: first frames`))) return;
      const ts = await tpage.evaluate(() => window.casimir.state());
      const [vw, vh] = ts.layout.view;
      const tshare = (vw * vh) / (tw * th);
      check(ts.layout.mode === "tablet" && ts.layout.views === "stacked" && ts.layout.panel === "drawer",
        `tablet ${tw}×${th}: the stacked layout (${JSON.stringify(ts.layout)})`);
      check(tshare >= 0.6, `tablet ${tw}×${th}: the 3D views cover ${(100 * tshare).toFixed(0)} % of the screen (≥ 60 %)`);
      check(ts.layout.coarse_pointer === true, `tablet ${tw}×${th}: the pointer is coarse (touch-sized controls)`);
      await tablet.close();
    }

    // Exports on a desktop-sized page: each a download that parses.
    const desk = await browser.newContext({ viewport: { width: 1280, height: 800 }, acceptDownloads: true });
    const dpage = await desk.newPage();
    watch(dpage);
    await dpage.goto(base + "#case=I&inertia=4,1.5,1&x0=-0.1,0.2,0.175", { waitUntil: "load" });
    if (!(await ready(dpage, "desktop: first frames"))) return;
    await waitFor(dpage, () => window.casimir.state().t > 3, null, 60000, "desktop: t > 3");
    for (const kind of ["csv", "json", "png"]) {
      const [download] = await Promise.all([
        dpage.waitForEvent("download", { timeout: 30000 }),
        dpage.evaluate((k) => window.casimir.exportFile(k), kind),
      ]);
      const file = path.join(outDir, download.suggestedFilename());
      await download.saveAs(file);
      const bytes = (await import("node:fs")).readFileSync(file);
      let ok = false;
      if (kind === "csv") {
        const lines = bytes.toString().trim().split("\n");
        ok = lines[0] === "t,x1,x2,x3,H,C0,C,L,q0,q1,q2,q3" && lines.length > 4 && lines[1].split(",").length === 12 && /-1-per-unit\.csv$/.test(download.suggestedFilename());
      } else if (kind === "json") {
        const doc = JSON.parse(bytes.toString());
        ok = doc.case === "I" && Array.isArray(doc.samples) && doc.samples.length > 3;
      } else {
        ok = bytes.subarray(0, 8).toString("hex") === "89504e470d0a1a0a" && uniqueColours(file) > 200;
      }
      check(ok && /^casimir-case-I-t\d+(-1-per-unit)?\.(csv|json|png)$/.test(download.suggestedFilename()), `exportFile("${kind}") downloads ${download.suggestedFilename()} (${bytes.length} bytes) that parses`);
    }
    // The export's sampling: 20 rows per time unit, then every step, each
    // remembered in the link and said in the file's name (the header is
    // the first line, as every CSV reader's defaults expect).
    for (const [option, min] of [[20, 60], ["steps", 4]]) {
      const [download] = await Promise.all([
        dpage.waitForEvent("download", { timeout: 30000 }),
        dpage.evaluate((o) => window.casimir.exportFile("csv", o), option),
      ]);
      const file = path.join(outDir, `sampled-${option}.csv`);
      await download.saveAs(file);
      const lines = (await import("node:fs")).readFileSync(file).toString().trim().split("\n");
      const said = option === "steps" ? "-every-step.csv" : "-20-per-unit.csv";
      const rows = lines.length - 1;
      check(lines[0].startsWith("t,x1,") && download.suggestedFilename().endsWith(said) && rows >= min && dpage.url().includes(`samples=${option}`),
        `exportFile("csv", ${JSON.stringify(option)}): ${rows} rows in ${download.suggestedFilename()}, header "${lines[0]}", the link keeps samples=${option}`);
    }
    const refused = await dpage.evaluate(() => { try { window.casimir.exportFile("csv", 0); return ""; } catch (e) { return String(e); } });
    check(/rows per time unit/.test(refused), `exportFile("csv", 0) is refused: ${refused}`);
    // Recording: a WebM of the canvas, downloaded.
    const [video] = await Promise.all([
      dpage.waitForEvent("download", { timeout: 30000 }),
      dpage.evaluate(() => window.casimir.record(1.5)),
    ]);
    const videoFile = path.join(outDir, video.suggestedFilename());
    await video.saveAs(videoFile);
    const webm = (await import("node:fs")).readFileSync(videoFile);
    check(/\.webm$/.test(video.suggestedFilename()) && webm.length > 1000 && webm.subarray(0, 4).toString("hex") === "1a45dfa3", `record(1.5) downloads ${video.suggestedFilename()} (${webm.length} bytes, a WebM)`);
    // Every gallery link loads without notices; a custom system reports itself.
    const gallery = await dpage.evaluate(() => window.casimir.gallery());
    check(gallery.length >= 8, `the gallery has ${gallery.length} links`);
    const noisy = [];
    for (const g of gallery) {
      await dpage.goto(base + g, { waitUntil: "load" });
      await ready(dpage, `gallery ${g}`);
      const n = await dpage.evaluate(() => window.casimir.state().notices);
      if (n.length) noisy.push(`${g}: ${n.join(" | ")}`);
    }
    check(noisy.length === 0, `every gallery link loads without notices${noisy.length ? ": " + noisy.join("; ") : ""}`);
    await dpage.goto(base + "#system=lotka-volterra", { waitUntil: "load" });
    await ready(dpage, "custom: first frames");
    await waitFor(dpage, () => { const s = window.casimir.state().system; return s && Array.isArray(s.equilibria); }, null, 60000, "custom: equilibria found");
    const sys = await dpage.evaluate(() => window.casimir.state().system);
    check(sys && sys.H === "x*y*z" && sys.equilibria.length === 1 && sys.equilibria[0].stability === "asymptotically stable", `#system=lotka-volterra runs the custom system (${JSON.stringify(sys)})`);
    // A typed system's fate map in the page: the level's first grid, the
    // rigid body typed as formulas, both minor ends and nothing grey.
    await dpage.goto(base + "#system=rigid-body&fates=on", { waitUntil: "load" });
    await ready(dpage, "typed fate map: first frames");
    await waitFor(dpage, () => { const f = window.casimir.state().fate_map; return f && f.typed && f.done; }, null, 120000, "typed fate map: a level is done");
    const tf = await dpage.evaluate(() => window.casimir.state().fate_map);
    check(tf.shown && tf.counts[0] === 0 && tf.counts[2] > 0 && tf.counts[3] > 0 && tf.counts[2] + tf.counts[3] === tf.done[0] * tf.done[1], `#system=rigid-body&fates=on maps the typed level (${JSON.stringify(tf)})`);
    // A system on R^6: the heavy top runs in the page, H and |Γ|² kept.
    await dpage.goto(base + "#rn=heavy-top", { waitUntil: "load" });
    await ready(dpage, "R^n: first frames");
    await waitFor(dpage, () => { const s = window.casimir.state().rn; return s && s.t > 1; }, null, 60000, "R^n: time advances");
    const rn = await dpage.evaluate(() => window.casimir.state().rn);
    check(rn && rn.preset === "heavy-top" && rn.variables.length === 6 && rn.H_drift < 1e-8 && Math.abs(rn.K[0] - 1) < 1e-8 && rn.critical.some((c) => c.stability === "asymptotically stable") && !rn.error, `#rn=heavy-top runs the heavy top on R^6 (t = ${rn && rn.t}, H drift ${rn && rn.H_drift})`);
    const top = await dpage.evaluate(() => window.casimir.state());
    check(top.kind === "poisson" && top.name === "heavy-top on R^6" && top.x.length === 6 && top.case === null && top.inertia === null && top.fate_map.kind === "slice", `#rn=heavy-top: state()'s top level is the heavy top's, not the hidden rigid body's (kind ${top.kind}, case ${top.case})`);
    await desk.close();

    // The dark theme follows the system's preference, and theme= overrides it.
    const dark = await browser.newContext({ viewport: { width: 1280, height: 800 }, colorScheme: "dark" });
    const kpage = await dark.newPage();
    watch(kpage);
    await kpage.goto(base, { waitUntil: "load" });
    await ready(kpage, "dark: first frames");
    check((await kpage.evaluate(() => window.casimir.state().theme)) === "dark", `colorScheme "dark" gives theme "dark"`);
    await kpage.evaluate(() => window.casimir.setHash("#case=I&theme=light"));
    await sleep(500);
    check((await kpage.evaluate(() => window.casimir.state().theme)) === "light", `theme=light in the hash overrides it`);
    await dark.close();
    // eframe's touch listeners call preventDefault in listeners Chromium
    // treats as passive; Chromium logs an intervention (the gestures work, as
    // checked above). Every other message counts.
    const relevant = errors.filter((e) => !/favicon/.test(e) && !/Unable to preventDefault inside passive event listener/.test(e));
    check(relevant.length === 0, `as people use it: no console or page error${relevant.length ? ": " + relevant.slice(0, 3).join(" | ") : ""}`);
  } finally {
    await browser.close();
  }
}

try {
  await sleep(500);
  await asPeopleUseIt();
  for (const name of Object.keys(PATHS)) await runPath(name);
} finally {
  server.kill();
}
if (failures.length) {
  console.log(`\n${failures.length} browser check(s) failed`);
  process.exit(1);
}
console.log("\nall browser checks passed");
