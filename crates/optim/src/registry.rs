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

#[allow(clippy::unnecessary_wraps)]
fn make_cobyla(s: &SolverSettings) -> Result<Box<dyn Optimizer>, OptimError> {
    Ok(Box::new(crate::backends::cobyla::Cobyla::new(
        s.cobyla.clone(),
    )?))
}

/// Every backend, in the order `softplan solvers` lists them.
pub static REGISTRY: &[Entry] = &[Entry {
    info: BackendInfo {
        name: crate::backends::cobyla::NAME,
        summary: "COBYLA, pure Rust (cobyla crate, a translation of NLopt's COBYLA); derivative-free",
        uses_derivatives: false,
        inequality: true,
        equality: true,
        bounds: true,
        built: true,
        feature: None,
        settings: "cobyla",
    },
    make: make_cobyla,
}];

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

#[allow(dead_code)]
fn not_built(name: &'static str) -> Result<Box<dyn Optimizer>, OptimError> {
    Err(OptimError::BackendNotBuilt {
        name: name.to_string(),
        feature: "nlopt".to_string(),
    })
}

#[allow(dead_code)]
const _: bool = NLOPT_BUILT;
