//! A system on ℝⁿ in the app: its panel section ([`panel`]). The run is
//! [`crate::live::rn_run`], its picture [`crate::scene::poisson`] (three
//! coordinates a view), its plots [`crate::ui::plots::show_rn`].

pub mod panel;
