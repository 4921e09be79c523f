// Debian's Chromium as both browser scripts launch it (test.mjs, startup.mjs):
// the flags every run takes, and per path the flags that give it WebGPU on
// SwiftShader's Vulkan (none: WebGL2, no WebGPU adapter).
export const COMMON = ["--no-sandbox", "--disable-quic", "--no-first-run", "--disable-background-networking",
  "--disable-component-update", "--disable-sync", "--disable-default-apps", "--mute-audio"];
export const PATHS = {
  webgl2: [],
  webgpu: ["--enable-unsafe-webgpu", "--enable-unsafe-swiftshader", "--use-angle=vulkan",
    "--enable-features=Vulkan", "--use-vulkan=swiftshader"],
};
export const EXECUTABLE = process.env.CHROMIUM || "/usr/bin/chromium";
