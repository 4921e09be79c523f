//! The desktop viewer: the app in an eframe window with the wgpu backend.

use super::cli::{CliError, SettingFlags, setting_with_warnings};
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

/// Opens the viewer on `flags` (or the paper's Figure 1 setting).
///
/// # Errors
/// An invalid setting, no display, or a window/GPU failure.
pub fn run(flags: Option<&SettingFlags>) -> Result<(), CliError> {
    let setting = match flags {
        Some(flags) => setting_with_warnings(flags)?,
        None => casimir_core::Setting::paper(),
    };
    if !display_available() {
        return Err(CliError::Failed(anyhow::anyhow!(
            "no display found (DISPLAY and WAYLAND_DISPLAY are unset): use `casimir screenshot --out shot.png [--ui]` to render without a window, or `scripts/web.sh` for the browser page"
        )));
    }
    let app = CasimirApp::new(setting).map_err(CliError::Usage)?;
    let options = eframe::NativeOptions {
        renderer: eframe::Renderer::Wgpu,
        viewport: egui::ViewportBuilder::default()
            .with_title("casimir — dissipated rigid body")
            .with_inner_size([1440.0, 900.0])
            .with_min_inner_size([900.0, 600.0]),
        ..Default::default()
    };
    eframe::run_native(
        "casimir",
        options,
        Box::new(move |cc| {
            cc.egui_ctx.set_theme(egui::Theme::Light);
            Ok(Box::new(app))
        }),
    )
    .map_err(|e| CliError::Failed(anyhow::anyhow!("could not open the viewer window: {e}")))
}
