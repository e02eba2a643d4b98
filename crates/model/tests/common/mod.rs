//! Helpers shared by the integration tests.
#![allow(dead_code)]

use std::path::PathBuf;

use nalgebra::DMatrix;
use softplan_model::{Rng, RobotModel, SoftArm, UrdfChain};

/// Path of a test fixture in `tests/data`.
pub fn data(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests")
        .join("data")
        .join(name)
}

/// The Panda-like 7-DOF fixture (tip: panda_hand).
pub fn panda() -> UrdfChain {
    UrdfChain::from_path(&data("panda_like.urdf"), None).unwrap()
}

/// The double-pendulum fixture (tip: its `tip` link).
pub fn pendulum() -> UrdfChain {
    UrdfChain::from_path(&data("double_pendulum.urdf"), None).unwrap()
}

/// The mixed-joint fixture (prismatic, continuous, revolute, fixed; tip: `tool`).
pub fn mixed() -> UrdfChain {
    UrdfChain::from_path(&data("mixed_chain.urdf"), None).unwrap()
}

/// Every robot model the conformance checks run on, with a name and a sampler scale for `q`.
pub fn all_models() -> Vec<(&'static str, Box<dyn RobotModel>)> {
    vec![
        ("bellows_arm", Box::new(SoftArm::default_robot())),
        ("double_pendulum", Box::new(pendulum())),
        ("panda_like", Box::new(panda())),
        ("mixed_chain", Box::new(mixed())),
    ]
}

/// The tests' generator: the model's seeded [`Rng`] (stream 0 of `seed`).
pub fn rng(seed: u64) -> Rng {
    Rng::new(seed, 0)
}

/// A uniform sample in [-1, 1).
pub fn symmetric(rng: &mut Rng) -> f64 {
    rng.uniform_in(-1.0, 1.0)
}

/// A configuration inside the limits (or within ±`scale` where unlimited).
pub fn sample_q(model: &dyn RobotModel, rng: &mut Rng, scale: f64) -> Vec<f64> {
    let lim = model.limits();
    (0..model.nq())
        .map(|i| {
            let (lo, hi) = (lim.lower[i].max(-scale), lim.upper[i].min(scale));
            rng.uniform_in(lo, hi)
        })
        .collect()
}

/// A vector of uniform samples in ±`scale`.
pub fn sample(n: usize, rng: &mut Rng, scale: f64) -> Vec<f64> {
    (0..n).map(|_| scale * symmetric(rng)).collect()
}

/// `max |a - b|` over all entries, relative to `max(1, max |b|)`.
pub fn rel_err(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    assert_eq!(a.shape(), b.shape());
    let scale = b.amax().max(1.0);
    (a - b).amax() / scale
}

/// A matrix from nested JSON arrays.
pub fn json_matrix(v: &serde_json::Value) -> DMatrix<f64> {
    let rows: Vec<Vec<f64>> = v
        .as_array()
        .unwrap()
        .iter()
        .map(|r| {
            r.as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect()
        })
        .collect();
    DMatrix::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
}

/// A vector from a JSON array.
pub fn json_vec(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}
