//! A run's checkpoint files, shared by the processes that write them (the server and each
//! taker, at the same decision cycle) and the launcher that resumes from them.
//!
//! Layout: `RUN/checkpoint/server-<cycle>.bin` and `RUN/checkpoint/taker-<i>-<cycle>.bin`
//! (`i` 1-based). A checkpoint is complete when the server's file and every taker's file of
//! one cycle are there and load. Each file is 8 magic bytes, then bincode 2 (standard
//! configuration, at most 1 GiB) of the writer's state, written to a temporary sibling,
//! synced, then renamed, so a crash leaves either the whole file or none. Each writer keeps
//! its two newest checkpoints: the newest may be incomplete when a crash hits mid-way.

use serde::Serialize;
use serde::de::DeserializeOwned;
use std::io::{BufReader, BufWriter, Read, Write};
use std::path::{Path, PathBuf};

/// The folder of a run's checkpoints.
pub const DIR: &str = "checkpoint";
const LIMIT: usize = 1 << 30;

fn config() -> impl bincode::config::Config {
    bincode::config::standard().with_limit::<LIMIT>()
}

/// Who wrote a checkpoint file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Writer {
    Server,
    /// 0-based taker index.
    Taker(usize),
}

impl Writer {
    fn prefix(self) -> String {
        match self {
            Writer::Server => "server-".into(),
            Writer::Taker(me) => format!("taker-{}-", me + 1),
        }
    }
}

/// The folder holding `run`'s checkpoints.
pub fn dir(run: &Path) -> PathBuf {
    run.join(DIR)
}

/// The file `writer` writes for the checkpoint at `cycle`.
pub fn file(run: &Path, writer: Writer, cycle: u64) -> PathBuf {
    dir(run).join(format!("{}{cycle}.bin", writer.prefix()))
}

/// Why a checkpoint file could not be written or read; every variant names the file.
#[derive(Debug, thiserror::Error)]
pub enum CheckpointFileError {
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{path}: encoding the checkpoint: {source}")]
    Encode {
        path: PathBuf,
        source: bincode::error::EncodeError,
    },
    #[error("{path}: not an aarl {what} checkpoint (wrong header)")]
    Magic { path: PathBuf, what: &'static str },
    #[error("{path}: the checkpoint is damaged: {source}")]
    Decode {
        path: PathBuf,
        source: bincode::error::DecodeError,
    },
}

/// Writes `magic` and `value` to `path` atomically (temporary sibling, sync, rename).
pub fn write<T: Serialize>(
    path: &Path,
    magic: &[u8; 8],
    value: &T,
) -> Result<(), CheckpointFileError> {
    let io = |source| CheckpointFileError::Io {
        path: path.to_path_buf(),
        source,
    };
    if let Some(parent) = path.parent() {
        std::fs::create_dir_all(parent).map_err(io)?;
    }
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".tmp");
    let tmp = PathBuf::from(tmp);
    let mut w = BufWriter::new(std::fs::File::create(&tmp).map_err(io)?);
    w.write_all(magic).map_err(io)?;
    bincode::serde::encode_into_std_write(value, &mut w, config()).map_err(|source| {
        CheckpointFileError::Encode {
            path: path.to_path_buf(),
            source,
        }
    })?;
    w.into_inner()
        .map_err(|e| io(e.into_error()))?
        .sync_all()
        .map_err(io)?;
    std::fs::rename(&tmp, path).map_err(io)
}

/// Reads a file written by [`write`] with the same `magic`; `what` names the kind in errors.
pub fn read<T: DeserializeOwned>(
    path: &Path,
    magic: &[u8; 8],
    what: &'static str,
) -> Result<T, CheckpointFileError> {
    let file = std::fs::File::open(path).map_err(|source| CheckpointFileError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let mut r = BufReader::new(file);
    let mut head = [0u8; 8];
    if r.read_exact(&mut head).is_err() || &head != magic {
        return Err(CheckpointFileError::Magic {
            path: path.to_path_buf(),
            what,
        });
    }
    bincode::serde::decode_from_std_read(&mut r, config()).map_err(|source| {
        CheckpointFileError::Decode {
            path: path.to_path_buf(),
            source,
        }
    })
}

/// The cycles of `writer`'s checkpoint files in `run`, newest first (none if the folder is
/// missing).
pub fn cycles(run: &Path, writer: Writer) -> Vec<u64> {
    let prefix = writer.prefix();
    let mut found: Vec<u64> = std::fs::read_dir(dir(run))
        .into_iter()
        .flatten()
        .filter_map(|entry| {
            let name = entry.ok()?.file_name();
            let name = name.to_str()?;
            name.strip_prefix(prefix.as_str())?
                .strip_suffix(".bin")?
                .parse()
                .ok()
        })
        .collect();
    found.sort_unstable_by(|a, b| b.cmp(a));
    found
}

/// Removes `writer`'s checkpoint files except those of the cycles in `keep` (and leftover
/// temporaries); a file that cannot be removed is only worth a warning.
pub fn prune(run: &Path, writer: Writer, keep: &[u64]) {
    for cycle in cycles(run, writer) {
        if !keep.contains(&cycle) {
            let path = file(run, writer, cycle);
            // This crate does not log; stderr reaches the process's log file.
            if let Err(e) = std::fs::remove_file(&path) {
                eprintln!(
                    "warning: removing the old checkpoint {}: {e}",
                    path.display()
                );
            }
        }
    }
}

/// CRC-32 of the first `len` bytes of `path` (an episode log as far as a checkpoint got).
pub fn prefix_crc32(path: &Path, len: u64) -> std::io::Result<u32> {
    let mut r = BufReader::new(std::fs::File::open(path)?).take(len);
    let mut hasher = crc32fast::Hasher::new();
    let mut buf = [0u8; 64 * 1024];
    let mut seen = 0u64;
    loop {
        let n = r.read(&mut buf)?;
        if n == 0 {
            break;
        }
        hasher.update(&buf[..n]);
        seen += n as u64;
    }
    if seen < len {
        return Err(std::io::Error::new(
            std::io::ErrorKind::UnexpectedEof,
            format!(
                "{} holds {seen} bytes, the checkpoint expects {len}",
                path.display()
            ),
        ));
    }
    Ok(hasher.finalize())
}

/// CRC-32 of the run's `config.toml`: a checkpoint belongs to the configuration it was made
/// with, and resuming under another one is refused.
pub fn config_crc32(config: &Path) -> std::io::Result<u32> {
    Ok(crc32fast::hash(&std::fs::read(config)?))
}

/// When the server takes a checkpoint: every `episodes` finished episodes, else every
/// `seconds` of wall time, else never.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CheckpointEvery {
    Episodes(u64),
    Seconds(u64),
    Never,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn files_round_trip_and_are_listed_newest_first_and_pruned() {
        let run = tempfile::tempdir().unwrap();
        let run = run.path();
        let value = (7u64, vec![1.5f64, -0.0, f64::MIN_POSITIVE]);
        for cycle in [5, 105, 55] {
            write(&file(run, Writer::Server, cycle), b"TESTMAG1", &value).unwrap();
        }
        write(&file(run, Writer::Taker(1), 55), b"TESTMAG1", &value).unwrap();
        assert_eq!(cycles(run, Writer::Server), [105, 55, 5]);
        assert_eq!(cycles(run, Writer::Taker(1)), [55]);
        assert_eq!(cycles(run, Writer::Taker(0)), Vec::<u64>::new());
        let back: (u64, Vec<f64>) =
            read(&file(run, Writer::Server, 55), b"TESTMAG1", "test").unwrap();
        assert_eq!(back.0, 7);
        assert_eq!(back.1.iter().map(|x| x.to_bits()).collect::<Vec<_>>(), {
            value.1.iter().map(|x| x.to_bits()).collect::<Vec<_>>()
        });
        let e = read::<(u64, Vec<f64>)>(&file(run, Writer::Server, 55), b"OTHERMAG", "test")
            .unwrap_err();
        assert!(e.to_string().contains("server-55.bin"), "{e}");
        prune(run, Writer::Server, &[105, 55]);
        assert_eq!(cycles(run, Writer::Server), [105, 55]);
        assert_eq!(
            cycles(run, Writer::Taker(1)),
            [55],
            "another writer's files stay"
        );
    }

    #[test]
    fn a_damaged_file_is_an_error_naming_it() {
        let run = tempfile::tempdir().unwrap();
        let path = file(run.path(), Writer::Taker(0), 10);
        write(&path, b"TESTMAG1", &vec![3u64; 100]).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        std::fs::write(&path, &bytes[..bytes.len() / 2]).unwrap();
        let e = read::<Vec<u64>>(&path, b"TESTMAG1", "test").unwrap_err();
        assert!(matches!(e, CheckpointFileError::Decode { .. }), "{e}");
        assert!(e.to_string().contains("taker-1-10.bin"), "{e}");
        std::fs::write(&path, b"AARL").unwrap();
        assert!(matches!(
            read::<Vec<u64>>(&path, b"TESTMAG1", "test"),
            Err(CheckpointFileError::Magic { .. })
        ));
    }
}
