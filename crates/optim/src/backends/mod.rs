//! The optimizer backends. Each module defines one backend type implementing
//! [`Optimizer`](crate::Optimizer) and its registry name `NAME`.

pub mod auglag;
pub mod cobyla;
#[cfg(feature = "nlopt")]
pub mod nlopt;
pub mod sqp;
