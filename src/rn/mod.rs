//! A system on ℝⁿ in the app: its panel section ([`panel`]), its fate map
//! on a slice of the level ([`fate_map`], drawn by [`fate_window`]) and
//! Theorem 3.4's certified neighbourhoods beside it ([`certified`]). The run is
//! [`crate::live::rn_run`], its picture [`crate::scene::poisson`] (three
//! coordinates a view), its plots [`crate::ui::plots::show_rn`].

pub mod certified;
pub mod fate_map;
pub mod fate_window;
pub mod panel;
