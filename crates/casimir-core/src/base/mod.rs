//! The bottom layer: vectors, errors, formulas (the parser and its tapes)
//! and the paper's setting ([`paper`]). Imports nothing from the crate.

pub mod error;
pub mod expr;
pub mod linalg;
pub mod paper;
pub mod vector;
