//! # casimir-core
//!
//! The simulation core of casimir: dissipated Hamilton–Poisson systems
//! `ẋ = Π∇H + k·G∇C`, `G = ∇H⊗∇H − ‖∇H‖²I`, after Birtea & Comănescu,
//! *Asymptotic stability of dissipated Hamilton–Poisson systems*.
//!
//! - [`system`]: the general system on ℝⁿ ([`Dissipated`]) and its pieces
//!   (Lemma 2.1, Lemma 2.2, Prop. 2.3);
//! - [`rigid_body`] and [`case`]: the free rigid body with the paper's Casimir
//!   cases, Lyapunov functions and predicted limits (§4);
//! - [`attitude`]: the body's orientation integrated with the momentum;
//! - [`integrators`]: RK4, Dormand–Prince 5(4), DOP853, implicit midpoint, Gauss-4
//!   and the discrete-gradient method;
//! - [`trajectory`] and [`simulation`]: driving a run;
//! - [`analysis`], [`period`], [`checks`]: numerical derivatives, the free-body
//!   period and the paper's claims checked one by one;
//! - [`ensemble`]: a vectorised RK4 over many independent trajectories;
//! - [`exact`]: the free rigid body solved with Jacobi elliptic functions;
//! - [`cloud`]: many particles on one energy level, their fates as they settle;
//! - [`fate`]: where every start on an energy level ends (the fate map);
//! - [`precision`]: the work–precision diagram of every integrator;
//! - [`unified`]: one system type over the three kinds ([`unified::System`]),
//!   its run and its fates written once;
//! - [`sweep`]: basin fractions across a parameter, sharded for a cluster.
//!
//! The crate depends on no GPU, window, web crate or clock, and builds for
//! `wasm32-unknown-unknown`.

#![allow(
    clippy::needless_range_loop,
    reason = "index loops mirror the matrix formulas they implement"
)]

// The layers, bottom first: each folder imports only from the ones above it
// in this list (ARCHITECTURE.md; `tests/house.rs` checks it).
pub mod base;
pub mod dissipation;
pub mod ensembles;
pub mod integrators;
pub mod runs;
pub mod studies;
pub mod systems;
pub mod unified;
pub mod verify;

// Every module under its short name too, as the app and the tests use them.
pub use base::{error, expr, linalg, vector};
pub use dissipation::system;
pub use ensembles::{
    cloud, custom_cloud, custom_fate, ensemble, fate, fate_grid, lockstep, poisson_fate,
    rn_ensemble, rn_lockstep,
};
pub use integrators::trajectory;
pub use runs::{attitude, poisson_run, simulation, top_attitude};
pub use studies::sweep;
pub use systems::{case, custom, exact, period, poisson, rigid_body};
pub use verify::{
    analysis, checks, neighbourhood, poisson_checks, precision, rn_neighbourhood, system_checks,
    typed_neighbourhood,
};

pub use attitude::WithAttitude;
pub use case::{AxisKind, Case, CaseKind};
pub use error::{ParameterError, StepError};
pub use integrators::{
    AnyIntegrator, DiscreteGradient, Dop853, Dp54, Gauss, Integrator, Method, MethodKind, Rk4,
    Step, Work,
};
pub use rigid_body::{InertiaOrder, Prediction, RigidBody};
pub use simulation::{Sample, Setting, Simulation};
pub use system::{Dissipated, HamiltonPoisson, PaperParts, VectorField, dissipation_matrix_apply};
pub use vector::Vector;
