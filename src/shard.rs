//! Spreading a command's independent items over machines: the rows of a basin's grid, the
//! slopes of a sweep's brute-force diagram. `--shard K/N` runs the items i with
//! i mod N = K − 1 (interleaved, so every shard gets a share of the slow middle of a basin)
//! and writes them with the command line that produced them to a partial file (JSON);
//! `orbitscope merge PARTS…` checks that the parts belong together (the same command line and
//! item count, every shard once) and runs the command again with the merged items in place of
//! the computed ones, so the outputs are exactly the single-machine run's. A SLURM job array
//! or GNU parallel starts the shards; nothing here schedules.

use std::path::{Path, PathBuf};
use std::sync::Mutex;

use serde::{Deserialize, Serialize, de::DeserializeOwned};

/// The partial files' format name and version.
pub const FORMAT: &str = "orbitscope-partial/1";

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
    /// The command's arguments after the program name, shard options removed.
    pub command: Vec<String>,
    /// Which shard.
    pub shard: Shard,
    /// Items of the whole computation.
    pub total: usize,
    /// (index, item) of the items this shard ran.
    pub items: Vec<(usize, serde_json::Value)>,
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
    pub fn items<T: Serialize + DeserializeOwned>(
        &self,
        total: usize,
        compute: impl FnOnce(&[usize]) -> Vec<T>,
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
            return m
                .items
                .into_iter()
                .map(|v| serde_json::from_value(v).map_err(|e| ShardError::Mismatch(e.to_string())))
                .collect::<Result<Vec<T>, _>>()
                .map(Some);
        }
        let (Some(shard), Some(path)) = (self.shard, self.partial.as_ref()) else {
            let all: Vec<usize> = (0..total).collect();
            return Ok(Some(compute(&all)));
        };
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
        let part = Partial {
            format: FORMAT.into(),
            command: command_of(&args),
            shard,
            total,
            items,
        };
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
    let text =
        std::fs::read_to_string(path).map_err(|e| file_error(format!("cannot read: {e}")))?;
    let part: Partial = serde_json::from_str(&text)
        .map_err(|e| file_error(format!("not an orbitscope partial file: {e}")))?;
    if part.format != FORMAT {
        return Err(file_error(format!(
            "format {:?}, this orbitscope reads {FORMAT:?}",
            part.format
        )));
    }
    Ok(part)
}

/// Reads the parts of one computation and checks that they belong together: the same command
/// line and item count, N parts of N shards, each shard once, each item once and in its
/// shard. Returns the command line to run again; the next [`ShardOptions::items`] of this
/// process then returns the merged items.
pub fn merge(paths: &[PathBuf]) -> Result<Vec<String>, ShardError> {
    let Some(first_path) = paths.first() else {
        return Err(ShardError::Mismatch("no parts given".into()));
    };
    let parts = paths
        .iter()
        .map(|p| read_partial(p).map(|part| (p, part)))
        .collect::<Result<Vec<_>, _>>()?;
    let first = &parts[0].1;
    let (n, total) = (first.shard.count, first.total);
    let mut seen = vec![None::<&PathBuf>; n];
    let mut items: Vec<Option<serde_json::Value>> = vec![None; total];
    for (path, part) in &parts {
        let show = |p: &Path| p.display().to_string();
        if part.command != first.command {
            return Err(ShardError::Mismatch(format!(
                "{} ran `{}`, {} ran `{}`",
                show(first_path),
                first.command.join(" "),
                show(path),
                part.command.join(" ")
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
        let k = part.shard.index;
        if k == 0 || k > n {
            return Err(ShardError::Mismatch(format!(
                "{}: shard {k}/{n}",
                show(path)
            )));
        }
        if let Some(other) = seen[k - 1] {
            return Err(ShardError::Mismatch(format!(
                "shard {k}/{n} twice: {} and {}",
                show(other),
                show(path)
            )));
        }
        seen[k - 1] = Some(path);
        let expected = part.shard.items(total);
        let got: Vec<usize> = part.items.iter().map(|(i, _)| *i).collect();
        if got != expected {
            return Err(ShardError::Mismatch(format!(
                "{} does not hold the items of shard {k}/{n}",
                show(path)
            )));
        }
        for (i, v) in &part.items {
            items[*i] = Some(v.clone());
        }
    }
    let missing: Vec<String> = seen
        .iter()
        .enumerate()
        .filter(|(_, s)| s.is_none())
        .map(|(k, _)| format!("{}/{n}", k + 1))
        .collect();
    if !missing.is_empty() {
        return Err(ShardError::Mismatch(format!(
            "missing shard{} {}",
            if missing.len() > 1 { "s" } else { "" },
            missing.join(", ")
        )));
    }
    let items: Vec<serde_json::Value> = items.into_iter().flatten().collect();
    let command = first.command.clone();
    if let Ok(mut m) = MERGED.lock() {
        *m = Some(Merged { total, items });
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
