//! Output files of the command line: created up front (an unwritable path fails before the
//! work, with the path in the message) and buffered.

use std::fs::File;
use std::io::BufWriter;
use std::path::Path;

use anyhow::{Context, Result};

/// Creates (truncates) `path` for writing.
pub fn create(path: &Path) -> Result<BufWriter<File>> {
    let file = File::create(path).with_context(|| format!("cannot write {}", path.display()))?;
    Ok(BufWriter::new(file))
}

/// Checks that every given output can be written, before a long computation.
pub fn check_writable<'a>(paths: impl IntoIterator<Item = &'a Path>) -> Result<()> {
    for p in paths {
        create(p)?;
    }
    Ok(())
}
