#![doc = include_str!("../README.md")]

mod controller;
mod error;
mod horizon;
pub mod observer;
pub mod settings;
mod target;

pub use controller::MpcController;
pub use error::MpcError;
pub use observer::{MomentumObserver, VelocityFilter};
pub use settings::{FilterSettings, MpcSettings, MpcWeights, ObserverSettings};
pub use target::{Target, TrackReference};
