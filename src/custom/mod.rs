//! A system typed as formulas: its equilibria and level surfaces
//! ([`levels`]), its 3D view ([`scene`]) and its part of the panel
//! ([`panel`]). Imports the setting, the live run, the renderer's types and
//! the scene builder.

pub mod fate_map;
pub mod levels;
pub mod panel;
pub mod scene;
