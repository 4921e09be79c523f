//! # casimir
//!
//! The app around [`casimir_core`]: a wgpu renderer ([`render`]), the egui panel
//! and plots ([`ui`]), the app state ([`app`], [`run`]) and the scene built from
//! it ([`scene`]), shared by three front doors — the desktop viewer and the
//! command line ([`native`]), the browser page (the wasm-only `web` module) and the headless
//! screenshots ([`native::headless`]).

#![forbid(unsafe_code)]

pub mod app;
pub mod cloud;
pub mod export;
pub mod fate_map;
pub mod fonts;
pub mod gallery;
pub mod hash;
pub mod levels;
pub mod params;
pub mod precision_job;
pub mod render;
pub mod run;
pub mod scene;
pub mod scene_custom;
pub mod scene_texture;
pub mod ui;

#[cfg(not(target_arch = "wasm32"))]
pub mod native;

#[cfg(target_arch = "wasm32")]
pub mod web;
