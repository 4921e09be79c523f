//! What the command line's flags mean beyond their parsing: the default
//! limits, and the messages that tell a person which flag to change when a
//! run stops. Shared by the commands (`cli`) and the headless renderer, so
//! neither imports the other's internals.

use casimir_core::{Setting, StepError};

/// The default step budget of `simulate` and `screenshot` (`--max-steps`).
pub const DEFAULT_MAX_STEPS: u64 = 5_000_000;

/// The largest screenshot side: at 4096×4096 a screenshot (colour,
/// multisampled colour and depth targets, read-back, image) peaks at 0.77 GB
/// resident on lavapipe (0.16 GB at 1280×720; measured with `time -v`).
pub const MAX_IMAGE_SIDE: u32 = 4096;

/// A value the user must change: carried through `anyhow` from wherever it is
/// found (the adapter's texture limit is only known once the GPU is up) to the
/// top, which gives it exit status 2.
#[derive(Debug)]
pub struct UsageError(pub String);

impl std::fmt::Display for UsageError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for UsageError {}

/// The message of a failed integration, naming the flag to change.
#[must_use]
pub fn step_failure(e: &StepError, setting: &Setting) -> String {
    let flag = casimir_core::unified::run::advice(e, &setting.method);
    format!("integration stopped: {e}; {flag}")
}

/// A fixed-step run's work is known before it starts: `Err` with the message
/// naming `--dt` when reaching `t_end` takes more than `max_steps` steps
/// (`extra` steps added for the samples that shorten steps). Adaptive and
/// exact runs always pass.
///
/// # Errors
/// The message, for a usage error.
pub fn fixed_step_budget(
    setting: &Setting,
    t_end: f64,
    extra: usize,
    max_steps: u64,
) -> Result<(), String> {
    match setting.method.steps_needed(t_end) {
        Some(needed) if needed + extra as f64 > max_steps as f64 => Err(format!(
            "--dt: dt = {:e} needs {needed:.3e} steps to reach t = {t_end}, over the step budget --max-steps = {max_steps}; increase --dt or --max-steps",
            setting.method.fixed_step().unwrap_or(f64::NAN)
        )),
        _ => Ok(()),
    }
}

/// Checks an image path given to `flag` before any work is done: its folder
/// must exist and it must not be a folder itself, so a run is never lost to
/// a path that cannot be written at the end.
///
/// # Errors
/// A message naming `flag` and the path.
pub fn image_path(flag: &str, path: &std::path::Path) -> Result<(), String> {
    if path.is_dir() {
        return Err(format!(
            "{flag}: {} is a directory; give a file name such as {}",
            path.display(),
            path.join("picture.png").display()
        ));
    }
    let parent = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or_else(|| std::path::Path::new("."));
    if !parent.is_dir() {
        return Err(format!(
            "{flag}: the directory {} does not exist (make it first)",
            parent.display()
        ));
    }
    Ok(())
}

/// Whether `path` ends in an image file's extension (a frame sequence's
/// `--out` is a directory, and such a name is a mistake).
#[must_use]
pub fn has_image_extension(path: &std::path::Path) -> bool {
    path.extension().and_then(|e| e.to_str()).is_some_and(|e| {
        ["png", "jpg", "jpeg", "gif", "bmp", "tif", "tiff", "webp"]
            .contains(&e.to_ascii_lowercase().as_str())
    })
}
