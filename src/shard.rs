//! Spreading a command's independent items over machines: the rows of a basin's grid, the
//! slopes of a sweep's brute-force diagram. `--shard K/N` runs the items i with
//! i mod N = K − 1 (interleaved, so every shard gets a share of the slow middle of a basin)
//! and writes them with the command line that produced them to a partial file (JSON);
//! `orbitscope merge PARTS… [--png F] [--csv F] [--svg F]` checks that the parts belong
//! together and runs the computation again with the merged items in place of the computed
//! ones, so the outputs are exactly the single-machine run's. A SLURM job array or GNU parallel
//! starts the shards; nothing here schedules.
//!
//! A part is verified before anything is written: its format and the program version that
//! wrote it, its shard and item count, a SHA-256 digest of its items (an edited or truncated
//! part is refused by name; the digest catches accidents, not an adversary who recomputes it),
//! and each item's shape (the caller's check: cells per row, classes and numbers in range).
//! The command stored in a part only identifies the computation: `merge`'s caller parses it
//! and compares the parsed options (their order does not matter), and the outputs come from
//! `merge`'s own command line.

use std::path::{Path, PathBuf};
use std::sync::Mutex;

use serde::{Deserialize, Serialize, de::DeserializeOwned};

/// The partial files' format name and version.
pub const FORMAT: &str = "orbitscope-partial/2";

/// The largest part read, bytes (a 4096-row basin of 4096 cells is ~200 MB).
pub const MAX_PART_BYTES: u64 = 1 << 30;

/// Options that mark a command line as a shard's and must not count when the parts of one
/// computation are compared.
pub const SHARD_OPTIONS: [&str; 2] = ["--shard", "--partial"];

/// One shard of N: 1-based `index` K.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// K, 1 ≤ K ≤ N.
    pub index: usize,
    /// N ≥ 1.
    pub count: usize,
}

/// What went wrong with shards or their parts.
#[derive(Debug, thiserror::Error)]
pub enum ShardError {
    /// `--shard` not of the form K/N with 1 ≤ K ≤ N.
    #[error("--shard wants K/N with 1 ≤ K ≤ N (the K-th of N shards), got {0:?}")]
    Syntax(String),
    /// More shards than items.
    #[error("--shard {}/{}: N must be at most the {total} items of this command (a basin's rows, a sweep's slopes)", shard.index, shard.count)]
    TooMany {
        /// The shard asked for.
        shard: Shard,
        /// The items.
        total: usize,
    },
    /// `--shard` without `--partial`, or the other way round.
    #[error("--shard K/N and --partial FILE go together (the shard's items are written there)")]
    Unpaired,
    /// A part could not be read or written.
    #[error("{path}: {why}")]
    File {
        /// The file.
        path: PathBuf,
        /// Why.
        why: String,
    },
    /// The parts do not make one computation.
    #[error("the parts do not belong together: {0}")]
    Mismatch(String),
}

impl std::str::FromStr for Shard {
    type Err = ShardError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let bad = || ShardError::Syntax(s.to_string());
        let (k, n) = s.split_once('/').ok_or_else(bad)?;
        let index: usize = k.trim().parse().map_err(|_| bad())?;
        let count: usize = n.trim().parse().map_err(|_| bad())?;
        if index == 0 || count == 0 || index > count {
            return Err(bad());
        }
        Ok(Self { index, count })
    }
}

impl Shard {
    /// The items of `total` this shard runs, in increasing order.
    pub fn items(&self, total: usize) -> Vec<usize> {
        (self.index - 1..total).step_by(self.count).collect()
    }
}

/// A shard's result: the command line (without the shard options), the shard, the total item
/// count and the items it ran, each with its index.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Partial {
    /// [`FORMAT`].
    pub format: String,
    /// The version of orbitscope that wrote the part (only parts of this version are merged).
    pub version: String,
    /// The command's arguments after the program name, shard options removed.
    pub command: Vec<String>,
    /// Which shard.
    pub shard: Shard,
    /// Items of the whole computation.
    pub total: usize,
    /// Items in this part.
    pub count: usize,
    /// SHA-256 of the rest of the part, hex (see `digest_of`).
    pub digest: String,
    /// (index, item) of the items this shard ran.
    pub items: Vec<(usize, serde_json::Value)>,
}

/// The program version written into parts.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

/// SHA-256 of the part's JSON text but the digest (version, command, shard, total, items;
/// serde_json's compact form, keys sorted), hex.
fn digest_of(p: &Partial) -> String {
    use sha2::Digest;
    let text = serde_json::to_string(&(&p.version, &p.command, p.shard, p.total, &p.items))
        .unwrap_or_default();
    sha2::Sha256::digest(text.as_bytes())
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// How many items of `total` shard K of N runs.
fn count_of(k: usize, n: usize, total: usize) -> usize {
    if total < k { 0 } else { (total - k) / n + 1 }
}

/// How a command's items are to be had this time.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ShardOptions {
    /// Run only this shard's items (and write them to `partial`).
    pub shard: Option<Shard>,
    /// Where a shard's items go.
    pub partial: Option<PathBuf>,
}

/// Items merged from parts, waiting for the command that [`merge`] runs again.
struct Merged {
    total: usize,
    items: Vec<serde_json::Value>,
    /// The part of each shard (shard K at K − 1), for messages.
    parts: Vec<PathBuf>,
}

/// The merged items, set by [`merge`] for the one command it runs next (a process runs one
/// command line).
static MERGED: Mutex<Option<Merged>> = Mutex::new(None);

/// `args` (the program name first) without the program name and the shard options (as
/// `--shard K/N` or `--shard=K/N`).
pub fn command_of(args: &[String]) -> Vec<String> {
    let mut out = Vec::new();
    let mut it = args.iter().skip(1);
    while let Some(a) = it.next() {
        if SHARD_OPTIONS.contains(&a.as_str()) {
            it.next();
        } else if !SHARD_OPTIONS
            .iter()
            .any(|o| a.starts_with(&format!("{o}=")))
        {
            out.push(a.clone());
        }
    }
    out
}

impl ShardOptions {
    /// Checks the pairing of the two options.
    pub fn validate(&self) -> Result<(), ShardError> {
        if self.shard.is_some() != self.partial.is_some() {
            return Err(ShardError::Unpaired);
        }
        Ok(())
    }

    /// Whether this run is a shard's (its outputs are the partial file only).
    pub fn is_shard(&self) -> bool {
        self.shard.is_some()
    }

    /// The `total` items of a command: merged ones when [`merge`] runs the command, else
    /// `compute` of the items this run owns (all of them, or the shard's — then they are
    /// written to the partial file with this process's command line and `None` is returned:
    /// the command has nothing more to do). `compute` gets the indices and returns one item
    /// per index, in order.
    ///
    /// Merged items are checked one by one with `check` (their shape: cells per row, classes
    /// and numbers in range); a bad one is refused with its part's name.
    pub fn items<T: Serialize + DeserializeOwned>(
        &self,
        total: usize,
        compute: impl FnOnce(&[usize]) -> Vec<T>,
        check: impl Fn(&T) -> Result<(), String>,
    ) -> Result<Option<Vec<T>>, ShardError> {
        self.validate()?;
        let merged = MERGED.lock().map_or(None, |mut m| m.take());
        if let Some(m) = merged {
            if m.total != total {
                return Err(ShardError::Mismatch(format!(
                    "the parts hold {} items, the command makes {total}",
                    m.total
                )));
            }
            let n = m.parts.len();
            return m
                .items
                .into_iter()
                .enumerate()
                .map(|(i, v)| {
                    let bad = |why: String| ShardError::File {
                        path: m.parts[i % n].clone(),
                        why: format!("item {i}: {why}"),
                    };
                    let item: T = serde_json::from_value(v).map_err(|e| bad(e.to_string()))?;
                    check(&item).map_err(bad)?;
                    Ok(item)
                })
                .collect::<Result<Vec<T>, _>>()
                .map(Some);
        }
        let (Some(shard), Some(path)) = (self.shard, self.partial.as_ref()) else {
            let all: Vec<usize> = (0..total).collect();
            return Ok(Some(compute(&all)));
        };
        if shard.count > total {
            return Err(ShardError::TooMany { shard, total });
        }
        let mine = shard.items(total);
        let values = compute(&mine);
        let items = mine
            .into_iter()
            .zip(values)
            .map(|(i, v)| {
                serde_json::to_value(v)
                    .map(|v| (i, v))
                    .map_err(|e| ShardError::File {
                        path: path.clone(),
                        why: e.to_string(),
                    })
            })
            .collect::<Result<Vec<_>, _>>()?;
        let args: Vec<String> = std::env::args().collect();
        let mut part = Partial {
            format: FORMAT.into(),
            version: VERSION.into(),
            command: command_of(&args),
            shard,
            total,
            count: items.len(),
            digest: String::new(),
            items,
        };
        part.digest = digest_of(&part);
        write_partial(path, &part)?;
        Ok(None)
    }
}

fn write_partial(path: &Path, part: &Partial) -> Result<(), ShardError> {
    let file_error = |why: String| ShardError::File {
        path: path.to_path_buf(),
        why,
    };
    let text = serde_json::to_string(part).map_err(|e| file_error(e.to_string()))?;
    crate::output::write_bytes(path, (text + "\n").as_bytes())
        .map_err(|e| file_error(e.to_string()))
}

/// Reads one partial file.
pub fn read_partial(path: &Path) -> Result<Partial, ShardError> {
    let file_error = |why: String| ShardError::File {
        path: path.to_path_buf(),
        why,
    };
    let text = crate::input::read_text(path, MAX_PART_BYTES).map_err(|e| match e.io_source() {
        Some(io) => file_error(format!("cannot read: {io}")),
        None => file_error(e.to_string()),
    })?;
    // The format first, so that a part of another version says so (not a field it lacks).
    #[derive(Deserialize)]
    struct Head {
        format: String,
        version: Option<String>,
    }
    let head: Head = serde_json::from_str(&text)
        .map_err(|e| file_error(format!("not an orbitscope partial file: {e}")))?;
    if head.format != FORMAT {
        return Err(file_error(format!(
            "format {:?}, this orbitscope reads {FORMAT:?}",
            head.format
        )));
    }
    if head.version.as_deref() != Some(VERSION) {
        return Err(file_error(format!(
            "written by orbitscope {}, this is {VERSION} (run the shards again with this version)",
            head.version.as_deref().unwrap_or("of unknown version")
        )));
    }
    let part: Partial = serde_json::from_str(&text)
        .map_err(|e| file_error(format!("not an orbitscope partial file: {e}")))?;
    if part.count != part.items.len() {
        return Err(file_error(format!(
            "truncated or edited: says {} items, holds {}",
            part.count,
            part.items.len()
        )));
    }
    if digest_of(&part) != part.digest {
        return Err(file_error(
            "edited or damaged: its contents do not match its SHA-256 digest".into(),
        ));
    }
    Ok(part)
}

/// One option of a computation as parsed: its name and its values (see [`merge`]).
pub type ParsedOption = (String, String);

/// Reads the parts of one computation and checks that they belong together: each part valid
/// ([`read_partial`]), the same computation (`identify` parses a part's stored command into
/// its options, sorted; the parts must agree on every one), the same item count, N parts of N
/// shards, each shard once, each with exactly its items. Returns the first part's command
/// line; the next [`ShardOptions::items`] of this process then returns the merged items.
pub fn merge(
    paths: &[PathBuf],
    identify: impl Fn(&[String]) -> Result<Vec<ParsedOption>, String>,
) -> Result<Vec<String>, ShardError> {
    let Some(first_path) = paths.first() else {
        return Err(ShardError::Mismatch("no parts given".into()));
    };
    let show = |p: &Path| p.display().to_string();
    let mut parts = Vec::with_capacity(paths.len());
    for p in paths {
        let part = read_partial(p)?;
        let id = identify(&part.command).map_err(|why| ShardError::File {
            path: p.clone(),
            why: format!("its command `{}`: {why}", part.command.join(" ")),
        })?;
        parts.push((p, part, id));
    }
    let (first, first_id) = (&parts[0].1, &parts[0].2);
    let (n, total) = (first.shard.count, first.total);
    for (path, part, id) in &parts {
        if id != first_id {
            let differ: Vec<String> = first_id
                .iter()
                .chain(id.iter())
                .map(|(name, _)| name)
                .collect::<std::collections::BTreeSet<_>>()
                .into_iter()
                .filter_map(|name| {
                    let value = |v: &[ParsedOption]| {
                        v.iter()
                            .find(|(n, _)| n == name)
                            .map_or("(none)".to_string(), |(_, x)| x.clone())
                    };
                    let (a, b) = (value(first_id), value(id));
                    (a != b).then(|| {
                        format!(
                            "{name} {a} in {}, {name} {b} in {}",
                            show(first_path),
                            show(path)
                        )
                    })
                })
                .collect();
            return Err(ShardError::Mismatch(format!(
                "not the same computation: {}",
                differ.join("; ")
            )));
        }
        if part.shard.count != n || part.total != total {
            return Err(ShardError::Mismatch(format!(
                "{} is shard {}/{} of {} items, {} is {}/{} of {total}",
                show(path),
                part.shard.index,
                part.shard.count,
                part.total,
                show(first_path),
                first.shard.index,
                n
            )));
        }
    }
    // Shard indices, each once; N at most the parts given (so nothing below is sized by a
    // number read from a file but by what the files hold).
    let mut seen: std::collections::BTreeMap<usize, &PathBuf> = Default::default();
    for (path, part, _) in &parts {
        let k = part.shard.index;
        if k == 0 || k > n {
            return Err(ShardError::Mismatch(format!(
                "{}: shard {k}/{n}",
                show(path)
            )));
        }
        if let Some(other) = seen.insert(k, path) {
            return Err(ShardError::Mismatch(format!(
                "shard {k}/{n} twice: {} and {}",
                show(other),
                show(path)
            )));
        }
    }
    if n > parts.len() {
        let missing: Vec<String> = (1..=n)
            .filter(|k| !seen.contains_key(k))
            .take(8)
            .map(|k| format!("{k}/{n}"))
            .collect();
        let more = n - parts.len() - missing.len().min(n - parts.len());
        return Err(ShardError::Mismatch(format!(
            "missing shard{} {}{}",
            if n - parts.len() > 1 { "s" } else { "" },
            missing.join(", "),
            if more > 0 {
                format!(" and {more} more")
            } else {
                String::new()
            }
        )));
    }
    for (path, part, _) in &parts {
        let k = part.shard.index;
        let want = count_of(k, n, total);
        let in_shard = part
            .items
            .iter()
            .enumerate()
            .all(|(j, (i, _))| *i == k - 1 + j * n);
        if part.items.len() != want || !in_shard {
            return Err(ShardError::Mismatch(format!(
                "{} does not hold the items of shard {k}/{n} ({} items of {want})",
                show(path),
                part.items.len()
            )));
        }
    }
    let mut items: Vec<Option<serde_json::Value>> = vec![None; total];
    for (_, part, _) in &parts {
        for (i, v) in &part.items {
            items[*i] = Some(v.clone());
        }
    }
    let items: Vec<serde_json::Value> = items.into_iter().flatten().collect();
    let command = first.command.clone();
    let part_of: Vec<PathBuf> = seen.values().map(|p| (*p).clone()).collect();
    if let Ok(mut m) = MERGED.lock() {
        *m = Some(Merged {
            total,
            items,
            parts: part_of,
        });
    }
    Ok(command)
}

/// Whether merged items still wait for a command (after a command that finished without
/// taking them: the merge's command line made no items).
pub fn merged_pending() -> bool {
    MERGED.lock().is_ok_and(|m| m.is_some())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_split_the_items_and_parse() {
        let s: Shard = "2/3".parse().expect("valid");
        assert_eq!(s.items(8), vec![1, 4, 7]);
        let all: Vec<usize> = (1..=3)
            .flat_map(|k| Shard { index: k, count: 3 }.items(8))
            .collect();
        let mut sorted = all.clone();
        sorted.sort_unstable();
        assert_eq!(sorted, (0..8).collect::<Vec<_>>());
        for bad in ["0/3", "4/3", "3", "a/b", "1/0", ""] {
            assert!(bad.parse::<Shard>().is_err(), "{bad}");
        }
        let args: Vec<String> = ["prog", "basin", "compass", "--shard", "1/4", "--grid", "8"]
            .map(String::from)
            .to_vec();
        assert_eq!(command_of(&args), ["basin", "compass", "--grid", "8"]);
        let args: Vec<String> = ["prog", "--partial=p.json", "basin", "--shard=2/2"]
            .map(String::from)
            .to_vec();
        assert_eq!(command_of(&args), ["basin"]);
    }
}
