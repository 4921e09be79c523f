//! The top layer: the paper's claims checked one by one (on the rigid body
//! and on typed systems), numerical analysis (Hessians, derivatives) and the
//! work–precision diagram. Imports any layer below; nothing imports it.

pub mod analysis;
pub mod checks;
pub mod neighbourhood;
pub mod poisson_checks;
pub mod precision;
pub mod rn_neighbourhood;
pub mod system_checks;
pub mod typed_neighbourhood;
