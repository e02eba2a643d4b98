//! The backend registry: every backend by name, with metadata, buildable from a string.
//!
//! Adding a backend is one [`Entry`] line in [`REGISTRY`]; the conformance suite in
//! `tests/conformance.rs` runs every registered, built backend.

use serde::Serialize;

use crate::{OptimError, Optimizer, SolverSettings};

/// What the registry knows about a backend (printed by `softplan solvers`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct BackendInfo {
    /// Registry name, as passed to [`create`].
    pub name: &'static str,
    /// One-line description.
    pub summary: &'static str,
    /// Uses first derivatives (from the problem, or finite differences if missing).
    pub uses_derivatives: bool,
    /// Takes inequality constraints `g(x) <= 0`.
    pub inequality: bool,
    /// Takes equality constraints `h(x) = 0`.
    pub equality: bool,
    /// Takes box bounds.
    pub bounds: bool,
    /// Compiled into this build.
    pub built: bool,
    /// The cargo feature that enables it, if any.
    pub feature: Option<&'static str>,
    /// Which field of [`SolverSettings`] configures it.
    pub settings: &'static str,
}

/// Constructor of a backend from the settings bundle.
pub type MakeFn = fn(&SolverSettings) -> Result<Box<dyn Optimizer>, OptimError>;

/// One registry line.
#[derive(Clone, Copy)]
pub struct Entry {
    /// Metadata.
    pub info: BackendInfo,
    /// Constructor (returns [`OptimError::BackendNotBuilt`] when `info.built` is false).
    pub make: MakeFn,
}

impl std::fmt::Debug for Entry {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.info.fmt(f)
    }
}

const NLOPT_BUILT: bool = cfg!(feature = "nlopt");

/// Shorthand for a registry line's metadata.
#[allow(clippy::too_many_arguments)]
const fn info(
    name: &'static str,
    summary: &'static str,
    uses_derivatives: bool,
    equality: bool,
    built: bool,
    feature: Option<&'static str>,
    settings: &'static str,
) -> BackendInfo {
    BackendInfo {
        name,
        summary,
        uses_derivatives,
        inequality: true,
        equality,
        bounds: true,
        built,
        feature,
        settings,
    }
}

fn make_cobyla(s: &SolverSettings) -> Result<Box<dyn Optimizer>, OptimError> {
    Ok(Box::new(crate::backends::cobyla::Cobyla::new(
        s.cobyla.clone(),
    )?))
}

fn make_sqp(s: &SolverSettings) -> Result<Box<dyn Optimizer>, OptimError> {
    Ok(Box::new(crate::backends::sqp::Sqp::new(s.sqp.clone())?))
}

fn make_auglag(s: &SolverSettings) -> Result<Box<dyn Optimizer>, OptimError> {
    Ok(Box::new(crate::backends::auglag::AugLag::new(
        s.auglag.clone(),
    )?))
}

#[cfg(feature = "nlopt")]
fn make_nlopt(
    algo: crate::backends::nlopt::NloptAlgorithm,
    s: &SolverSettings,
) -> Result<Box<dyn Optimizer>, OptimError> {
    use crate::backends::nlopt::{Nlopt, NloptAlgorithm};
    Ok(Box::new(match algo {
        NloptAlgorithm::Cobyla => Nlopt::cobyla(s.cobyla.clone())?,
        a => Nlopt::new(a, s.nlopt.clone())?,
    }))
}

#[cfg(feature = "nlopt")]
macro_rules! nlopt_make {
    ($variant:ident) => {
        |s: &SolverSettings| make_nlopt(crate::backends::nlopt::NloptAlgorithm::$variant, s)
    };
}

#[cfg(not(feature = "nlopt"))]
macro_rules! nlopt_make {
    ($variant:ident) => {
        |_: &SolverSettings| {
            Err(OptimError::BackendNotBuilt {
                name: format!("nlopt-{}", stringify!($variant).to_lowercase()),
                feature: "nlopt".into(),
            })
        }
    };
}

/// Every backend, in the order `softplan solvers` lists them. One line per backend.
#[rustfmt::skip]
pub static REGISTRY: &[Entry] = &[
    Entry { info: info("cobyla", "COBYLA in pure Rust (cobyla crate, translated from NLopt); derivative-free", false, true, true, None, "cobyla"), make: make_cobyla },
    Entry { info: info("sqp", "SQP, dense active-set (or clarabel) QP subproblems, damped BFGS or exact/Gauss-Newton Hessian, l1 merit + SOC", true, true, true, None, "sqp"), make: make_sqp },
    Entry { info: info("argmin-auglag-lbfgs", "augmented Lagrangian (PHR) around argmin's L-BFGS + More-Thuente line search", true, true, true, None, "auglag"), make: make_auglag },
    Entry { info: info("nlopt-cobyla", "NLopt 2.9.1 LN_COBYLA (C library); derivative-free, same settings as cobyla", false, true, NLOPT_BUILT, Some("nlopt"), "cobyla"), make: nlopt_make!(Cobyla) },
    Entry { info: info("nlopt-slsqp", "NLopt 2.9.1 LD_SLSQP: sequential least-squares QP (Kraft)", true, true, NLOPT_BUILT, Some("nlopt"), "nlopt"), make: nlopt_make!(Slsqp) },
    Entry { info: info("nlopt-ccsaq", "NLopt 2.9.1 LD_CCSAQ: conservative convex separable quadratic approximations", true, false, NLOPT_BUILT, Some("nlopt"), "nlopt"), make: nlopt_make!(Ccsaq) },
    Entry { info: info("nlopt-mma", "NLopt 2.9.1 LD_MMA: method of moving asymptotes (Svanberg)", true, false, NLOPT_BUILT, Some("nlopt"), "nlopt"), make: nlopt_make!(Mma) },
    Entry { info: info("nlopt-auglag", "NLopt 2.9.1 AUGLAG around a local gradient solver (LD_LBFGS by default)", true, true, NLOPT_BUILT, Some("nlopt"), "nlopt"), make: nlopt_make!(Auglag) },
];

/// Metadata of every registered backend (built or not).
pub fn backends() -> Vec<BackendInfo> {
    REGISTRY.iter().map(|e| e.info).collect()
}

/// Names of every registered backend.
pub fn backend_names() -> Vec<&'static str> {
    REGISTRY.iter().map(|e| e.info.name).collect()
}

/// Metadata of one backend.
pub fn backend_info(name: &str) -> Option<BackendInfo> {
    REGISTRY
        .iter()
        .find(|e| e.info.name == name)
        .map(|e| e.info)
}

/// Creates the backend registered as `name`, configured from its part of `settings`
/// (validated).
///
/// Errors: [`OptimError::UnknownBackend`] (listing the known names),
/// [`OptimError::BackendNotBuilt`], or [`OptimError::InvalidSetting`].
pub fn create(name: &str, settings: &SolverSettings) -> Result<Box<dyn Optimizer>, OptimError> {
    match REGISTRY.iter().find(|e| e.info.name == name) {
        Some(e) => {
            if !e.info.built {
                return Err(OptimError::BackendNotBuilt {
                    name: name.to_string(),
                    feature: e.info.feature.unwrap_or("?").to_string(),
                });
            }
            (e.make)(settings)
        }
        None => Err(OptimError::UnknownBackend {
            name: name.to_string(),
            known: backend_names().iter().map(|s| s.to_string()).collect(),
        }),
    }
}
