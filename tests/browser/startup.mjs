// Start-up figures of the demo page (the README quotes them): for each path
// (WebGL2, WebGPU) and RUNS fresh browsers, the module fetched and its bytes
// over the wire (gzipped, as scripts/serve.py and static hosts send it), and
// the milliseconds from navigation to each step of the start (adapter check,
// module fetched, compiled, app started, first frame). Prints one line per run
// and the range per path. Needs dist/ (scripts/web.sh --build-only).
//
//   cd tests/browser && node startup.mjs [RUNS]
import { spawn } from "node:child_process";
import path from "node:path";
import { fileURLToPath } from "node:url";
import { chromium } from "playwright-core";
import { COMMON, PATHS, EXECUTABLE } from "./chromium.mjs";

const here = path.dirname(fileURLToPath(import.meta.url));
const root = path.resolve(here, "../..");
const runs = Number(process.argv[2]) || 5;
const port = 20000 + Math.floor(Math.random() * 2000);
const base = `http://127.0.0.1:${port}/`;

const server = spawn("python3", [path.join(root, "scripts/serve.py"), "--port", String(port), path.join(root, "dist")], { stdio: "inherit" });
await new Promise((r) => setTimeout(r, 500));
let failed = false;
try {
  for (const [name, args] of Object.entries(PATHS)) {
    const firsts = [];
    for (let i = 0; i < runs; i++) {
      const browser = await chromium.launch({
        executablePath: EXECUTABLE, headless: true, args: [...COMMON, ...args],
      });
      const page = await browser.newPage({ viewport: { width: 1280, height: 800 }, deviceScaleFactor: 1 });
      const modules = [];
      page.on("response", (r) => {
        if (r.url().endsWith(".wasm")) modules.push(`${path.basename(r.url())} ${(Number(r.headers()["content-length"]) / 1e6).toFixed(2)} MB ${r.headers()["content-encoding"] || ""}`);
      });
      await page.goto(base, { waitUntil: "load" });
      try {
        await page.waitForFunction(() => window.casimir && window.casimir.firstFrameMs, null, { timeout: 120000 });
        const t = await page.evaluate(() => window.casimir.timings);
        firsts.push(t["first frame"]);
        console.log(`${name} run ${i + 1}: ${modules.join(", ")}; ${Object.entries(t).map(([k, v]) => `${k} ${v}`).join(", ")} ms`);
      } catch (e) {
        failed = true;
        console.log(`${name} run ${i + 1}: no first frame (${await page.evaluate(() => window.casimirError || "")})`);
      }
      await browser.close();
    }
    if (firsts.length) console.log(`${name}: first frame ${Math.min(...firsts)}–${Math.max(...firsts)} ms over ${firsts.length} runs`);
  }
} finally {
  server.kill();
}
process.exit(failed ? 1 : 0);
