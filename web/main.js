// Picks the module for the browser's GPU (the WebGPU build where
// `navigator.gpu` gives an adapter, else the WebGL2 build: each carries one
// backend, see scripts/web.sh; `?backend=webgl2|webgpu` forces one), loads it
// with a progress bar, starts the app on the canvas,
// exposes `window.casimir` ({ state(), setHash(s), exportFile(kind, option?), gallery(),
// record(seconds), module, timings, firstFrameMs }) and shows a
// readable message instead of a blank canvas if the browser lacks WebGPU and
// WebGL2, the module fails to load, or the app panics. Nothing is fetched from
// any origin but the page's own.
const MODULES = {
  webgpu: { js: "./casimir.js", wasm: "casimir_bg.wasm" },
  webgl2: { js: "./casimir-webgl.js", wasm: "casimir-webgl_bg.wasm" },
};

const overlay = document.getElementById("overlay");
const statusLine = document.getElementById("status");
const detail = document.getElementById("detail");
const fill = document.getElementById("fill");

function fail(message, more = "") {
  overlay.classList.remove("hidden");
  overlay.classList.add("error");
  statusLine.textContent = message;
  detail.textContent = more;
  window.casimirError = message + (more ? "\n" + more : "");
}

function hasWebGl2() {
  try {
    return !!document.createElement("canvas").getContext("webgl2");
  } catch (_) {
    return false;
  }
}

// "webgpu" where the browser gives a WebGPU adapter, else "webgl2".
async function pickModule(forced) {
  if (forced === "webgpu" || forced === "webgl2") return forced;
  if (!("gpu" in navigator)) return "webgl2";
  try {
    return (await navigator.gpu.requestAdapter()) ? "webgpu" : "webgl2";
  } catch (_) {
    return "webgl2";
  }
}

async function fetchWithProgress(url) {
  const response = await fetch(url);
  if (!response.ok) throw new Error(`${url}: HTTP ${response.status}`);
  // A compressed response's Content-Length counts compressed bytes, the
  // reader decompressed ones: then the bar only creeps towards the end.
  const total = response.headers.get("Content-Encoding") ? 0 : Number(response.headers.get("Content-Length")) || 0;
  if (!response.body) return await response.arrayBuffer();
  const reader = response.body.getReader();
  const chunks = [];
  let received = 0;
  for (;;) {
    const { done, value } = await reader.read();
    if (done) break;
    chunks.push(value);
    received += value.length;
    if (total) {
      fill.style.width = `${Math.round((100 * received) / total)}%`;
      statusLine.textContent = `Loading the module… ${(received / 1e6).toFixed(1)} of ${(total / 1e6).toFixed(1)} MB`;
    } else {
      fill.style.width = `${Math.round(100 * (1 - Math.exp(-received / 4e6)))}%`;
      statusLine.textContent = `Loading the module… ${(received / 1e6).toFixed(1)} MB`;
    }
  }
  const bytes = new Uint8Array(received);
  let offset = 0;
  for (const c of chunks) { bytes.set(c, offset); offset += c.length; }
  return bytes.buffer;
}

async function main() {
  if (!("gpu" in navigator) && !hasWebGl2()) {
    fail("This browser offers neither WebGPU nor WebGL2.",
      "casimir draws with the GPU. Try a current Chrome, Edge, Firefox or Safari, or enable hardware acceleration.");
    return;
  }
  let handle;
  // Milliseconds since navigation at each step of the start (the README's
  // start-up figures come from these).
  const timings = {};
  const mark = (step) => { timings[step] = Math.round(performance.now()); };
  // The module is fetched once the adapter has answered: fetching the WebGPU
  // one meanwhile gained nothing measurable here, and where navigator.gpu
  // exists without an adapter it could arrive whole before the answer, on a
  // path whose download is capped (WebGL2's 2.5 MB).
  let backend = await pickModule(new URLSearchParams(location.search).get("backend"));
  mark("picked");
  for (;;) {
    try {
      const module = MODULES[backend];
      const bytes = await fetchWithProgress(module.wasm);
      mark("fetched");
      fill.style.width = "100%";
      statusLine.textContent = "Starting the GPU…";
      const { default: init, WebHandle } = await import(module.js);
      await init({ module_or_path: bytes });
      mark("compiled");
      handle = new WebHandle();
      await handle.start(document.getElementById("casimir-canvas"));
      mark("started");
      break;
    } catch (err) {
      if (backend === "webgpu" && hasWebGl2()) {
        // The adapter went away between the check and the start: a canvas
        // that held a WebGPU context cannot give a WebGL2 one, so swap it.
        console.warn("WebGPU start failed, trying WebGL2:", err);
        const old = document.getElementById("casimir-canvas");
        old.replaceWith(old.cloneNode(false));
        backend = "webgl2";
        continue;
      }
      fail("casimir could not start.", String(err && err.message ? err.message : err));
      return;
    }
  }
  // Recording: the canvas as a WebM through MediaRecorder, for `seconds`,
  // then downloaded as `name`. The panel's Record button calls this too.
  window.casimirRecord = (seconds, name) => new Promise((resolve, reject) => {
    const canvas = document.getElementById("casimir-canvas");
    if (!canvas.captureStream || typeof MediaRecorder === "undefined") {
      reject(new Error("this browser cannot record the canvas (no captureStream or MediaRecorder)"));
      return;
    }
    const type = ["video/webm;codecs=vp9", "video/webm;codecs=vp8", "video/webm"].find((t) => MediaRecorder.isTypeSupported(t));
    const recorder = new MediaRecorder(canvas.captureStream(30), type ? { mimeType: type } : {});
    const chunks = [];
    recorder.ondataavailable = (e) => { if (e.data && e.data.size) chunks.push(e.data); };
    recorder.onerror = (e) => reject(e.error || new Error("recording failed"));
    recorder.onstop = () => {
      const blob = new Blob(chunks, { type: "video/webm" });
      const a = document.createElement("a");
      a.href = URL.createObjectURL(blob);
      a.download = name;
      a.click();
      setTimeout(() => URL.revokeObjectURL(a.href), 1000);
      resolve(blob.size);
    };
    recorder.start(250);
    setTimeout(() => recorder.stop(), Math.max(0.2, Math.min(Number(seconds) || 10, 120)) * 1000);
  });
  window.casimir = {
    state: () => handle.state(),
    record: (seconds) => window.casimirRecord(seconds, handle.recordingName()),
    setHash: (s) => handle.setHash(String(s)),
    exportFile: (kind, option) => handle.exportFile(String(kind), option),
    gallery: () => handle.gallery(),
    module: MODULES[backend].wasm,
    timings,
    firstFrameMs: null,
  };
  window.addEventListener("hashchange", () => handle.setHash(location.hash));
  // The canvas must hold devicePixelRatio pixels per CSS px. eframe sizes it
  // from the ResizeObserver's device-pixel box, which some mobile engines
  // (Chromium's phone emulation among them) report in CSS px; egui then lays
  // out half the screen and maps touches past it. Correct it where it is off.
  const canvas = document.getElementById("casimir-canvas");
  const syncCanvas = () => {
    const w = Math.round(canvas.clientWidth * devicePixelRatio);
    const h = Math.round(canvas.clientHeight * devicePixelRatio);
    if (w > 0 && h > 0 && (Math.abs(canvas.width - w) > 1 || Math.abs(canvas.height - h) > 1)) {
      canvas.width = w;
      canvas.height = h;
    }
    requestAnimationFrame(syncCanvas);
  };
  requestAnimationFrame(syncCanvas);
  const waitForFrame = () => {
    if (handle.hasPanicked()) return;
    const s = handle.state();
    if (s && s.frames > 0) {
      window.casimir.firstFrameMs = performance.now();
      mark("first frame");
      overlay.classList.add("hidden");
      return;
    }
    requestAnimationFrame(waitForFrame);
  };
  requestAnimationFrame(waitForFrame);
  const watch = setInterval(() => {
    if (handle.hasPanicked()) {
      clearInterval(watch);
      fail("casimir stopped after an internal error.",
        (handle.panicMessage() || "") + "\nReload the page to start again; the link keeps your setting.");
    }
  }, 500);
}

main();
