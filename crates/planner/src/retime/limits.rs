//! The limits a retiming honours, per chamber, from the model's chambers and the settings: the
//! pressure bounds with the margin, and the rate rows' parameter (the lag's `kappa` or the
//! constant box's rate, with the margin), at the control period.

use softplan_model::PressureActuation;

use super::rows::RateRows;
use super::settings::RetimeSettings;
use crate::settings::RateLimit;

/// Per-chamber limits of one retiming.
#[derive(Clone, Debug)]
pub struct Limits {
    /// `p_min + m (p_max - p_min)` [Pa].
    pub lo: Vec<f64>,
    /// `p_max - m (p_max - p_min)` [Pa].
    pub hi: Vec<f64>,
    /// `p_max - p_min` [Pa].
    pub range: Vec<f64>,
    /// Which rate rows.
    pub rows: RateRows,
    /// Lag: `kappa = ln(1 + h / tau_p) / h` [1/s]; box: the rate times `1 - m` [Pa/s]; empty
    /// without rate rows.
    pub rate: Vec<f64>,
    /// The control period `h` [s].
    pub period_s: f64,
}

impl Limits {
    /// The limits of `act`'s chambers under `settings`.
    pub fn new(act: &PressureActuation, settings: &RetimeSettings) -> Self {
        let m = settings.pressure_margin;
        let h = settings.control_period_s();
        let ch = act.chambers();
        let range: Vec<f64> = ch.iter().map(|c| c.p_max - c.p_min).collect();
        let lo = ch
            .iter()
            .zip(&range)
            .map(|(c, r)| c.p_min + m * r)
            .collect();
        let hi = ch
            .iter()
            .zip(&range)
            .map(|(c, r)| c.p_max - m * r)
            .collect();
        let (rows, rate) = match settings.rate_limit {
            None => (RateRows::None, Vec::new()),
            Some(RateLimit::Lag) => (
                RateRows::Lag,
                ch.iter().map(|c| (h / c.tau_p).ln_1p() / h).collect(),
            ),
            Some(RateLimit::ConstantBox { rate_pa_s }) => (
                RateRows::Box,
                ch.iter()
                    .zip(&range)
                    .map(|(c, r)| (1.0 - m) * rate_pa_s.unwrap_or(r / c.tau_p))
                    .collect(),
            ),
        };
        Limits {
            lo,
            hi,
            range,
            rows,
            rate,
            period_s: h,
        }
    }
}
