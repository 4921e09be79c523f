//! # casimir
//!
//! The app around [`casimir_core`]: a wgpu renderer ([`render`]), the egui panel
//! and plots ([`ui`]), the app state ([`app`], [`run`]) and the scene built from
//! it ([`scene`]), shared by three front doors — the desktop viewer and the
//! command line ([`native`]), the browser page (the wasm-only `web` module) and the headless
//! screenshots ([`native::headless`]).

#![forbid(unsafe_code)]

// Feature folders, bottom first: each uses only those above it in this list
// (ARCHITECTURE.md; `tests/house.rs` checks it).
pub mod app;
pub mod cloud;
pub mod custom;
pub mod export;
pub mod fonts;
pub mod live;
pub mod render;
pub mod rn;
pub mod scene;
pub mod setting;
pub mod ui;

// The modules under their short names too, as the tests and benches use them.
pub use app::scene_texture;
pub use cloud::fate_map;
pub use custom::levels;
pub use custom::scene as scene_custom;
pub use live::{precision_job, run};
pub use setting::{gallery, hash, params};

#[cfg(not(target_arch = "wasm32"))]
pub mod native;

#[cfg(target_arch = "wasm32")]
pub mod web;
