//! Output files, written whole or not at all.
//!
//! Every file orbitscope writes (PNG, CSV, SVG, GIF, MP4, JSON, shard parts, the tour's export,
//! the app's screenshots) goes through [`OutFile`]: the bytes go to a temporary file in the
//! target's own directory, which is renamed over the target only by [`OutFile::commit`]. A run
//! that fails, is killed by SIGINT/SIGTERM (see [`remove_pending`]) or races another run never
//! leaves a truncated or mixed file, and the file that was there stays as it was until the new
//! one replaces it in one rename. [`check_writable`] tells up front whether an output can be
//! written without touching it. Targets that are not regular files (`/dev/stdout`, a FIFO) are
//! written directly: there is nothing to rename over.
//!
//! The same pattern as cargo's `paths::write` and SQLite's journal; the temporary files come from
//! the `tempfile` crate (unpredictable names, created exclusively, removed on drop).

use std::fs::{File, Permissions};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use tempfile::{NamedTempFile, TempDir};

/// An output that cannot be written, with the path in the message.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// The file or its directory cannot be written.
    #[error("cannot write {path}: {source}")]
    Io {
        /// The output's path as given.
        path: String,
        /// The cause.
        source: io::Error,
    },
    /// The output cannot be written for a reason of its own.
    #[error("cannot write {path}: {why}")]
    Refused {
        /// The output's path as given.
        path: String,
        /// Why.
        why: String,
    },
}

impl OutputError {
    fn io(path: &Path, source: io::Error) -> Self {
        Self::Io {
            path: path.display().to_string(),
            source,
        }
    }

    fn refused(path: &Path, why: impl Into<String>) -> Self {
        Self::Refused {
            path: path.display().to_string(),
            why: why.into(),
        }
    }
}

/// Temporary files and directories not yet committed, removed by [`remove_pending`] when the
/// process is interrupted.
static PENDING: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

fn pending() -> std::sync::MutexGuard<'static, Vec<PathBuf>> {
    PENDING.lock().unwrap_or_else(|e| e.into_inner())
}

fn register(path: &Path) {
    pending().push(path.to_path_buf());
}

fn unregister(path: &Path) {
    let mut p = pending();
    if let Some(i) = p.iter().position(|q| q == path) {
        p.swap_remove(i);
    }
}

/// Removes every temporary output not yet committed (the process's SIGINT/SIGTERM handler calls
/// this before it exits: the targets keep their old contents and no `.tmp` file is left behind).
/// Holds the lock until the process exits, so no commit can start afterwards.
pub fn remove_pending() {
    let p = pending();
    for path in p.iter() {
        if path.is_dir() {
            let _ = std::fs::remove_dir_all(path);
        } else {
            let _ = std::fs::remove_file(path);
        }
    }
    std::mem::forget(p);
}

/// Where `path`'s bytes really go: a symbolic link is followed (the link stays a link).
fn resolved(path: &Path) -> PathBuf {
    std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf())
}

/// The directory a new file at `path` would live in.
fn parent_dir(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

/// How an existing or new path would be written.
enum Kind {
    /// A regular file or a new name: temporary file and rename.
    Replace,
    /// A device, a FIFO, a socket: written directly.
    Special,
}

fn kind_of(path: &Path) -> Result<Kind, OutputError> {
    match std::fs::metadata(path) {
        Ok(m) if m.is_dir() => Err(OutputError::refused(path, "it is a directory")),
        Ok(m) if m.is_file() => {
            if m.permissions().readonly() {
                Err(OutputError::refused(path, "the file is read-only"))
            } else {
                Ok(Kind::Replace)
            }
        }
        Ok(_) => Ok(Kind::Special),
        Err(e) if e.kind() == io::ErrorKind::NotFound => {
            let dir = parent_dir(path);
            match std::fs::metadata(dir) {
                Ok(m) if m.is_dir() => Ok(Kind::Replace),
                Ok(_) => Err(OutputError::refused(
                    path,
                    format!("{} is not a directory", dir.display()),
                )),
                Err(e) => Err(OutputError::refused(
                    path,
                    format!("no directory {} ({e})", dir.display()),
                )),
            }
        }
        Err(e) => Err(OutputError::io(path, e)),
    }
}

/// The name a temporary file of `target` starts with: hidden, then the target's name.
fn temp_prefix(target: &Path) -> String {
    let name = target
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    format!(".{name}.")
}

/// A temporary file or directory beside the target, named `.{name}.XXXXXX.tmp`.
fn temp_builder(prefix: &str) -> tempfile::Builder<'_, 'static> {
    let mut b = tempfile::Builder::new();
    b.prefix(prefix);
    b.suffix(".tmp");
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        // As `File::create` would: 0666 less the umask (tempfile's default is 0600).
        b.permissions(Permissions::from_mode(0o666));
    }
    b
}

/// Checks that every output can be written, without creating, truncating or changing any of
/// them: each names no directory and no read-only file, its directory exists and takes a new
/// file, and no two outputs name the same file.
pub fn check_writable<'a>(paths: impl IntoIterator<Item = &'a Path>) -> Result<(), OutputError> {
    let mut seen: Vec<(PathBuf, &Path)> = Vec::new();
    for path in paths {
        let real = resolved(path);
        if let Some((_, first)) = seen.iter().find(|(r, _)| *r == real) {
            return Err(OutputError::refused(
                path,
                format!("{} is already an output of this command", first.display()),
            ));
        }
        if let Kind::Replace = kind_of(&real)? {
            let probe = temp_builder(&temp_prefix(&real))
                .tempfile_in(parent_dir(&real))
                .map_err(|e| OutputError::io(path, e))?;
            drop(probe);
        }
        seen.push((real, path));
    }
    Ok(())
}

/// Where an [`OutFile`]'s bytes go until it is committed.
enum Sink {
    Temp(NamedTempFile),
    Special(File),
}

impl Write for Sink {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        match self {
            Sink::Temp(f) => f.write(buf),
            Sink::Special(f) => f.write(buf),
        }
    }
    fn flush(&mut self) -> io::Result<()> {
        match self {
            Sink::Temp(f) => f.flush(),
            Sink::Special(f) => f.flush(),
        }
    }
}

/// An output file being written: buffered, in a temporary file beside the target until
/// [`commit`](Self::commit). Dropped uncommitted, it leaves the target as it was.
pub struct OutFile {
    out: Option<BufWriter<Sink>>,
    /// The path as the user gave it (for messages).
    path: PathBuf,
    /// The file the rename replaces (a symbolic link followed).
    target: PathBuf,
    /// The temporary file's path, registered for [`remove_pending`].
    temp: Option<PathBuf>,
}

impl OutFile {
    /// Starts writing `path` (the target itself is not touched yet).
    pub fn create(path: &Path) -> Result<Self, OutputError> {
        let target = resolved(path);
        let (sink, temp) = match kind_of(&target)? {
            Kind::Special => (
                Sink::Special(File::create(&target).map_err(|e| OutputError::io(path, e))?),
                None,
            ),
            Kind::Replace => {
                let f = temp_builder(&temp_prefix(&target))
                    .tempfile_in(parent_dir(&target))
                    .map_err(|e| OutputError::io(path, e))?;
                let temp = f.path().to_path_buf();
                register(&temp);
                (Sink::Temp(f), Some(temp))
            }
        };
        Ok(Self {
            out: Some(BufWriter::new(sink)),
            path: path.to_path_buf(),
            target,
            temp,
        })
    }

    /// The path as given.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Where the bytes go until the commit, for a program that writes the file itself (ffmpeg):
    /// it writes this path, then [`commit`](Self::commit) puts it in place.
    pub fn staging_path(&self) -> &Path {
        self.temp.as_deref().unwrap_or(&self.target)
    }

    /// Flushes the bytes and puts the file in place of the target in one rename.
    pub fn commit(mut self) -> Result<(), OutputError> {
        let path = self.path.clone();
        let Some(out) = self.out.take() else {
            return Ok(());
        };
        let sink = out
            .into_inner()
            .map_err(|e| OutputError::io(&path, e.into_error()))?;
        match sink {
            Sink::Special(mut f) => f.flush().map_err(|e| OutputError::io(&path, e)),
            Sink::Temp(f) => {
                if let Ok(m) = std::fs::metadata(&self.target) {
                    // Keep the replaced file's permissions.
                    let _ = f.as_file().set_permissions(m.permissions());
                }
                let guard = pending();
                let result = f
                    .persist(&self.target)
                    .map(|_| ())
                    .map_err(|e| OutputError::io(&path, e.error));
                drop(guard);
                if let Some(t) = self.temp.take() {
                    unregister(&t);
                }
                result
            }
        }
    }
}

impl OutFile {
    /// The error `e` of a write, with the path in its message.
    fn named(&self, e: io::Error) -> io::Error {
        io::Error::new(
            e.kind(),
            format!("cannot write {}: {e}", self.path.display()),
        )
    }
}

impl Write for OutFile {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        let r = match &mut self.out {
            Some(w) => w.write(buf),
            None => Err(io::Error::other("output already committed")),
        };
        r.map_err(|e| self.named(e))
    }
    fn flush(&mut self) -> io::Result<()> {
        let r = match &mut self.out {
            Some(w) => w.flush(),
            None => Ok(()),
        };
        r.map_err(|e| self.named(e))
    }
}

impl Drop for OutFile {
    fn drop(&mut self) {
        // The NamedTempFile removes itself; only the registry entry is ours.
        if let Some(t) = self.temp.take() {
            unregister(&t);
        }
    }
}

/// Writes `path` whole with what `write` puts into it; on any error the target is untouched.
pub fn write_with<T>(
    path: &Path,
    write: impl FnOnce(&mut OutFile) -> anyhow::Result<T>,
) -> anyhow::Result<T> {
    let mut f = OutFile::create(path)?;
    let value = write(&mut f)?;
    f.commit()?;
    Ok(value)
}

/// Writes `bytes` to `path` whole.
pub fn write_bytes(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    let mut f = OutFile::create(path)?;
    f.write_all(bytes).map_err(|e| OutputError::io(path, e))?;
    f.commit()
}

/// A directory of outputs (a recording's frames, the tour's export) built beside the target and
/// moved into place by [`commit`](Self::commit): a new directory in one rename; into an existing
/// one, file by file (each file whole, the directory's other files left alone).
pub struct OutDir {
    dir: Option<TempDir>,
    path: PathBuf,
}

impl OutDir {
    /// Starts building the directory `path`.
    pub fn create(path: &Path) -> Result<Self, OutputError> {
        let target = resolved(path);
        match std::fs::metadata(&target) {
            Ok(m) if !m.is_dir() => {
                return Err(OutputError::refused(
                    path,
                    "it exists and is not a directory",
                ));
            }
            Ok(_) => {}
            Err(e) if e.kind() == io::ErrorKind::NotFound => {}
            Err(e) => return Err(OutputError::io(path, e)),
        }
        let parent = parent_dir(&target);
        if !parent.is_dir() {
            return Err(OutputError::refused(
                path,
                format!("no directory {}", parent.display()),
            ));
        }
        let dir = temp_builder(&temp_prefix(&target))
            .tempdir_in(parent)
            .map_err(|e| OutputError::io(path, e))?;
        register(dir.path());
        Ok(Self {
            dir: Some(dir),
            path: path.to_path_buf(),
        })
    }

    /// Where the files go until the commit.
    pub fn staging(&self) -> &Path {
        self.dir.as_ref().map_or(Path::new("."), |d| d.path())
    }

    /// The path as given.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Moves the built files into place.
    pub fn commit(mut self) -> Result<(), OutputError> {
        let Some(dir) = self.dir.take() else {
            return Ok(());
        };
        let staged = dir.path().to_path_buf();
        // Without a trailing `/`, which rename(2) may refuse.
        let target: PathBuf = resolved(&self.path).components().collect();
        let guard = pending();
        let result = if target.exists() {
            move_into(&staged, &target).map_err(|e| OutputError::io(&self.path, e))
        } else {
            std::fs::rename(&staged, &target).map_err(|e| OutputError::io(&self.path, e))
        };
        drop(guard);
        unregister(&staged);
        // Removes what is left of the staging directory (nothing after a rename).
        drop(dir);
        result
    }
}

/// Moves every file of `from` into `to`, each by one rename (directories recursively).
fn move_into(from: &Path, to: &Path) -> io::Result<()> {
    for entry in std::fs::read_dir(from)? {
        let entry = entry?;
        let dest = to.join(entry.file_name());
        if entry.file_type()?.is_dir() {
            std::fs::create_dir_all(&dest)?;
            move_into(&entry.path(), &dest)?;
        } else {
            std::fs::rename(entry.path(), &dest)?;
        }
    }
    Ok(())
}

impl Drop for OutDir {
    fn drop(&mut self) {
        if let Some(d) = &self.dir {
            unregister(d.path());
        }
    }
}

/// Standard output could not be written.
#[derive(Debug, thiserror::Error)]
pub enum StdoutError {
    /// The reader went away (`orbitscope … | head`): the command ends quietly.
    #[error("standard output closed")]
    Closed,
    /// Any other failure (`> /dev/full`).
    #[error("cannot write to standard output: {0}")]
    Io(io::Error),
}

impl From<io::Error> for StdoutError {
    fn from(e: io::Error) -> Self {
        if e.kind() == io::ErrorKind::BrokenPipe {
            Self::Closed
        } else {
            Self::Io(e)
        }
    }
}

/// Writes `args` to standard output, an error instead of `print!`'s panic (see [`outln!`](crate::outln)).
pub fn print_stdout(args: std::fmt::Arguments<'_>, newline: bool) -> Result<(), StdoutError> {
    let mut out = io::stdout().lock();
    out.write_fmt(args)?;
    if newline {
        out.write_all(b"\n")?;
    }
    Ok(())
}

/// Flushes standard output (the end of every command: its last bytes may wait in the buffer).
pub fn flush_stdout() -> Result<(), StdoutError> {
    Ok(io::stdout().lock().flush()?)
}

/// `println!` that returns an error instead of panicking when standard output fails: use it
/// with `?` in a function returning `anyhow::Result`.
#[macro_export]
macro_rules! outln {
    () => {
        $crate::output::print_stdout(format_args!(""), true)?
    };
    ($($arg:tt)*) => {
        $crate::output::print_stdout(format_args!($($arg)*), true)?
    };
}

/// `print!` that returns an error instead of panicking (see [`outln!`](crate::outln)).
#[macro_export]
macro_rules! out {
    ($($arg:tt)*) => {
        $crate::output::print_stdout(format_args!($($arg)*), false)?
    };
}

/// A progress bar on stderr for `len` items of `what` (hidden when stderr is not a terminal).
pub fn progress_bar(len: usize, what: &str) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(len as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template(&format!(
            "{{bar:40}} {{pos}}/{{len}} {what} ({{eta}})"
        ))
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    bar
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_uncommitted_file_leaves_the_old_one_and_no_temporary() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("keep.csv");
        std::fs::write(&p, "old").unwrap();
        check_writable([p.as_path()]).unwrap();
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "old");
        {
            let mut f = OutFile::create(&p).unwrap();
            f.write_all(b"new, half").unwrap();
        }
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "old");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
        let mut f = OutFile::create(&p).unwrap();
        f.write_all(b"new").unwrap();
        f.commit().unwrap();
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "new");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
        assert!(pending().is_empty());
    }

    #[test]
    fn refusals_name_the_path() {
        let dir = tempfile::tempdir().unwrap();
        let e = check_writable([dir.path()]).unwrap_err().to_string();
        assert!(e.contains("is a directory"), "{e}");
        let missing = dir.path().join("no/such/dir/x.png");
        let e = check_writable([missing.as_path()]).unwrap_err().to_string();
        assert!(e.contains("x.png") && e.contains("no directory"), "{e}");
        let a = dir.path().join("a.png");
        let e = check_writable([a.as_path(), a.as_path()])
            .unwrap_err()
            .to_string();
        assert!(e.contains("already an output"), "{e}");
        assert!(!a.exists(), "checking created the file");
    }

    #[test]
    fn a_directory_is_moved_into_place_whole() {
        let root = tempfile::tempdir().unwrap();
        let target = root.path().join("frames");
        let d = OutDir::create(&target).unwrap();
        std::fs::write(d.staging().join("a.png"), "a").unwrap();
        assert!(!target.exists());
        d.commit().unwrap();
        assert_eq!(std::fs::read_to_string(target.join("a.png")).unwrap(), "a");
        std::fs::write(target.join("mine.txt"), "user").unwrap();
        let d = OutDir::create(&target).unwrap();
        std::fs::write(d.staging().join("a.png"), "b").unwrap();
        d.commit().unwrap();
        assert_eq!(std::fs::read_to_string(target.join("a.png")).unwrap(), "b");
        assert_eq!(
            std::fs::read_to_string(target.join("mine.txt")).unwrap(),
            "user"
        );
        assert_eq!(std::fs::read_dir(root.path()).unwrap().count(), 1);
    }
}
