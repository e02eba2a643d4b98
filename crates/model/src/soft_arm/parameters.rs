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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::algorithms::rnea;

    #[test]
    fn parameters_round_trip_and_are_checked() {
        let arm = SoftArm::default_robot();
        let p = arm.parameters();
        // 3 soft-joint masses + 2 link masses, 6 stiffness, 6 damping, 12 areas, 12 tau_p.
        assert_eq!(p.len(), 5 + 6 + 6 + 12 + 12);
        assert_eq!(p[0].path, "segment[0].mass");
        assert_eq!(p[0].kind, ParameterKind::Mass);
        let values: Vec<f64> = p.iter().map(|x| x.value).collect();
        // The same values rebuild the same model.
        let same = arm.with_parameters(&values, "same").unwrap();
        assert_eq!(same.name(), "same");
        let q = [0.1, -0.2, 0.3, 0.0, 0.2, -0.1];
        let a = rnea(&arm, &mut arm.create_data(), &q, &q, &q)
            .unwrap()
            .clone();
        let b = rnea(same.as_ref(), &mut same.create_data(), &q, &q, &q)
            .unwrap()
            .clone();
        assert_eq!(a, b);
        // A doubled link mass doubles that link's inertia too.
        let link = p
            .iter()
            .position(|x| x.kind == ParameterKind::Mass && x.path == "segment[1].mass")
            .unwrap();
        let mut heavier = values.clone();
        heavier[link] *= 2.0;
        let h = arm.with_parameters(&heavier, "heavier").unwrap();
        let hp = h.as_perturbable().unwrap().parameters();
        assert_eq!(hp[link].value, 2.0 * values[link]);
        assert!(h.chain().total_mass() > arm.chain().total_mass());
        // Wrong lengths and invalid values are typed errors.
        let e = arm.with_parameters(&values[1..], "short").unwrap_err();
        assert!(matches!(e, ModelError::DimensionMismatch { .. }), "{e:?}");
        let mut bad = values;
        bad[0] = -1.0;
        let e = arm.with_parameters(&bad, "bad").unwrap_err();
        assert!(e.to_string().contains("segment[0].mass"), "{e}");
    }
}
