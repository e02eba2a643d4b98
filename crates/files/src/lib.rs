#![doc = include_str!("../README.md")]

mod atomic;
mod dir;
mod error;
mod lock;
mod name;

pub use atomic::{TempFile, write_atomic};
pub use dir::TempDir;
pub use error::FileError;
pub use lock::{LOCK_FILE, OutputLock};
pub use name::safe_component;
