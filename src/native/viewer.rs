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

/// What the viewer opens besides the setting's rigid body.
#[derive(Clone, Debug, Default)]
pub enum Opened {
    /// The rigid body of the setting.
    #[default]
    RigidBody,
    /// A typed system on ℝ³ (as the panel's System → Custom would load it).
    Typed(casimir_core::custom::SystemSpec),
    /// A system on ℝⁿ (as a `#rn=` link loads it).
    Rn(crate::setting::rn::RnSetting),
}

/// The app the viewer opens: `setting` (its gain and integrator), and the
/// system `opened` names.
///
/// # Errors
/// An invalid setting, or a system that does not run from its start.
pub fn app_for(setting: casimir_core::Setting, opened: Opened) -> anyhow::Result<CasimirApp> {
    let mut app = CasimirApp::new(setting).map_err(|e| anyhow!(e))?;
    match opened {
        Opened::RigidBody => return Ok(app),
        Opened::Typed(spec) => app.edit.raw.system = Some(spec),
        Opened::Rn(rn) => app.edit.raw.rn = Some(rn),
    }
    app.apply_edit();
    if let Some(e) = &app.edit.error {
        return Err(anyhow!("{e}"));
    }
    Ok(app)
}

/// Opens the viewer on `setting` and the system `opened` names (validated
/// by the caller).
///
/// # Errors
/// No display, an invalid setting, or a window/GPU failure.
pub fn run(setting: casimir_core::Setting, opened: Opened) -> anyhow::Result<()> {
    let mut app = app_for(setting, opened)?;
    if !display_available() {
        return Err(anyhow!(
            "no display found (DISPLAY and WAYLAND_DISPLAY are unset): use `casimir screenshot --out shot.png [--ui]` to render without a window, or `scripts/web.sh` for the browser page"
        ));
    }
    app.on_export = Some(Box::new(save_with_dialog));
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

/// Saves an export where the user chooses (rfd's native dialog, the XDG
/// portal on Linux), offering the export's own name.
fn save_with_dialog(name: &str, _mime: &str, bytes: Vec<u8>) -> Result<String, String> {
    let Some(path) = rfd::FileDialog::new().set_file_name(name).save_file() else {
        return Err(
            "not saved (no file was chosen, or no file dialog is available here)".to_owned(),
        );
    };
    std::fs::write(&path, bytes)
        .map(|()| format!("saved {}", path.display()))
        .map_err(|e| format!("{}: {e}", path.display()))
}
