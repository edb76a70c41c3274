//! Input files (scenarios, linkages, tours, shard parts), read whole with a size limit: a
//! 54 MB file or `/dev/zero` given as a scenario is refused with a one-line error instead of
//! being read until memory runs out.

use std::io::Read;
use std::path::Path;

/// The largest scenario, linkage or tour file read, bytes (16 MiB: the largest built-in file
/// is a few kB).
pub const MAX_TEXT_BYTES: u64 = 16 << 20;

/// Why an input could not be read.
#[derive(Debug, thiserror::Error)]
pub enum InputError {
    /// The file cannot be opened or read.
    #[error("cannot read {path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
    /// The file is larger than the limit.
    #[error("{path} is larger than {limit_mib} MiB, the limit for this kind of file")]
    TooLarge {
        /// The file.
        path: String,
        /// The limit, MiB.
        limit_mib: u64,
    },
    /// The file is not UTF-8 text.
    #[error("{path} is not UTF-8 text")]
    NotText {
        /// The file.
        path: String,
    },
}

impl InputError {
    /// The underlying I/O error, if that was the cause.
    pub fn io_source(&self) -> Option<&std::io::Error> {
        match self {
            Self::Io { source, .. } => Some(source),
            _ => None,
        }
    }
}

/// Reads `path` as UTF-8 text of at most `max_bytes` bytes (devices and pipes included: the
/// limit is on what is read, not on what the file claims).
pub fn read_text(path: &Path, max_bytes: u64) -> Result<String, InputError> {
    let name = || path.display().to_string();
    let file = std::fs::File::open(path).map_err(|source| InputError::Io {
        path: name(),
        source,
    })?;
    let mut bytes = Vec::new();
    file.take(max_bytes + 1)
        .read_to_end(&mut bytes)
        .map_err(|source| InputError::Io {
            path: name(),
            source,
        })?;
    if bytes.len() as u64 > max_bytes {
        return Err(InputError::TooLarge {
            path: name(),
            limit_mib: max_bytes >> 20,
        });
    }
    String::from_utf8(bytes).map_err(|_| InputError::NotText { path: name() })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_endless_device_is_refused_at_the_limit() {
        let e = read_text(Path::new("/dev/zero"), 1 << 20).unwrap_err();
        assert!(
            e.to_string().contains("/dev/zero is larger than 1 MiB"),
            "{e}"
        );
        let e = read_text(Path::new("/no/such/file"), 10).unwrap_err();
        assert!(
            e.to_string().starts_with("cannot read /no/such/file"),
            "{e}"
        );
    }
}
