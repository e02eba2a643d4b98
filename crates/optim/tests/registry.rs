//! The registry lists every backend with metadata; settings round-trip through serde.

use softplan_optim::*;

#[test]
fn every_issue_backend_is_registered() {
    let names = backend_names();
    for n in [
        "cobyla",
        "sqp",
        "argmin-auglag-lbfgs",
        "nlopt-cobyla",
        "nlopt-slsqp",
        "nlopt-ccsaq",
        "nlopt-mma",
        "nlopt-auglag",
    ] {
        assert!(names.contains(&n), "{n} missing from {names:?}");
    }
    let mut sorted = names.clone();
    sorted.sort_unstable();
    sorted.dedup();
    assert_eq!(sorted.len(), names.len(), "duplicate names");
}

#[test]
fn built_flags_follow_features() {
    for b in backends() {
        let expect = b.feature.is_none() || cfg!(feature = "nlopt");
        assert_eq!(b.built, expect, "{}", b.name);
        assert!(b.inequality && b.bounds, "{}", b.name);
        if b.built {
            let o = create(b.name, &SolverSettings::default()).unwrap();
            assert_eq!(o.name(), b.name);
        }
    }
    assert!(!backend_info("cobyla").unwrap().uses_derivatives);
    assert!(backend_info("sqp").unwrap().uses_derivatives);
    assert!(backend_info("nonexistent").is_none());
}

#[test]
fn backend_list_serializes_to_json() {
    let json = serde_json::to_string(&backends()).unwrap();
    assert!(json.contains("\"name\":\"sqp\""));
    assert!(json.contains("\"uses_derivatives\""));
}

#[test]
fn settings_round_trip_and_defaults_fill_in() {
    let s = SolverSettings::default();
    let json = serde_json::to_string(&s).unwrap();
    let back: SolverSettings = serde_json::from_str(&json).unwrap();
    assert_eq!(s, back);
    let partial: SolverSettings =
        serde_json::from_str(r#"{"sqp": {"hessian": "exact", "max_iterations": 7}}"#).unwrap();
    assert_eq!(partial.sqp.hessian, HessianMode::Exact);
    assert_eq!(partial.sqp.max_iterations, 7);
    assert_eq!(partial.cobyla, CobylaSettings::default());
    assert!(
        serde_json::from_str::<SolverSettings>(r#"{"sqp": {"hesian": "exact"}}"#).is_err(),
        "unknown fields are rejected"
    );
}

#[test]
fn report_serializes() {
    let mut case = softplan_optim_testproblems::hs35();
    let r = create("sqp", &SolverSettings::default())
        .unwrap()
        .solve(&mut *case.problem, &WarmStart::new(case.x0.clone()), None)
        .unwrap();
    let json = serde_json::to_string(&r).unwrap();
    let back: Report = serde_json::from_str(&json).unwrap();
    assert_eq!(back.status, r.status);
    assert_eq!(back.x, r.x);
}
