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
//! - [`integrators`]: RK4, Dormand–Prince 5(4), DOP853, implicit midpoint and Gauss-4;
//! - [`trajectory`] and [`simulation`]: driving a run;
//! - [`analysis`], [`period`], [`checks`]: numerical derivatives, the free-body
//!   period and the paper's claims checked one by one;
//! - [`ensemble`]: a vectorised RK4 over many independent trajectories;
//! - [`exact`]: the free rigid body solved with Jacobi elliptic functions;
//! - [`cloud`]: many particles on one energy level, their fates as they settle;
//! - [`fate`]: where every start on an energy level ends (the fate map);
//! - [`precision`]: the work–precision diagram of every integrator.
//!
//! The crate depends on no GPU, window, web crate or clock, and builds for
//! `wasm32-unknown-unknown`.

#![allow(
    clippy::needless_range_loop,
    reason = "index loops mirror the matrix formulas they implement"
)]

pub mod analysis;
pub mod attitude;
pub mod case;
pub mod checks;
pub mod cloud;
pub mod custom;
pub mod custom_cloud;
pub mod ensemble;
pub mod error;
pub mod exact;
pub mod expr;
pub mod fate;
pub mod integrators;
pub mod period;
pub mod precision;
pub mod rigid_body;
pub mod simulation;
pub mod system;
pub mod system_checks;
pub mod trajectory;
pub mod vector;

pub use attitude::WithAttitude;
pub use case::{AxisKind, Case, CaseKind};
pub use error::{ParameterError, StepError};
pub use integrators::{
    AnyIntegrator, Dop853, Dp54, Gauss, Integrator, Method, MethodKind, Rk4, Step, Work,
};
pub use rigid_body::{InertiaOrder, Prediction, RigidBody};
pub use simulation::{Sample, Setting, Simulation};
pub use system::{Dissipated, HamiltonPoisson, VectorField, dissipation_matrix_apply};
pub use vector::Vector;
