//! One file per subcommand: its flags (clap `Args`) and what it does.

pub mod check;
pub mod fate;
pub mod fate_slice;
pub mod fate_typed;
pub mod precision;
pub mod screenshot;
pub mod simulate;
pub mod sweep;
pub mod sweep_parquet;

use crate::native::output::CliError;

/// Draws a diagram (`draw` fills a central panel of `size` less a margin, in
/// points) headless on `backend` and writes it to the PNG `path`, saying
/// where on stderr: `precision --out` and `sweep --out`.
///
/// # Errors
/// No adapter, a failed render, or the file cannot be written.
pub(crate) fn draw_png(
    backend: crate::native::headless::Backend,
    size: (u32, u32),
    path: &std::path::Path,
    mut draw: impl FnMut(&mut egui::Ui, egui::Vec2),
) -> Result<(), CliError> {
    let gpu = crate::native::headless::Gpu::on(backend)?;
    let inner = egui::vec2(size.0 as f32 - 16.0, size.1 as f32 - 16.0);
    let image = crate::native::headless::render_ui(&gpu, size, 3, |ui, _| {
        egui::CentralPanel::default().show(ui, |ui| draw(ui, inner));
    })?;
    image
        .save(path)
        .map_err(|e| CliError::Failed(anyhow::anyhow!("writing {}: {e}", path.display())))?;
    eprintln!("casimir: wrote {} on {}", path.display(), gpu.describe());
    Ok(())
}
