#![doc = include_str!("../README.md")]

mod controller;
mod error;
pub mod estimator;
pub mod settings;
mod target;

pub use controller::MpcController;
pub use error::MpcError;
pub use estimator::{MomentumObserver, VelocityFilter};
pub use settings::{FilterSettings, MpcSettings, MpcWeights, ObserverSettings};
pub use target::{Target, TrackReference};
