#![doc = include_str!("../README.md")]

pub mod browser;
pub mod camera;
pub mod colormap;
mod encode;
mod error;
mod files;
mod input;
mod motion;
mod page;
mod scene;
mod skeleton;
pub mod still;

pub use camera::{Camera, CameraSpec};
pub use error::ViewError;
pub use files::write_atomic;
pub use input::{Input, TARGETS_FILE, read_plan, read_simulation, read_targets};
pub use motion::Motion;
pub use page::{SCENE_FORMAT, THREE_BUNDLE, html, scene_json, write_html};
pub use scene::{Grid, MAX_SAMPLES, Role, Scene, SceneBuilder, Track, ViewSettings};
pub use skeleton::{ChamberPart, JointPart, LinkPart, Skeleton, SlotPose, SoftPart};
