//! Native-only front doors: the command line, the desktop window and headless
//! rendering.

pub mod cli;
pub mod commands;
pub mod custom_cli;
pub mod flags;
pub mod gpu;
pub mod gpu_fates;
pub mod headless;
pub mod output;
pub mod poisson_cli;
pub mod poisson_pictures;
pub mod setting_flags;
pub mod viewer;
