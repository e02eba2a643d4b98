//! Joint trajectories and pressure series to and from ROS 2 messages and bags: the topic
//! names, the message each sample becomes, and the samples a recorded bag yields.
//!
//! Times: a sample at `t` [s] (softplan's trajectories start at `t = 0`) is written at
//! `start + round(t * 1e9)` ns; `time_from_start` of a JointTrajectory point is
//! `round(t * 1e9)` ns, its `header.stamp` the start. Reading back, `t = ns / 1e9`, so times
//! agree to 0.5 ns; every other number is written and read bit for bit.//!
//! The topic names are `topics.rs`; samples become messages and bags in `write.rs`, and a
//! recorded bag becomes samples again in `read.rs`; this file holds the plain series both
//! directions share and their checks.

pub mod read;
pub mod topics;
pub mod write;

use crate::error::InteropError;

/// Joint samples in plain form: `t` [s], `q` [rad], `qd` [rad/s], `qdd` [rad/s^2], one row
/// per sample, one column per name.
#[derive(Clone, Copy, Debug)]
pub struct JointSeries<'a> {
    /// Joint (coordinate) names.
    pub names: &'a [String],
    /// Sample times [s].
    pub t: &'a [f64],
    /// Positions.
    pub q: &'a [Vec<f64>],
    /// Velocities, if known.
    pub qd: Option<&'a [Vec<f64>]>,
    /// Accelerations, if known.
    pub qdd: Option<&'a [Vec<f64>]>,
}

/// Chamber pressures [Pa, gauge] at times [s].
#[derive(Clone, Copy, Debug)]
pub struct PressureSeries<'a> {
    /// Chamber names.
    pub chambers: &'a [String],
    /// Sample times [s].
    pub t: &'a [f64],
    /// Pressures, one row per sample.
    pub p: &'a [Vec<f64>],
}

/// Nanoseconds of `t` [s] (rounded), named `field` in errors.
pub fn nanos_of(t: f64, field: &str) -> Result<i64, InteropError> {
    if !t.is_finite() || t.abs() > 9.2e9 {
        return Err(InteropError::bad(
            field,
            t,
            "is not a finite time within ±9.2e9 s",
        ));
    }
    Ok((t * 1e9).round() as i64)
}

fn check_rows(what: &str, rows: &[Vec<f64>], n: usize, width: usize) -> Result<(), InteropError> {
    if rows.len() != n {
        return Err(InteropError::bad(
            what,
            format!("{} rows", rows.len()),
            format!("there are {n} sample times"),
        ));
    }
    for (j, r) in rows.iter().enumerate() {
        if r.len() != width {
            return Err(InteropError::bad(
                format!("{what}[{j}]"),
                format!("{} values", r.len()),
                format!("needs one per name ({width})"),
            ));
        }
        if let Some(i) = r.iter().position(|x| !x.is_finite()) {
            return Err(InteropError::bad(
                format!("{what}[{j}][{i}]"),
                r[i],
                "is not finite",
            ));
        }
    }
    Ok(())
}

fn check_times(what: &str, t: &[f64]) -> Result<Vec<i64>, InteropError> {
    let mut out = Vec::with_capacity(t.len());
    for (j, &x) in t.iter().enumerate() {
        let ns = nanos_of(x, &format!("{what}[{j}]"))?;
        if ns < 0 {
            return Err(InteropError::bad(
                format!("{what}[{j}]"),
                x,
                "is before the start (t < 0)",
            ));
        }
        if let Some(&prev) = out.last()
            && ns <= prev
        {
            return Err(InteropError::bad(
                format!("{what}[{j}]"),
                x,
                "does not increase by at least 1 ns over the sample before",
            ));
        }
        out.push(ns);
    }
    Ok(out)
}

impl JointSeries<'_> {
    fn validate(&self) -> Result<Vec<i64>, InteropError> {
        let ns = check_times("t", self.t)?;
        let (n, w) = (self.t.len(), self.names.len());
        check_rows("q", self.q, n, w)?;
        if let Some(v) = self.qd {
            check_rows("qd", v, n, w)?;
        }
        if let Some(v) = self.qdd {
            check_rows("qdd", v, n, w)?;
        }
        Ok(ns)
    }
}
