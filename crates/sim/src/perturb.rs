//! The plant's deviation from the controller's model: parameter perturbations (masses, stiffness,
//! damping, `K_prs` gain, pressure time constants), measurement noise and valve deadband, all
//! seeded. The nominal plant is the controller's model itself; the hardware-like presets are
//! model-mismatch studies.
//!
//! Every perturbed parameter is drawn as a factor uniform in `[1 - delta, 1 + delta]`, one per
//! parameter instance (per segment mass, per coordinate stiffness and damping, per chamber gain
//! and time constant), in a fixed order from one random stream of the seed; the noise comes from
//! a second stream, so changing noise levels does not change the sampled plant.

use serde::{Deserialize, Serialize};
use std::sync::Arc;

use softplan_model::{
    Chain, JointLimits, ParameterKind, PassiveElements, PressureActuation, RobotModel,
};

use crate::error::{SimError, check};
use softplan_model::Rng;

/// How the plant differs from the controller's model.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PlantSettings {
    /// Seed of every random draw of the run.
    pub seed: u64,
    /// Relative half-width of the mass factors (each segment's mass; a rigid link's inertia
    /// scales with its mass).
    pub mass: f64,
    /// Relative half-width of the joint-stiffness factors (per coordinate).
    pub stiffness: f64,
    /// Relative half-width of the joint-damping factors (per coordinate).
    pub damping: f64,
    /// Relative half-width of the pressure-to-torque gain factors (per chamber: its area).
    pub pressure_gain: f64,
    /// Relative half-width of the pressure time-constant factors (per chamber).
    pub tau_p: f64,
    /// Standard deviation of the joint-angle measurement noise \[rad\] (white, per sample of the
    /// joint controller; the paper measures angles with HTC Vive trackers).
    pub joint_noise: f64,
    /// Standard deviation of the pressure-sensor noise \[Pa\] (white, per pressure-loop sample;
    /// used by the pressure PID of PWM valves, the lag model has no pressure loop).
    pub pressure_noise: f64,
    /// Valve deadband, a fraction: PWM duties below it do not open a valve (orifice model);
    /// pressure errors below it times the chamber's range do not move the chamber (lag model).
    pub valve_deadband: f64,
    /// A constant generalized-force offset on the plant \[N m per coordinate\], the model error
    /// no parameter draw gives (an unmodelled load, a spring preload): the plant's dynamics are
    /// `M qdd + C qd + G + K q + D qd = K_prs p + torque_offset`. Empty (the default) or one
    /// value per coordinate; realised by moving the rest angles of the plant's springs,
    /// `q_rest = torque_offset / K`, so every coordinate with a nonzero offset needs a positive
    /// stiffness. Not drawn: applied as given.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub torque_offset: Vec<f64>,
}

impl Default for PlantSettings {
    fn default() -> Self {
        Self::nominal()
    }
}

/// One perturbed parameter, for the run record.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Perturbation {
    /// Dotted path in the robot description, e.g. `segment[2].stiffness\[1\]`.
    pub parameter: String,
    /// The controller model's value.
    pub nominal: f64,
    /// The plant's value.
    pub actual: f64,
    /// `actual / nominal`.
    pub factor: f64,
}

impl PlantSettings {
    /// Names accepted by [`Self::preset`].
    pub const PRESETS: &'static [&'static str] =
        &["nominal", "hardware-like", "hardware-like-severe"];

    /// The plant is the controller's model; no noise, no deadband.
    pub fn nominal() -> Self {
        PlantSettings {
            seed: 0,
            mass: 0.0,
            stiffness: 0.0,
            damping: 0.0,
            pressure_gain: 0.0,
            tau_p: 0.0,
            joint_noise: 0.0,
            pressure_noise: 0.0,
            valve_deadband: 0.0,
            torque_offset: Vec::new(),
        }
    }

    /// A plausible hardware mismatch: masses ±10 %, stiffness ±15 %, damping ±25 %, `K_prs` gain
    /// ±10 %, `tau_p` ±20 %, joint noise 0.002 rad (about 1 mm at a 0.5 m lever, the order of a
    /// Vive tracker's jitter), pressure noise 500 Pa, valve deadband 2 %.
    pub fn hardware_like() -> Self {
        PlantSettings {
            seed: 1,
            mass: 0.10,
            stiffness: 0.15,
            damping: 0.25,
            pressure_gain: 0.10,
            tau_p: 0.20,
            joint_noise: 0.002,
            pressure_noise: 500.0,
            valve_deadband: 0.02,
            torque_offset: Vec::new(),
        }
    }

    /// Twice the hardware-like mismatch (masses ±20 %, stiffness ±30 %, damping ±50 %, gain ±20 %,
    /// `tau_p` ±40 %), joint noise 0.004 rad, pressure noise 1 kPa, deadband 4 %.
    pub fn hardware_like_severe() -> Self {
        PlantSettings {
            seed: 1,
            mass: 0.20,
            stiffness: 0.30,
            damping: 0.50,
            pressure_gain: 0.20,
            tau_p: 0.40,
            joint_noise: 0.004,
            pressure_noise: 1000.0,
            valve_deadband: 0.04,
            torque_offset: Vec::new(),
        }
    }

    /// A named preset (see [`Self::PRESETS`]).
    pub fn preset(name: &str) -> Result<Self, SimError> {
        match name {
            "nominal" => Ok(Self::nominal()),
            "hardware-like" => Ok(Self::hardware_like()),
            "hardware-like-severe" => Ok(Self::hardware_like_severe()),
            _ => Err(SimError::UnknownPreset {
                kind: "plant",
                name: name.to_string(),
                known: Self::PRESETS.join(", "),
            }),
        }
    }

    /// Check every field.
    pub fn validate(&self) -> Result<(), SimError> {
        for (f, x) in [
            ("plant.mass", self.mass),
            ("plant.stiffness", self.stiffness),
            ("plant.damping", self.damping),
            ("plant.pressure_gain", self.pressure_gain),
            ("plant.tau_p", self.tau_p),
        ] {
            check::in_range(f, x, 0.0, 0.9)?;
        }
        check::non_negative("plant.joint_noise", self.joint_noise)?;
        check::non_negative("plant.pressure_noise", self.pressure_noise)?;
        check::in_range("plant.valve_deadband", self.valve_deadband, 0.0, 0.5)?;
        for (i, &d) in self.torque_offset.iter().enumerate() {
            if !d.is_finite() {
                return Err(SimError::invalid(
                    format!("plant.torque_offset[{i}]"),
                    d,
                    "must be finite",
                ));
            }
        }
        Ok(())
    }

    /// `true` when the plant's parameters equal the model's (noise and deadband aside).
    pub fn is_unperturbed(&self) -> bool {
        self.mass == 0.0
            && self.stiffness == 0.0
            && self.damping == 0.0
            && self.pressure_gain == 0.0
            && self.tau_p == 0.0
    }

    /// The plant's robot: `model` with its parameters perturbed and the torque offset applied,
    /// and the record of every draw.
    pub fn perturb(
        &self,
        model: &Arc<dyn RobotModel>,
    ) -> Result<(Arc<dyn RobotModel>, Vec<Perturbation>), SimError> {
        let (plant, record) = self.perturb_parameters(model)?;
        if self.torque_offset.iter().all(|&d| d == 0.0) {
            return Ok((plant, record));
        }
        Ok((
            Arc::new(OffsetPlant::new(plant, &self.torque_offset)?),
            record,
        ))
    }

    /// The plant's robot: `model` with its parameters perturbed, and the record of every draw.
    ///
    /// A model with the capability ([`RobotModel::as_perturbable`], a soft arm) is rebuilt from
    /// its parameters, each multiplied by its factor (named `<name> (plant, seed <seed>)`). Any
    /// other pressure-actuated model is used as it is when no parameter is perturbed, and refused
    /// with [`SimError::UnsupportedModel`] otherwise.
    fn perturb_parameters(
        &self,
        model: &Arc<dyn RobotModel>,
    ) -> Result<(Arc<dyn RobotModel>, Vec<Perturbation>), SimError> {
        self.validate()?;
        let Some(perturbable) = model.as_perturbable() else {
            if self.is_unperturbed() {
                return Ok((Arc::clone(model), Vec::new()));
            }
            return Err(SimError::UnsupportedModel {
                robot: model.name().to_string(),
                reason: "perturbing its parameters needs a model that can be rebuilt with \
                         changed parameters (softplan_model::PerturbableModel, as a soft arm \
                         is); use the nominal plant"
                    .into(),
            });
        };
        let mut rng = Rng::new(self.seed, 0x5eed_0001);
        let mut record = Vec::new();
        let mut values = Vec::new();
        for p in perturbable.parameters() {
            let delta = self.half_width(p.kind);
            let f = if delta > 0.0 {
                rng.uniform_in(1.0 - delta, 1.0 + delta)
            } else {
                1.0
            };
            let actual = p.value * f;
            if delta > 0.0 {
                record.push(Perturbation {
                    parameter: p.path,
                    nominal: p.value,
                    actual,
                    factor: f,
                });
            }
            values.push(actual);
        }
        let name = format!("{} (plant, seed {})", model.name(), self.seed);
        let plant = perturbable
            .with_parameters(&values, &name)
            .map_err(SimError::model("building the perturbed plant"))?;
        Ok((Arc::from(plant), record))
    }

    /// The relative half-width of the factors of one kind of parameter.
    fn half_width(&self, kind: ParameterKind) -> f64 {
        match kind {
            ParameterKind::Mass => self.mass,
            ParameterKind::Stiffness => self.stiffness,
            ParameterKind::Damping => self.damping,
            ParameterKind::PressureGain => self.pressure_gain,
            ParameterKind::PressureTimeConstant => self.tau_p,
            // A kind this build does not perturb keeps its value.
            _ => 0.0,
        }
    }
}

/// A plant with a constant generalized-force offset `d` (see [`PlantSettings::torque_offset`]):
/// the robot `inner` with its springs' rest angles at `d / K`, so that
/// `K (q - q_rest) = K q - d`. Everything else is `inner`'s.
#[derive(Debug)]
struct OffsetPlant {
    inner: Arc<dyn RobotModel>,
    passive: PassiveElements,
    name: String,
}

impl OffsetPlant {
    fn new(inner: Arc<dyn RobotModel>, offset: &[f64]) -> Result<Self, SimError> {
        let nq = inner.nq();
        if offset.len() != nq {
            return Err(SimError::DimensionMismatch {
                what: "plant.torque_offset".into(),
                expected: nq,
                got: offset.len(),
            });
        }
        let mut passive = inner.passive().cloned().unwrap_or(PassiveElements {
            stiffness: vec![0.0; nq],
            damping: vec![0.0; nq],
            rest: vec![0.0; nq],
        });
        for (i, &d) in offset.iter().enumerate() {
            if d == 0.0 {
                continue;
            }
            let k = passive.stiffness[i];
            if !(k.is_finite() && k > 0.0) {
                return Err(SimError::invalid(
                    format!("plant.torque_offset[{i}]"),
                    d,
                    format!(
                        "coordinate {i} of robot `{}` has no stiffness (K = {k}) to carry an offset",
                        inner.name()
                    ),
                ));
            }
            passive.rest[i] += d / k;
        }
        let name = format!("{} (torque offset)", inner.name());
        Ok(OffsetPlant {
            inner,
            passive,
            name,
        })
    }
}

impl RobotModel for OffsetPlant {
    fn name(&self) -> &str {
        &self.name
    }
    fn chain(&self) -> &Chain {
        self.inner.chain()
    }
    fn coordinate_names(&self) -> &[String] {
        self.inner.coordinate_names()
    }
    fn limits(&self) -> &JointLimits {
        self.inner.limits()
    }
    fn passive(&self) -> Option<&PassiveElements> {
        Some(&self.passive)
    }
    fn actuation(&self) -> Option<&PressureActuation> {
        self.inner.actuation()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use softplan_model::{PerturbableModel, SoftArm};

    #[test]
    fn nominal_changes_nothing_and_hardware_like_is_seeded() {
        let soft = SoftArm::default_robot();
        let arm: Arc<dyn RobotModel> = Arc::new(soft.clone());
        let (p, rec) = PlantSettings::nominal().perturb(&arm).unwrap();
        assert!(rec.is_empty());
        let params = |m: &Arc<dyn RobotModel>| m.as_perturbable().unwrap().parameters();
        assert_eq!(params(&p), soft.parameters());
        assert_eq!(p.name(), "bellows_arm (plant, seed 0)");
        let hw = PlantSettings::hardware_like();
        let (a, ra) = hw.perturb(&arm).unwrap();
        let (b, rb) = hw.perturb(&arm).unwrap();
        assert_eq!(ra, rb);
        assert_eq!(params(&a), params(&b));
        assert_ne!(params(&a), soft.parameters());
        // Every record names a parameter and holds the plant's value.
        let plant = params(&a);
        for r in &ra {
            assert!(
                plant
                    .iter()
                    .any(|x| x.path == r.parameter && x.value == r.actual)
            );
        }
        // 3 masses of soft joints + 2 links, 6 stiffness, 6 damping, 12 areas, 12 tau_p.
        assert_eq!(ra.len(), 5 + 6 + 6 + 12 + 12);
        for r in &ra {
            assert!((r.factor - 1.0).abs() <= 0.25 + 1e-12, "{r:?}");
        }
        let other = PlantSettings {
            seed: 2,
            ..hw.clone()
        };
        let (_, rc) = other.perturb(&arm).unwrap();
        assert_ne!(ra, rc);
    }

    #[test]
    fn a_torque_offset_is_a_constant_generalized_force_and_is_checked() {
        let arm: Arc<dyn RobotModel> = Arc::new(SoftArm::default_robot());
        let nq = arm.nq();
        let d: Vec<f64> = (0..nq).map(|i| 0.01 * (i as f64 - 2.0)).collect();
        let s = PlantSettings {
            torque_offset: d.clone(),
            ..PlantSettings::nominal()
        };
        let (plant, _) = s.perturb(&arm).unwrap();
        let q: Vec<f64> = (0..nq).map(|i| 0.1 * i as f64 - 0.2).collect();
        let qd: Vec<f64> = (0..nq).map(|i| 0.3 - 0.05 * i as f64).collect();
        let (mut a, mut b) = (vec![0.0; nq], vec![0.0; nq]);
        arm.passive().unwrap().torque(&q, &qd, &mut a);
        plant.passive().unwrap().torque(&q, &qd, &mut b);
        for i in 0..nq {
            // The passive torque opposes motion: the offset appears with the opposite sign.
            assert!(
                (a[i] - b[i] - d[i]).abs() < 1e-12,
                "{i}: {} vs {}",
                a[i] - b[i],
                d[i]
            );
        }
        // Zero offsets leave the plant untouched; a wrong length or a NaN is named.
        let (p0, _) = PlantSettings {
            torque_offset: vec![0.0; nq],
            ..PlantSettings::nominal()
        }
        .perturb(&arm)
        .unwrap();
        assert_eq!(p0.passive(), arm.passive());
        assert!(p0.as_perturbable().is_some());
        // A plant with an offset cannot be rebuilt from parameters (that would drop the offset):
        // perturbing it again is refused, not silently done without the offset.
        let (offset_plant, _) = s.perturb(&arm).unwrap();
        assert!(offset_plant.as_perturbable().is_none());
        let e = PlantSettings::hardware_like()
            .perturb(&offset_plant)
            .unwrap_err();
        assert!(matches!(e, SimError::UnsupportedModel { .. }), "{e}");
        let e = PlantSettings {
            torque_offset: vec![0.1],
            ..PlantSettings::nominal()
        }
        .perturb(&arm)
        .unwrap_err()
        .to_string();
        assert!(e.contains("plant.torque_offset"), "{e}");
        let mut bad = vec![0.0; nq];
        bad[2] = f64::NAN;
        let e = PlantSettings {
            torque_offset: bad,
            ..PlantSettings::nominal()
        }
        .validate()
        .unwrap_err()
        .to_string();
        assert!(e.contains("plant.torque_offset[2]"), "{e}");
    }
}
