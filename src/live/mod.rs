//! What runs while the app shows it: a live run with its bounded trail and
//! plot history ([`run`]), the work–precision diagram computed a run per
//! frame ([`precision_job`]), and a sweep across a parameter filled in a few
//! starts per frame ([`sweep_job`]). Imports [`crate::setting`] and the core.

pub mod precision_job;
pub mod rn_run;
pub mod run;
pub mod sweep_job;
