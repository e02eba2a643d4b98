//! [`Masked`]: a problem with some capabilities hidden, a [`Delegate`] with a [`Mask`].

use softplan_optim::Problem;

use crate::delegate::{Capability, Delegate, Intercept};

/// Which derivatives a [`Masked`] problem exposes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Mask {
    /// Expose the gradient.
    pub gradient: bool,
    /// Expose the Jacobians.
    pub jacobians: bool,
    /// Expose the Hessians.
    pub hessians: bool,
}

impl Intercept for Mask {
    fn exposes(&self, capability: Capability) -> bool {
        match capability {
            Capability::Gradient => self.gradient,
            Capability::Jacobians => self.jacobians,
            Capability::Hessians => self.hessians,
        }
    }
}

/// Hides capabilities of a problem (e.g. to test finite-difference fallbacks, or to run a
/// gradient-based backend on "derivative-free" data).
pub type Masked<'a> = Delegate<'a, Mask>;

impl<'a> Masked<'a> {
    /// Hides every derivative of `inner`.
    pub fn values_only(inner: &'a mut dyn Problem) -> Self {
        Delegate::new(
            inner,
            Mask {
                gradient: false,
                jacobians: false,
                hessians: false,
            },
        )
    }
}
