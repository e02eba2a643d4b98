//! The smoothness terms of Eq. 2: a knot quantity's change from knot to knot.

use super::{Component, CostTerm, KnotQuantity, KnotView, Residual, Residuals};

/// `sum_k (v_k - v_{k-1})^T W (v_k - v_{k-1})` for one knot quantity `v` (the first knot against
/// the carried value), `W = diag(weights)`, one weight per component. Eq. 2 has two: the
/// Cartesian smoothness of the tip (`H`, [`Self::tip`], \[1/m^2\]) and the joint-space
/// smoothness of the design blocks (`R`, [`Self::blocks`], \[1/rad^2\]). Residuals
/// `v_k,i - v_{k-1},i`.
#[derive(Clone, Debug, PartialEq)]
pub struct Smoothness {
    quantity: KnotQuantity,
    weights: Vec<f64>,
}

impl Smoothness {
    /// The tip's step between consecutive knots, `H = diag(weights)` \[1/m^2\].
    pub fn tip(weights: [f64; 3]) -> Self {
        Smoothness {
            quantity: KnotQuantity::Tip,
            weights: weights.to_vec(),
        }
    }

    /// The design block's change between consecutive knots, `R = diag(weights)` \[1/rad^2\]
    /// (`nq` entries).
    pub fn blocks(weights: Vec<f64>) -> Self {
        Smoothness {
            quantity: KnotQuantity::Block,
            weights,
        }
    }

    /// The quantity it smooths.
    pub fn quantity(&self) -> KnotQuantity {
        self.quantity
    }
}

impl CostTerm for Smoothness {
    fn name(&self) -> &'static str {
        match self.quantity {
            KnotQuantity::Tip => "cartesian-smoothness",
            KnotQuantity::Block => "joint-smoothness",
            _ => "smoothness",
        }
    }

    fn measures(&self, quantity: KnotQuantity) -> bool {
        quantity == self.quantity
    }

    fn residuals(&self, knots: &KnotView<'_>, k: usize, c: Component, out: &mut Residuals<'_>) {
        let Some(prev) = knots.previous(k, c) else {
            return;
        };
        let r = knots.value(k, c) - prev;
        out.push(Residual::difference(r, self.weights[c.index()]));
    }
}
