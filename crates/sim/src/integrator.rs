//! Fixed-step integration settings of the plant.
//!
//! Stability at the default 1 kHz control period (model-spec §2.5: the fastest mode of the default
//! arm is about -840 1/s): explicit Euler would need `dt < 2.4 ms`, classic RK4 `dt < 3.3 ms`; every
//! method below is stable at 1 ms with one sub-step (the IMEX and semi-implicit ones take the
//! damping implicitly); sub-steps buy accuracy (or stability for stiffer robots and valves).

use serde::{Deserialize, Serialize};

use crate::error::SimError;

/// The integration scheme of the plant state `(q, qd, p)`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum IntegratorMethod {
    /// Classic fourth-order Runge-Kutta on `(q, qd, p)`, four forward-dynamics evaluations per
    /// sub-step; valve inputs held over the sub-step. Stable for `|lambda| h < 2.78`.
    Rk4,
    /// Semi-implicit (symplectic) Euler, one forward-dynamics evaluation per sub-step:
    /// `(M + h D) (qd' - qd) = h (K_prs p - C qd - G - K q - D qd)`, `q' = q + h qd'` (damping
    /// implicit, so the damping-dominated fast mode is unconditionally stable), and a linearly
    /// implicit Euler step `p' = p + h f / (1 - h df/dp)` per chamber. First order; energy
    /// error bounded but `O(h)`.
    SemiImplicitEuler,
    /// Implicit-explicit Euler, one bias evaluation per sub-step and the mass matrix held over
    /// `mass_matrix_interval` sub-steps: the chamber pressures take a linearly implicit Euler step
    /// `p' = p + h f / (1 - h min(df/dp, 0))`, then the arm a backward Euler step in the linear
    /// spring and damper with the pressure torque at `p'` and the nonlinear effects `C qd + G`
    /// explicit: `(M + h D + h^2 K) dv = h (K_prs p' - C qd - G - K (q - q_rest) - (D + h K) qd)`,
    /// `qd' = qd + dv`, `q' = q + h qd'`. First order; the factor of `M + h D + h^2 K` is
    /// computed once per mass-matrix refresh. The backward Euler step is what makes it
    /// dissipative (an undamped, unactuated swing loses energy, never gains it).
    ImexEuler,
    /// Verlet-IMEX (the default's scheme, without its guard): velocity Verlet with the damping
    /// implicit, one bias evaluation per sub-step. Chambers first, by the linearly implicit
    /// trapezoidal rule `p' = p + h f / (1 - h/2 min(df/dp, 0))` at the old `(q, qd)`; then the kick
    /// `v_half = qd + h/2 a`, the drift `q' = q + h v_half`, the nonlinear effects
    /// `C qd + G` at `(q', qd + h a)` (one RNEA pass), and the second kick with the damping
    /// implicit, `(M + h/2 D) qd' = M v_half + h/2 (K_prs p' - C qd - G - K (q' - q_rest))`, which
    /// gives the next step's `a` (first same as last). Over a step the damping is trapezoidal
    /// (A-stable: the damping-dominated fast mode is stable at any step), the spring and gravity
    /// are Stoermer-Verlet (stable for `omega h < 2`; the default arm's stiffest undamped
    /// frequency is about 110 rad/s). `M` is evaluated exactly every `mass_matrix_interval`
    /// sub-steps and extrapolated linearly in time from the last two evaluations in between
    /// (error `O((interval h)^2)`). Second order. Not strictly dissipative: undamped, the energy
    /// oscillates by `O(h^2)` about its start (bounded, no drift); see `docs/simulation.md`.
    ImexVerlet,
    /// [`Self::ImexVerlet`] (same mass-matrix schedule) with an energy guard, dissipative by
    /// construction: after every sub-step the exact energy
    /// `E = 1/2 qd^T M(q) qd + V_gravity + V_spring` of the new state is computed by one O(n)
    /// sweep over the bodies (`softplan_model::algorithms::energy_at_last_configuration`, on the
    /// kinematics of the step's own bias pass; the exact `M(q)`, not the extrapolated one the
    /// kick used); where `E` exceeds the previous sub-step's energy plus the work of the chamber
    /// torques and the damping over the sub-step (`dq^T K_prs (p + p')/2 - h v_mid^T D v_mid`,
    /// `v_mid = (qd + qd')/2`), the velocities are scaled down to remove the excess. The discrete
    /// energy can therefore never grow beyond the work put in: an undamped, unactuated arm never
    /// gains energy. The guard removes only the scheme's own per-step energy excess; it
    /// accumulates to a numerical dissipation (see `docs/simulation.md` for the measured figures
    /// and the effect on the tracked tip).
    ImexVerletGuarded,
}

/// Integrator settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct IntegratorSettings {
    /// The scheme.
    pub method: IntegratorMethod,
    /// Integration sub-steps per pressure-controller period (>= 1).
    pub substeps: u32,
    /// Re-evaluate the mass matrix every this many sub-steps (1 = at every evaluation, exact);
    /// in between, `M` (and its factorization) is held and only the bias `C qd + G` is
    /// re-evaluated. A speed/accuracy trade-off: `M` varies slowly with `q`.
    pub mass_matrix_interval: u32,
}

impl Default for IntegratorSettings {
    fn default() -> Self {
        IntegratorSettings {
            method: IntegratorMethod::ImexVerletGuarded,
            substeps: 1,
            mass_matrix_interval: Self::GUARDED_MASS_MATRIX_INTERVAL,
        }
    }
}

impl IntegratorSettings {
    /// Names accepted by [`Self::preset`].
    pub const PRESETS: &'static [&'static str] = &[
        "imex",
        "imex-guarded",
        "imex-euler",
        "rk4",
        "rk4-fine",
        "fast",
    ];

    /// Mass-matrix interval of the `imex` and `imex-euler` presets (sub-steps; 5 ms at 1 kHz, one
    /// joint tick of the default 200 Hz joint loop).
    pub const IMEX_MASS_MATRIX_INTERVAL: u32 = 5;

    /// Mass-matrix interval of the `imex-guarded` preset, the default (sub-steps; 10 ms at 1 kHz):
    /// the guard's energy is exact whatever the interval (it does not use the extrapolated `M`),
    /// so the interval only trades accuracy (measured in docs/simulation.md) for speed.
    pub const GUARDED_MASS_MATRIX_INTERVAL: u32 = 10;

    /// Named presets: `imex-guarded` (the default: Verlet-IMEX, second order, mass matrix
    /// evaluated every 10 sub-steps and extrapolated in between, with the exact-energy guard:
    /// dissipative by construction), `imex` (Verlet-IMEX without the guard, mass matrix every 5
    /// sub-steps: closer to `rk4-fine`, energy bounded but not strictly non-increasing),
    /// `imex-euler` (IMEX Euler, first order and strictly dissipative, mass matrix every 5
    /// sub-steps, held), `rk4` (RK4, one sub-step, exact mass matrix), `rk4-fine` (RK4 with 4
    /// sub-steps, the reference for accuracy checks), `fast` (semi-implicit Euler, one sub-step,
    /// mass matrix refreshed every 4 sub-steps).
    pub fn preset(name: &str) -> Result<Self, SimError> {
        match name {
            "imex" => Ok(IntegratorSettings {
                method: IntegratorMethod::ImexVerlet,
                substeps: 1,
                mass_matrix_interval: Self::IMEX_MASS_MATRIX_INTERVAL,
            }),
            "rk4" => Ok(Self::rk4()),
            "rk4-fine" => Ok(IntegratorSettings {
                substeps: 4,
                ..Self::rk4()
            }),
            "fast" => Ok(Self::fast()),
            "imex-guarded" => Ok(Self::default()),
            "imex-euler" => Ok(IntegratorSettings {
                method: IntegratorMethod::ImexEuler,
                substeps: 1,
                mass_matrix_interval: Self::IMEX_MASS_MATRIX_INTERVAL,
            }),
            _ => Err(SimError::UnknownPreset {
                kind: "integrator",
                name: name.to_string(),
                known: Self::PRESETS.join(", "),
            }),
        }
    }

    /// The `rk4` preset.
    pub fn rk4() -> Self {
        IntegratorSettings {
            method: IntegratorMethod::Rk4,
            substeps: 1,
            mass_matrix_interval: 1,
        }
    }

    /// The `fast` preset.
    pub fn fast() -> Self {
        IntegratorSettings {
            method: IntegratorMethod::SemiImplicitEuler,
            substeps: 1,
            mass_matrix_interval: 4,
        }
    }

    /// Check every field.
    pub fn validate(&self) -> Result<(), SimError> {
        if self.substeps == 0 || self.substeps > 1000 {
            return Err(SimError::invalid(
                "integrator.substeps",
                self.substeps,
                "must lie in 1..=1000",
            ));
        }
        if self.mass_matrix_interval == 0 {
            return Err(SimError::invalid(
                "integrator.mass_matrix_interval",
                self.mass_matrix_interval,
                "must be at least 1",
            ));
        }
        Ok(())
    }
}
