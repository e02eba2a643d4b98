//! The joint-space smoothness term of Eq. 2: the design blocks' change from knot to knot.

use super::{Component, CostTerm, KnotQuantity, KnotView, Residual, Residuals};

/// `sum_k (X_k - X_{k-1})^T R (X_k - X_{k-1})`: the change of the design block between
/// consecutive knots (the first against the carried `X_{-1}`), `R = diag(weights)`
/// \[1/rad^2\], one weight per coordinate. Residuals `X_k,i - X_{k-1},i`.
#[derive(Clone, Debug, PartialEq)]
pub struct JointSmoothness {
    weights: Vec<f64>,
}

impl JointSmoothness {
    /// The term with `diag(R) = weights` \[1/rad^2\] (`nq` entries).
    pub fn new(weights: Vec<f64>) -> Self {
        JointSmoothness { weights }
    }
}

impl CostTerm for JointSmoothness {
    fn name(&self) -> &'static str {
        "joint-smoothness"
    }

    fn measures(&self, quantity: KnotQuantity) -> bool {
        quantity == KnotQuantity::Block
    }

    fn residuals(
        &self,
        knots: &KnotView<'_>,
        k: usize,
        component: Component,
        out: &mut Residuals<'_>,
    ) {
        let (Component::Block(i), Some(prev)) = (component, knots.previous(k, component)) else {
            return;
        };
        let r = knots.value(k, component) - prev;
        out.push(Residual::difference(r, self.weights[i]));
    }
}
