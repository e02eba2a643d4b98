//! The Cartesian smoothness term of Eq. 2: the tip's motion from knot to knot.

use super::{Component, CostTerm, KnotQuantity, KnotView, Residual, Residuals};

/// `sum_k (c_k - c_{k-1})^T H (c_k - c_{k-1})`: the tip's step between consecutive knots (the
/// first against the carried tip `c_{-1}`), `H = diag(weights)` \[1/m^2\]. Residuals
/// `c_k - c_{k-1}` per axis.
#[derive(Clone, Debug, PartialEq)]
pub struct CartesianSmoothness {
    weights: [f64; 3],
}

impl CartesianSmoothness {
    /// The term with `diag(H) = weights` \[1/m^2\].
    pub fn new(weights: [f64; 3]) -> Self {
        CartesianSmoothness { weights }
    }
}

impl CostTerm for CartesianSmoothness {
    fn name(&self) -> &'static str {
        "cartesian-smoothness"
    }

    fn measures(&self, quantity: KnotQuantity) -> bool {
        quantity == KnotQuantity::Tip
    }

    fn residuals(
        &self,
        knots: &KnotView<'_>,
        k: usize,
        component: Component,
        out: &mut Residuals<'_>,
    ) {
        let (Component::Tip(d), Some(prev)) = (component, knots.previous(k, component)) else {
            return;
        };
        let r = knots.value(k, component) - prev;
        out.push(Residual::difference(r, self.weights[d]));
    }
}
