//! Saving and loading a [`Learner`] mid-run: weights, traces, the exploration generator and
//! the episode in progress (s_t's tiles, a_t, Φ(s_t, a_t), lp), so a resumed run continues
//! bit for bit as the uninterrupted one. Format: the 8 bytes `AARLLRN2`, then bincode 2
//! (standard configuration) of the learner's fields; the decoder refuses more than 1 GiB and
//! every loaded invariant is checked, so a damaged file is an error, never a panic. Version 2
//! added `learner.hashing` and the collision table; a version-1 file is refused by name.

use crate::learning::learner_config::LearnerConfig;
use crate::learning::sarsa::{Episode, Learner, trace_lives};
use crate::learning::state_vector::VarKind;
use rand_pcg::Pcg64Mcg;
use serde::{Deserialize, Serialize};
use std::io::{Read, Write};
use std::path::{Path, PathBuf};

const MAGIC: &[u8; 8] = b"AARLLRN2";
/// The format before the collision table (aarl up to issue 9's table-size study).
const MAGIC_V1: &[u8; 8] = b"AARLLRN1";
const LIMIT: usize = 1 << 30;

fn bincode_config() -> impl bincode::config::Config {
    bincode::config::standard().with_limit::<LIMIT>()
}

/// Why a checkpoint could not be written or read.
#[derive(Debug, thiserror::Error)]
pub enum CheckpointError {
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("checkpoint write failed: {0}")]
    Write(#[from] std::io::Error),
    #[error("checkpoint encoding failed: {0}")]
    Encode(#[from] bincode::error::EncodeError),
    #[error("not an aarl learner checkpoint (wrong header)")]
    Magic,
    #[error(
        "a learner checkpoint of an older aarl (format 1, before learner.hashing): \
         this version cannot resume it; start the run afresh"
    )]
    OldFormat,
    #[error("checkpoint is damaged: {0}")]
    Decode(#[from] bincode::error::DecodeError),
    #[error("checkpoint is inconsistent: {0}")]
    Invalid(String),
}

#[derive(Serialize)]
struct Saved<'a> {
    config: &'a LearnerConfig,
    kinds: &'a [VarKind],
    n_actions: usize,
    weights: &'a [f64],
    ring: &'a [u32],
    trace_values: &'a [f64],
    newest: usize,
    live: usize,
    rng: &'a Pcg64Mcg,
    episode: &'a Episode,
    tiles: &'a [u32],
    /// The collision table's check values (empty with plain hashing) and overflows.
    check: &'a [u64],
    overflows: u64,
}

#[derive(Deserialize)]
struct Loaded {
    config: LearnerConfig,
    kinds: Vec<VarKind>,
    n_actions: usize,
    weights: Vec<f64>,
    ring: Vec<u32>,
    trace_values: Vec<f64>,
    newest: usize,
    live: usize,
    rng: Pcg64Mcg,
    episode: Episode,
    tiles: Vec<u32>,
    check: Vec<u64>,
    overflows: u64,
}

/// Writes `learner` to `w`.
pub fn save(learner: &Learner, mut w: impl Write) -> Result<(), CheckpointError> {
    w.write_all(MAGIC)?;
    let saved = Saved {
        config: &learner.config,
        kinds: &learner.kinds,
        n_actions: learner.n_actions,
        weights: learner.weights(),
        ring: &learner.traces.ring,
        trace_values: &learner.traces.value,
        newest: learner.traces.newest,
        live: learner.traces.live,
        rng: &learner.rng,
        episode: &learner.episode,
        tiles: &learner.tiles,
        check: learner
            .coder
            .collision_table()
            .map_or(&[][..], |t| &t.check[..]),
        overflows: learner.coder.collision_table().map_or(0, |t| t.overflows()),
    };
    bincode::serde::encode_into_std_write(&saved, &mut w, bincode_config())?;
    w.flush()?;
    Ok(())
}

/// Reads a learner written by [`save`].
pub fn load(mut r: impl Read) -> Result<Learner, CheckpointError> {
    let mut magic = [0u8; 8];
    r.read_exact(&mut magic)
        .map_err(|_| CheckpointError::Magic)?;
    if &magic == MAGIC_V1 {
        return Err(CheckpointError::OldFormat);
    }
    if &magic != MAGIC {
        return Err(CheckpointError::Magic);
    }
    let l: Loaded = bincode::serde::decode_from_std_read(&mut r, bincode_config())?;
    let invalid = |what: String| CheckpointError::Invalid(what);
    // Sizes first, against the decoded (already bounded) vectors, so a damaged table_bits
    // cannot make the learner allocate a huge table.
    l.config.validate().map_err(|e| invalid(e.to_string()))?;
    let need = (1usize << l.config.table_bits).saturating_mul(l.n_actions);
    if l.weights.len() != need {
        return Err(invalid(format!(
            "{} weights, the configuration needs {need}",
            l.weights.len()
        )));
    }
    let active = l.kinds.len().saturating_mul(l.config.tilings);
    if l.tiles.len() != active {
        return Err(invalid(format!(
            "{} active tiles, the configuration gives {active}",
            l.tiles.len()
        )));
    }
    if l.ring.len()
        != trace_lives(&l.config)
            .saturating_mul(active)
            .saturating_add(1)
    {
        return Err(invalid("trace ring does not fit the configuration".into()));
    }
    let mut learner = Learner::with_rng(&l.config, &l.kinds, l.n_actions, l.rng)
        .map_err(|e| invalid(e.to_string()))?;
    let slots = learner.coder.slots();
    if l.tiles.iter().any(|&s| s as usize >= slots) {
        return Err(invalid(format!("a tile outside the {slots}-slot table")));
    }
    if !learner.coder.restore_table(l.check, l.overflows) {
        return Err(invalid(format!(
            "the collision table does not fit learner.hashing = {:?} with {slots} slots",
            l.config.hashing
        )));
    }
    if l.episode.action >= l.n_actions || !l.episode.phi.is_finite() || !l.episode.lp.is_finite() {
        return Err(invalid(format!("episode state {:?}", l.episode)));
    }
    let t = &mut learner.traces;
    if l.ring.len() != t.ring.len() || l.trace_values.len() != t.value.len() {
        return Err(invalid("trace ring does not fit the configuration".into()));
    }
    if l.newest >= t.value.len() || l.live > t.value.len() {
        return Err(invalid(format!(
            "trace generations {} of {}",
            l.live,
            t.value.len()
        )));
    }
    t.ring = l.ring;
    t.value = l.trace_values;
    t.newest = l.newest;
    t.live = l.live;
    let trash = t.trash();
    if t.ring.iter().any(|&w| w > trash) {
        return Err(invalid("a trace outside the table".into()));
    }
    if (0..t.live).any(|age| !(t.value[t.slot(age)].is_finite() && t.value[t.slot(age)] > 0.0)) {
        return Err(invalid("a trace that is not a positive number".into()));
    }
    if !t.reindex() {
        return Err(invalid("a weight with two live traces".into()));
    }
    learner.weights[..l.weights.len()].copy_from_slice(&l.weights);
    learner.episode = l.episode;
    learner.tiles = l.tiles;
    Ok(learner)
}

/// Saves to `path` atomically (a sibling temporary file, then a rename), so a crash mid-write
/// leaves the previous checkpoint intact.
pub fn save_file(learner: &Learner, path: &Path) -> Result<(), CheckpointError> {
    let io = |source| CheckpointError::Io {
        path: path.to_path_buf(),
        source,
    };
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".tmp");
    let tmp = PathBuf::from(tmp);
    let file = std::fs::File::create(&tmp).map_err(io)?;
    let mut w = std::io::BufWriter::new(file);
    match save(learner, &mut w) {
        Ok(()) => {}
        Err(CheckpointError::Write(e)) => return Err(io(e)),
        Err(e) => return Err(e),
    }
    w.into_inner()
        .map_err(|e| io(e.into_error()))?
        .sync_all()
        .map_err(io)?;
    std::fs::rename(&tmp, path).map_err(io)
}

/// Loads from `path`; errors name the file.
pub fn load_file(path: &Path) -> Result<Learner, CheckpointError> {
    let file = std::fs::File::open(path).map_err(|source| CheckpointError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    load(std::io::BufReader::new(file)).map_err(|e| match e {
        CheckpointError::Invalid(what) => {
            CheckpointError::Invalid(format!("{}: {what}", path.display()))
        }
        other => other,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::learning::learner_config::Hashing;

    /// A deterministic stream of states for 2-Takeaway's 11 variables, and which decisions
    /// end an episode.
    fn state(i: usize) -> [f64; 11] {
        let mut s = [0.0; 11];
        for (k, v) in s.iter_mut().enumerate() {
            *v = ((i * 31 + k * 17) % 97) as f64 * 0.41;
        }
        s
    }

    fn drive(l: &mut Learner, from: usize, to: usize) {
        for i in from..to {
            let phi = [(i % 3) as f64, 2.0, 0.0];
            if !l.in_episode() {
                l.start_episode(&state(i), Some(&phi)).unwrap();
            } else if i.is_multiple_of(23) {
                l.end_episode(10.0).unwrap();
            } else {
                l.step(-1.0, &state(i), Some(&phi)).unwrap();
            }
        }
    }

    #[test]
    fn resume_equals_uninterrupted_bit_for_bit() {
        resume_with(Hashing::Plain);
        resume_with(Hashing::CollisionSafe);
    }

    fn resume_with(hashing: Hashing) {
        let config = LearnerConfig {
            epsilon: 0.2,
            table_bits: 12,
            hashing,
            ..LearnerConfig::default()
        };
        let mut straight = Learner::takeaway(&config, 2, 42).unwrap();
        drive(&mut straight, 0, 300);

        let mut first = Learner::takeaway(&config, 2, 42).unwrap();
        drive(&mut first, 0, 137); // mid-episode, with live traces and lp ≠ 0
        assert!(first.in_episode() && first.live_traces() > 0);
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("taker-1.ckpt");
        save_file(&first, &path).unwrap();
        let mut resumed = load_file(&path).unwrap();
        assert_eq!(resumed, first);
        drop(first);
        drive(&mut resumed, 137, 300);

        assert_eq!(resumed, straight);
        let bits = |l: &Learner| l.weights().iter().map(|w| w.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&resumed), bits(&straight));
        if hashing == Hashing::CollisionSafe {
            let table = resumed.coder.collision_table().unwrap();
            assert!(table.used() > 0);
            assert_eq!(Some(table), straight.coder.collision_table());
        }
    }

    #[test]
    fn damaged_files_are_errors() {
        let l = Learner::takeaway(
            &LearnerConfig {
                table_bits: 8,
                ..Default::default()
            },
            1,
            0,
        )
        .unwrap();
        let mut bytes = Vec::new();
        save(&l, &mut bytes).unwrap();
        let mut old = bytes.clone();
        old[..8].copy_from_slice(MAGIC_V1);
        assert!(matches!(load(&old[..]), Err(CheckpointError::OldFormat)));
        assert!(matches!(
            load(&b"NOTACKPT"[..]),
            Err(CheckpointError::Magic)
        ));
        assert!(matches!(
            load(&bytes[..bytes.len() / 2]),
            Err(CheckpointError::Decode(_))
        ));
        // Corrupt bytes all through the header and the first weights: each load must come
        // back (as an error or a learner), never panic or allocate without bound.
        for i in 8..400 {
            let mut b = bytes.clone();
            b[i] ^= 0x5a;
            let _ = load(&b[..]);
        }
        let missing = Path::new("/nonexistent/dir/x.ckpt");
        assert!(
            load_file(missing)
                .unwrap_err()
                .to_string()
                .contains("/nonexistent/dir/x.ckpt")
        );
    }
}
