//! State estimation at the joint tick: the velocity filter on the noisy angles, the internal model
//! of the chamber lag, and the generalized-momentum disturbance observer.

use softplan_model::{Data, ModelError, PressureActuation, RobotModel, algorithms};

/// An alpha-beta observer per coordinate, driven by a known acceleration: predict
/// `q- = q + qd dt + a dt^2 / 2`, `qd- = qd + a dt` with `a` the acceleration the controller
/// commanded (the accepted horizon solution's, zero when there is none), then correct with the
/// innovation `e = q_meas - q-`: `q = q- + alpha e`, `qd = qd- + (beta / dt) e`. The gains put
/// both poles of the estimation error at `r = exp(-2 pi f dt)`: `alpha = 1 - r^2`,
/// `beta = (1 - r)^2`. Without the acceleration input (a constant-velocity model) a constant
/// acceleration `a` leaves a lag of `a dt^2 / beta` in the angle estimate (and a velocity bias),
/// 5 mrad at 10 rad/s^2 and 8 Hz; with it only the acceleration the arm did not follow is left
/// to the correction. (The arm's stiff, quasi-static joints make a prediction with the full
/// dynamics over a 5 ms tick unstable, so the kinematic model is used.)
#[derive(Clone, Debug)]
pub struct VelocityFilter {
    alpha: f64,
    beta: f64,
    q: Vec<f64>,
    qd: Vec<f64>,
    started: bool,
}

impl VelocityFilter {
    /// A filter of bandwidth `bandwidth_hz` at period `dt` for `nq` coordinates.
    pub fn new(nq: usize, bandwidth_hz: f64, dt: f64) -> Self {
        let r = (-std::f64::consts::TAU * bandwidth_hz * dt).exp();
        VelocityFilter {
            alpha: 1.0 - r * r,
            beta: (1.0 - r) * (1.0 - r),
            q: vec![0.0; nq],
            qd: vec![0.0; nq],
            started: false,
        }
    }

    /// One tick: the measured angles and the commanded acceleration over the tick (`None`:
    /// zero).
    pub fn update(&mut self, q_meas: &[f64], accel: Option<&[f64]>, dt: f64) {
        if !self.started {
            self.q.copy_from_slice(q_meas);
            self.qd.iter_mut().for_each(|v| *v = 0.0);
            self.started = true;
            return;
        }
        for i in 0..self.q.len() {
            let a = accel.map_or(0.0, |a| a[i]);
            let qp = self.q[i] + self.qd[i] * dt + 0.5 * a * dt * dt;
            let e = q_meas[i] - qp;
            self.q[i] = qp + self.alpha * e;
            self.qd[i] += a * dt + self.beta / dt * e;
        }
    }

    /// Filtered angles \[rad\].
    pub fn angles(&self) -> &[f64] {
        &self.q
    }
    /// Filtered velocities \[rad/s\].
    pub fn velocities(&self) -> &[f64] {
        &self.qd
    }
}

/// The generalized-momentum observer (De Luca's residual): with `p = M(q) qd`,
/// `dp/dt = tau_act + d - (C qd + G) - (K (q - q_rest) + D qd) + dM/dt qd`, the residual
/// `r = K_o (p - p(0) - int (tau_act + r - C qd - G - K q - D qd + dM/dt qd) dt)` follows the
/// disturbance `d` through a first-order lag of rate `K_o` \[1/s\]. `tau_act = K_prs p_meas` from
/// the measured pressures; `dM/dt qd` is the finite difference of `M` over the tick. It starts
/// from the static residual at the first tick (a bumpless start at rest).
#[derive(Clone, Debug)]
pub struct MomentumObserver {
    gain: f64,
    d: Vec<f64>,
    integral: Vec<f64>,
    mom0: Vec<f64>,
    m_prev: Vec<f64>,
    tau: Vec<f64>,
    passive: Vec<f64>,
    nle: Vec<f64>,
    mom: Vec<f64>,
    started: bool,
}

impl MomentumObserver {
    /// An observer of bandwidth `bandwidth_hz` for `nq` coordinates.
    pub fn new(nq: usize, bandwidth_hz: f64) -> Self {
        MomentumObserver {
            gain: std::f64::consts::TAU * bandwidth_hz,
            d: vec![0.0; nq],
            integral: vec![0.0; nq],
            mom0: vec![0.0; nq],
            m_prev: vec![0.0; nq * nq],
            tau: vec![0.0; nq],
            passive: vec![0.0; nq],
            nle: vec![0.0; nq],
            mom: vec![0.0; nq],
            started: false,
        }
    }

    /// One tick at the filtered state `(q, qd)` with the measured pressures `p_meas`.
    #[allow(clippy::too_many_arguments)]
    pub fn update(
        &mut self,
        model: &dyn RobotModel,
        act: &PressureActuation,
        data: &mut Data,
        q: &[f64],
        qd: &[f64],
        p_meas: &[f64],
        dt: f64,
    ) -> Result<(), ModelError> {
        let nq = q.len();
        act.torque(p_meas, &mut self.tau);
        match model.passive() {
            Some(p) => p.torque(q, qd, &mut self.passive),
            None => self.passive.iter_mut().for_each(|v| *v = 0.0),
        }
        algorithms::bias(model, data, q, qd)?;
        self.nle.copy_from_slice(data.nle.as_slice());
        let m = algorithms::mass_matrix(model, data, q)?;
        for i in 0..nq {
            self.mom[i] = (0..nq).map(|j| m[(i, j)] * qd[j]).sum();
        }
        let (nle, mom) = (&self.nle, &self.mom);
        if !self.started {
            for i in 0..nq {
                self.d[i] = nle[i] + self.passive[i] - self.tau[i];
                self.mom0[i] = mom[i];
                self.integral[i] = -self.d[i] / self.gain;
            }
        } else {
            for i in 0..nq {
                let mdot: f64 = (0..nq)
                    .map(|j| (m[(i, j)] - self.m_prev[i * nq + j]) / dt * qd[j])
                    .sum();
                self.integral[i] +=
                    (self.tau[i] + self.d[i] - nle[i] - self.passive[i] + mdot) * dt;
                self.d[i] = self.gain * (mom[i] - self.mom0[i] - self.integral[i]);
            }
        }
        for i in 0..nq {
            for j in 0..nq {
                self.m_prev[i * nq + j] = m[(i, j)];
            }
        }
        self.started = true;
        Ok(())
    }

    /// The disturbance estimate \[N m\] (generalized forces, one per coordinate).
    pub fn disturbance(&self) -> &[f64] {
        &self.d
    }
}
