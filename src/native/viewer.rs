//! The desktop viewer: the app in an eframe window with the wgpu backend.

use anyhow::anyhow;

use crate::app::CasimirApp;

/// Whether a window system is reachable (Linux/BSD: an X11 or Wayland display).
fn display_available() -> bool {
    if cfg!(any(
        target_os = "linux",
        target_os = "freebsd",
        target_os = "openbsd",
        target_os = "netbsd"
    )) {
        std::env::var_os("DISPLAY").is_some_and(|v| !v.is_empty())
            || std::env::var_os("WAYLAND_DISPLAY").is_some_and(|v| !v.is_empty())
    } else {
        true
    }
}

/// Opens the viewer on `setting` (validated by the caller).
///
/// # Errors
/// No display, an invalid setting, or a window/GPU failure.
pub fn run(setting: casimir_core::Setting) -> anyhow::Result<()> {
    if !display_available() {
        return Err(anyhow!(
            "no display found (DISPLAY and WAYLAND_DISPLAY are unset): use `casimir screenshot --out shot.png [--ui]` to render without a window, or `scripts/web.sh` for the browser page"
        ));
    }
    let app = CasimirApp::new(setting).map_err(|e| anyhow!(e))?;
    let options = eframe::NativeOptions {
        renderer: eframe::Renderer::Wgpu,
        viewport: egui::ViewportBuilder::default()
            .with_title("casimir — dissipated rigid body")
            .with_inner_size([1440.0, 900.0])
            .with_min_inner_size([900.0, 600.0]),
        ..Default::default()
    };
    eframe::run_native("casimir", options, Box::new(move |_cc| Ok(Box::new(app))))
        .map_err(|e| anyhow!("could not open the viewer window: {e}"))
}
