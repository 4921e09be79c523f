//! The general dissipated system `ẋ = Π∇H + k·G∇C` on ℝⁿ and its pieces
//! (Lemma 2.1, Lemma 2.2, Prop. 2.3). Imports only [`crate::base`].

pub mod subject;
pub mod system;
