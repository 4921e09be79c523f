//! The `casimir` binary: the desktop viewer and the command line.
//!
//! On wasm32 the app starts from the library's `web` module instead, so `main`
//! is empty there.

#[cfg(not(target_arch = "wasm32"))]
fn main() -> std::process::ExitCode {
    casimir::native::cli::run()
}

#[cfg(target_arch = "wasm32")]
fn main() {}
