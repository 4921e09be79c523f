//! The setting as a user writes it: command-line flags and the page's URL
//! hash parsed with one set of messages ([`params`], [`hash`]), and the
//! gallery of hash links ([`gallery`]). Imports only `casimir_core`.

pub mod cloud_request;
pub mod gallery;
pub mod hash;
pub mod params;
pub mod rn;
pub mod sampling;
pub mod values;
