//! Tracking-error statistics in the form of the paper's Tables I and II: the mean, median and
//! maximum of `|e_x|`, `|e_y|`, `|e_z|` and of the total magnitude `|e|`, in metres, where
//! `e(t) = tip_executed(t) - tip_reference(t)`.
//!
//! Time alignment: both tips are sampled at the joint-controller ticks `t_j = t_0 + j / f_joint`
//! (the reference's clock; `t_0` its first knot), the executed tip from the plant's true `q(t_j)`
//! (no measurement noise) through the plant model's forward kinematics, the reference tip from the
//! resampled `q_ref(t_j)` through the controller model's. No time shift, no nearest-point
//! matching: a lagging arm counts its lag as error, as in the paper's tables. The median of an
//! even count is the mean of the two middle values ([`median`]).
//!
//! Distributions over runs and solve times (the Monte-Carlo study, the replanner's solve-time
//! figures) use the nearest-rank quantile [`quantile`] instead: a value that occurred.

use serde::{Deserialize, Serialize};

/// One statistic per axis and for the magnitude \[m\].
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Axes {
    /// `|e_x|` \[m\].
    pub x: f64,
    /// `|e_y|` \[m\].
    pub y: f64,
    /// `|e_z|` \[m\].
    pub z: f64,
    /// `|e|` \[m\].
    pub total: f64,
}

impl Axes {
    /// The four statistics, in the order of the paper's columns (x, y, z, total) \[m\].
    pub const fn new(x: f64, y: f64, z: f64, total: f64) -> Self {
        Axes { x, y, z, total }
    }
}

/// A table in the paper's layout: mean, median and max rows \[m\].
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ErrorTable {
    /// Start of the window (reference clock) \[s\].
    pub t_start: f64,
    /// End of the window \[s\].
    pub t_end: f64,
    /// Number of samples.
    pub samples: usize,
    /// Mean absolute errors.
    pub mean: Axes,
    /// Median absolute errors.
    pub median: Axes,
    /// Maximum absolute errors.
    pub max: Axes,
}

/// The median of `v` (sorted in place): the middle value, or the mean of the two middle values
/// of an even count; 0 when empty. The tables' median.
pub fn median(v: &mut [f64]) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// The nearest-rank `p`-quantile of values already sorted ascending: the smallest value with at
/// least a fraction `p` of the values at or below it, `sorted[ceil(p n) - 1]` (the first value
/// for `p <= 1/n`, the last for `p >= 1`); 0 when empty.
pub fn quantile_of_sorted(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return 0.0;
    }
    let i = ((p * sorted.len() as f64).ceil() as usize).clamp(1, sorted.len()) - 1;
    sorted[i]
}

/// The nearest-rank `p`-quantile of `values` in any order (see [`quantile_of_sorted`]); 0 when
/// empty.
pub fn quantile(values: &[f64], p: f64) -> f64 {
    let mut s = values.to_vec();
    s.sort_by(f64::total_cmp);
    quantile_of_sorted(&s, p)
}

impl ErrorTable {
    /// A table known only by its three rows, such as published numbers: no time window
    /// (`t_start = t_end = 0`) and no samples.
    pub const fn from_rows(mean: Axes, median: Axes, max: Axes) -> Self {
        ErrorTable {
            t_start: 0.0,
            t_end: 0.0,
            samples: 0,
            mean,
            median,
            max,
        }
    }

    /// Statistics of the tip errors `executed - reference` at the sample times `t`.
    pub fn from_tips(t: &[f64], executed: &[[f64; 3]], reference: &[[f64; 3]]) -> Self {
        let n = t.len().min(executed.len()).min(reference.len());
        if n == 0 {
            return ErrorTable::default();
        }
        let mut cols: [Vec<f64>; 4] = std::array::from_fn(|_| Vec::with_capacity(n));
        for k in 0..n {
            let e = [
                executed[k][0] - reference[k][0],
                executed[k][1] - reference[k][1],
                executed[k][2] - reference[k][2],
            ];
            for a in 0..3 {
                cols[a].push(e[a].abs());
            }
            cols[3].push((e[0] * e[0] + e[1] * e[1] + e[2] * e[2]).sqrt());
        }
        let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
        let max = |v: &[f64]| v.iter().copied().fold(0.0, f64::max);
        let mk = |f: &dyn Fn(&[f64]) -> f64, c: &[Vec<f64>; 4]| Axes {
            x: f(&c[0]),
            y: f(&c[1]),
            z: f(&c[2]),
            total: f(&c[3]),
        };
        let mean_a = mk(&mean, &cols);
        let max_a = mk(&max, &cols);
        let median_a = Axes {
            x: median(&mut cols[0]),
            y: median(&mut cols[1]),
            z: median(&mut cols[2]),
            total: median(&mut cols[3]),
        };
        ErrorTable {
            t_start: t[0],
            t_end: t[n - 1],
            samples: n,
            mean: mean_a,
            median: median_a,
            max: max_a,
        }
    }

    /// The table as CSV lines in the paper's layout (`statistic,x,y,z,total`), with `label`
    /// prefixed to each row's name.
    pub fn csv_rows(&self, label: &str) -> String {
        let mut s = String::new();
        for (name, a) in [
            ("mean", &self.mean),
            ("median", &self.median),
            ("max", &self.max),
        ] {
            s.push_str(&format!(
                "{label}{name},{:.6},{:.6},{:.6},{:.6}\n",
                a.x, a.y, a.z, a.total
            ));
        }
        s
    }
}

/// The statistics of a run.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TrackingStatistics {
    /// Over the whole run: the reference and the settling hold after it.
    pub overall: ErrorTable,
    /// Over the reference's own span only (absent for a step, whose span is a single instant).
    pub reference_span: Option<ErrorTable>,
    /// `|e|` at the end of the run \[m\].
    pub final_error: f64,
}

impl TrackingStatistics {
    /// The paper-style CSV (`window,statistic,x,y,z,total`, metres).
    pub fn to_csv(&self) -> String {
        let mut s = String::from("window,statistic,x_m,y_m,z_m,total_m\n");
        s.push_str(&self.overall.csv_rows("overall,"));
        if let Some(r) = &self.reference_span {
            s.push_str(&r.csv_rows("reference-span,"));
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn statistics_match_a_hand_computation() {
        let t = [0.0, 1.0, 2.0, 3.0];
        let r = [[0.0; 3]; 4];
        let e = [
            [3.0, 0.0, 4.0],
            [-1.0, 0.0, 0.0],
            [0.0, 2.0, 0.0],
            [0.0, 0.0, -1.0],
        ];
        let s = ErrorTable::from_tips(&t, &e, &r);
        assert_eq!(s.samples, 4);
        assert!((s.mean.x - 1.0).abs() < 1e-15);
        assert!((s.mean.total - 2.25).abs() < 1e-15);
        assert!((s.median.total - 1.5).abs() < 1e-15);
        assert!((s.median.x - 0.5).abs() < 1e-15);
        assert_eq!(s.max.total, 5.0);
        assert_eq!(s.max.z, 4.0);
    }

    #[test]
    fn quantiles_are_nearest_rank_and_the_median_averages_an_even_middle() {
        assert_eq!(quantile(&[3.0, 1.0, 2.0], 0.5), 2.0);
        assert_eq!(quantile(&[1.0, 2.0, 3.0, 4.0], 0.5), 2.0);
        assert_eq!(quantile(&[1.0, 2.0, 3.0, 4.0], 0.95), 4.0);
        assert_eq!(quantile(&[1.0, 2.0, 3.0, 4.0], 0.0), 1.0);
        assert_eq!(quantile(&[], 0.5), 0.0);
        // 100 values 1..=100: the p99 is the 99th.
        let v: Vec<f64> = (1..=100).rev().map(f64::from).collect();
        assert_eq!(quantile(&v, 0.99), 99.0);
        assert_eq!(quantile_of_sorted(&[5.0], 0.99), 5.0);
        assert_eq!(median(&mut [4.0, 1.0, 3.0, 2.0]), 2.5);
        assert_eq!(median(&mut [4.0, 1.0, 3.0]), 3.0);
        assert_eq!(median(&mut []), 0.0);
    }

    #[test]
    fn a_table_from_rows_holds_them_without_a_window() {
        const T: ErrorTable = ErrorTable::from_rows(
            Axes::new(0.1, 0.2, 0.3, 0.4),
            Axes::new(0.01, 0.02, 0.03, 0.04),
            Axes::new(1.0, 2.0, 3.0, 4.0),
        );
        assert_eq!(
            T.mean,
            Axes {
                x: 0.1,
                y: 0.2,
                z: 0.3,
                total: 0.4
            }
        );
        assert_eq!(T.median.z, 0.03);
        assert_eq!(T.max.total, 4.0);
        assert_eq!((T.t_start, T.t_end, T.samples), (0.0, 0.0, 0));
    }
}
