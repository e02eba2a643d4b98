//! Writing the text files a command produces.

use std::path::Path;

use anyhow::Context;

/// Write a text file atomically (a temporary file beside it, then renamed over it; see
/// [`softplan_sim::write_atomic`]).
pub fn write_text(path: &Path, text: &str) -> anyhow::Result<()> {
    softplan_sim::write_atomic(path, text.as_bytes())
        .with_context(|| format!("writing {}", path.display()))
}
