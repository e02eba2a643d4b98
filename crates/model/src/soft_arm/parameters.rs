//! [`SoftArm`] as a [`PerturbableModel`]: its parameters are those of its description (per
//! segment its mass; per soft joint its stiffness and damping per axis, and per chamber its area
//! and time constant), and it is rebuilt from the edited description.

use super::SoftArm;
use super::description::Segment;
use crate::error::ModelError;
use crate::model::RobotModel;
use crate::perturbable::{Parameter, ParameterKind, PerturbableModel};

impl PerturbableModel for SoftArm {
    fn parameters(&self) -> Vec<Parameter> {
        let mut out = Vec::new();
        let mut push = |path: String, kind: ParameterKind, value: f64| {
            out.push(Parameter { path, kind, value });
        };
        for (si, seg) in self.description.segments.iter().enumerate() {
            match seg {
                Segment::SoftJoint(j) => {
                    push(format!("segment[{si}].mass"), ParameterKind::Mass, j.mass);
                    for a in 0..2 {
                        push(
                            format!("segment[{si}].stiffness[{a}]"),
                            ParameterKind::Stiffness,
                            j.stiffness[a],
                        );
                    }
                    for a in 0..2 {
                        push(
                            format!("segment[{si}].damping[{a}]"),
                            ParameterKind::Damping,
                            j.damping[a],
                        );
                    }
                    for (ci, c) in j.chambers.iter().enumerate() {
                        push(
                            format!("segment[{si}].chamber[{ci}].area"),
                            ParameterKind::PressureGain,
                            c.area,
                        );
                        push(
                            format!("segment[{si}].chamber[{ci}].tau_p"),
                            ParameterKind::PressureTimeConstant,
                            c.tau_p,
                        );
                    }
                }
                Segment::RigidLink(l) => {
                    push(format!("segment[{si}].mass"), ParameterKind::Mass, l.mass);
                }
            }
        }
        out
    }

    /// The description with the new values, compiled again. A rigid link's inertia scales with
    /// its mass (`new / old`, when the old mass is positive).
    fn with_parameters(
        &self,
        values: &[f64],
        name: &str,
    ) -> Result<Box<dyn RobotModel>, ModelError> {
        let n = self.parameters().len();
        if values.len() != n {
            return Err(ModelError::DimensionMismatch {
                what: "parameter values",
                expected: n,
                got: values.len(),
            });
        }
        let mut d = self.description.clone();
        let mut next = values.iter().copied();
        let mut take = |x: &mut f64| {
            if let Some(v) = next.next() {
                *x = v;
            }
        };
        for seg in d.segments.iter_mut() {
            match seg {
                Segment::SoftJoint(j) => {
                    take(&mut j.mass);
                    for a in 0..2 {
                        take(&mut j.stiffness[a]);
                    }
                    for a in 0..2 {
                        take(&mut j.damping[a]);
                    }
                    for c in j.chambers.iter_mut() {
                        take(&mut c.area);
                        take(&mut c.tau_p);
                    }
                }
                Segment::RigidLink(l) => {
                    let before = l.mass;
                    take(&mut l.mass);
                    if before > 0.0 {
                        let f = l.mass / before;
                        for x in l.inertia.iter_mut() {
                            *x *= f;
                        }
                    }
                }
            }
        }
        d.name = name.to_string();
        Ok(Box::new(SoftArm::from_description(d, name)?))
    }
}
