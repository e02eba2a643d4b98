//! The scalar abstraction: kinematics and dynamics are generic over [`Scalar`], so the same code
//! runs on `f64` and on forward-mode dual numbers from `num-dual` (exact Jacobians, no finite
//! differences).

use num_dual::DualNum;

/// A real scalar or a (nested) dual number whose primitive is `f64`.
///
/// Blanket-implemented for every `num-dual` type over `f64` (`f64`, `Dual64`, `Dual<Dual64>`,
/// `HyperDual64`, ...). Branches (such as the series switch of the constant-curvature functions)
/// are taken on the real part, so derivatives stay smooth.
pub trait Scalar: DualNum<Primitive = f64> + Copy {
    /// The scalar for a real constant.
    #[inline]
    fn cst(x: f64) -> Self {
        Self::from(x)
    }
    /// The real part.
    #[inline]
    fn real(&self) -> f64 {
        self.re()
    }
}

impl<T: DualNum<Primitive = f64> + Copy> Scalar for T {}
