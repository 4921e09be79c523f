//! The egui side panel and plots (no wgpu calls here).

pub mod cloud;
pub mod hessian;
pub mod labels;
pub mod panel;
pub mod plots;
pub mod precision;
pub mod sweep;
