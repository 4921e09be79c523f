// How far the demo page's fate map gets, and when: loads `#case=I&fates=on`
// (or HASH) on one path (PATH: webgpu, the default, or webgl2), follows
// `state().fate_map` until every level is done, the job stops itself (its
// estimate for the next level over its limit) or LIMIT_S seconds pass, and
// prints each level's time from the hash, the path that computed it (gpu or
// cpu) and how it ended. Exits 0 only when the finest level (512×1024) is
// done. Needs dist/ (scripts/web.sh --build-only).
//
//   cd tests/browser && PATH_NAME=webgpu LIMIT_S=1800 node fate_map.mjs
//
// Here WebGPU is SwiftShader's Vulkan (compute emulated on the CPU); with a
// GPU, CHROMIUM_ARGS replaces the path's flags, e.g.
// CHROMIUM_ARGS="--enable-unsafe-webgpu --enable-features=Vulkan".
import { spawn } from "node:child_process";
import path from "node:path";
import { fileURLToPath } from "node:url";
import { chromium } from "playwright-core";
import { COMMON, PATHS, EXECUTABLE } from "./chromium.mjs";

const here = path.dirname(fileURLToPath(import.meta.url));
const root = path.resolve(here, "../..");
const name = process.env.PATH_NAME || "webgpu";
const hash = process.env.HASH || "#case=I&fates=on";
const limitS = Number(process.env.LIMIT_S || 1800);
const finest = "512×1024";
if (!PATHS[name]) {
  console.error(`PATH_NAME must be one of ${Object.keys(PATHS).join(", ")}, not "${name}"`);
  process.exit(2);
}
const args = process.env.CHROMIUM_ARGS ? process.env.CHROMIUM_ARGS.split(/\s+/).filter(Boolean) : PATHS[name];
const port = 22000 + Math.floor(Math.random() * 2000);
const server = spawn("python3", [path.join(root, "scripts/serve.py"), "--port", String(port), path.join(root, "dist")], { stdio: "inherit" });
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
let code = 1;
try {
  await sleep(500);
  const browser = await chromium.launch({ executablePath: EXECUTABLE, headless: true, args: [...COMMON, ...args] });
  const page = await browser.newPage({ viewport: { width: 1280, height: 800 }, deviceScaleFactor: 1 });
  const errors = [];
  page.on("pageerror", (e) => errors.push(String(e)));
  await page.goto(`http://127.0.0.1:${port}/`, { waitUntil: "load" });
  await page.waitForFunction(() => window.casimir && window.casimir.firstFrameMs, null, { timeout: 120000 });
  const backend = await page.evaluate(() => window.casimir.state().backend);
  console.log(`path ${name} (backend ${backend}), ${hash}, limit ${limitS} s`);
  await page.evaluate((h) => window.casimir.setHash(h), hash);
  const t0 = Date.now();
  const f0 = await page.evaluate(() => window.casimir.state().frames);
  // The paths seen while each level was being computed (the state says
  // "gpu" while a batch is in flight), and the levels in the order done.
  const paths = {};
  const done = [];
  let last = null;
  while ((Date.now() - t0) / 1000 < limitS) {
    last = await page.evaluate(() => window.casimir.state().fate_map);
    if (last.computing) {
      const k = last.computing.join("×");
      (paths[k] ||= new Set()).add(last.path);
    }
    const key = last.done ? last.done.join("×") : null;
    if (key && !done.includes(key)) {
      done.push(key);
      const frames = (await page.evaluate(() => window.casimir.state().frames)) - f0;
      const s = (Date.now() - t0) / 1000;
      const via = [...(paths[key] || [])].join("+") || "(none seen)";
      console.log(`${key} done at ${s.toFixed(1)} s on the ${via} path (${(frames / s).toFixed(1)} frames/s so far)`);
    }
    if (last.finished) break;
    await sleep(1000);
  }
  const s = ((Date.now() - t0) / 1000).toFixed(1);
  if (last && last.gpu_error) console.log(`the GPU path failed: ${last.gpu_error}`);
  if (last && last.finished && done.includes(finest)) {
    console.log(`finished: ${finest} done, ${s} s in all`);
    code = 0;
  } else if (last && last.stopped) {
    console.log(`stopped by the page after ${s} s: ${last.stopped}`);
  } else {
    console.log(`not finished after ${s} s: ${JSON.stringify(last)}`);
  }
  if (errors.length) console.log(`page errors: ${errors.join(" | ")}`);
  await browser.close();
} finally {
  server.kill();
}
process.exit(code);
