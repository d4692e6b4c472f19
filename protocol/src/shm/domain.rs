use super::{IpcError, OpenError};
use crate::procfs;
use crate::service::domain_prefix;
use iceoryx2::config::Config;
use iceoryx2::node::{Node, NodeBuilder, node_name::NodeName};
use iceoryx2::prelude::{FileName, Path as IoxPath, SemanticString, SignalHandlingMode};
use std::path::{Path, PathBuf};

/// Directory under which every run gets its own iceoryx2 root path.
pub const ROOT_BASE: &str = "/tmp/aarl-iox2";
/// Where iceoryx2 0.10 puts its shared-memory segments on Linux.
const SHM_DIR: &str = "/dev/shm";

/// The iceoryx2 configuration of one run. Every process of the run builds it from the run id
/// alone, so they agree without exchanging anything; two runs never share a prefix (shared
/// memory) or a root path (static configs, node files, sockets).
#[derive(Debug, Clone)]
pub struct Domain {
    run_id: u64,
    prefix: String,
    root: PathBuf,
    config: Config,
}

impl Domain {
    pub fn new(run_id: u64) -> Result<Domain, OpenError> {
        let prefix = domain_prefix(run_id);
        let root = Path::new(ROOT_BASE).join(&prefix);
        // `Config::default()`, not `global_config()`: a stray iceoryx2.toml in the working or
        // home directory must not change a run.
        let mut config = Config::default();
        config.global.prefix = FileName::new(prefix.as_bytes()).map_err(|e| OpenError::Domain {
            run_id,
            detail: format!("prefix {prefix:?}: {e:?}"),
        })?;
        let root_text = format!("{}/", root.display());
        let root_path = IoxPath::new(root_text.as_bytes()).map_err(|e| OpenError::Domain {
            run_id,
            detail: format!("root path {root_text:?}: {e:?}"),
        })?;
        config.global.set_root_path(&root_path);
        // No dead-node sweeps: a run whose process died is over, and the launcher removes the
        // whole domain once every process is gone. A sweep racing a peer's normal exit finds
        // a half-removed node and falls back to the *global* config (seen as a
        // "Config::global_config()" warning), which must not happen inside a run's domain.
        config.global.node.cleanup_dead_nodes_on_creation = false;
        config.global.node.cleanup_dead_nodes_on_destruction = false;
        config.global.service.cleanup_dead_nodes_on_open = false;
        Ok(Domain {
            run_id,
            prefix,
            root,
            config,
        })
    }

    pub fn run_id(&self) -> u64 {
        self.run_id
    }

    /// The iceoryx2 `global.prefix` (every shared-memory file of the run starts with it).
    pub fn prefix(&self) -> &str {
        &self.prefix
    }

    /// The run's iceoryx2 root path (static service configs, node files).
    pub fn root_path(&self) -> &Path {
        &self.root
    }

    pub fn config(&self) -> &Config {
        &self.config
    }

    /// A node in this domain. Signal handling is disabled: the binaries own signals, and every
    /// wait in this crate is bounded instead.
    pub fn node<S: iceoryx2::service::Service>(&self, name: &str) -> Result<Node<S>, IpcError> {
        let node_name = NodeName::new(name).map_err(|e| IpcError::new("name node", name, e))?;
        NodeBuilder::new()
            .name(&node_name)
            .config(&self.config)
            .signal_handling_mode(SignalHandlingMode::Disabled)
            .create::<S>()
            .map_err(|e| IpcError::new("create node", name, e))
    }

    /// Removes every file of this domain; see [`remove_domain_resources`].
    pub fn remove_resources(&self) -> std::io::Result<usize> {
        remove_domain_resources(self.run_id)
    }
}

/// Removes every shared-memory segment (`/dev/shm/<prefix>*`) and the root-path tree of a run.
/// Call it only after every process of the run has exited (a live process would lose its
/// resources under its feet). Returns the number of entries removed; a missing file is not an
/// error, so it is safe to call twice.
pub fn remove_domain_resources(run_id: u64) -> std::io::Result<usize> {
    let prefix = domain_prefix(run_id);
    let mut removed = 0;
    match std::fs::read_dir(SHM_DIR) {
        Ok(entries) => {
            for entry in entries {
                let entry = entry?;
                if entry.file_name().to_string_lossy().starts_with(&prefix) {
                    match std::fs::remove_file(entry.path()) {
                        Ok(()) => removed += 1,
                        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
                        Err(e) => return Err(e),
                    }
                }
            }
        }
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
        Err(e) => return Err(e),
    }
    let root = Path::new(ROOT_BASE).join(&prefix);
    match std::fs::remove_dir_all(&root) {
        Ok(()) => removed += 1,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
        Err(e) => return Err(e),
    }
    // The owner record, if the launcher wrote one (absent for a run started by hand).
    let _ = std::fs::remove_file(owner_path(run_id));
    Ok(removed)
}

/// Where the owner of a run's domain is recorded (beside its root path).
fn owner_path(run_id: u64) -> PathBuf {
    Path::new(ROOT_BASE).join(format!("{}.owner", domain_prefix(run_id)))
}

/// Whether a process of the run (started with `--run-id <hex>`) is still running.
fn run_has_processes(run_id: u64) -> bool {
    let hex = format!("{run_id:016x}");
    procfs::processes().any(|(_, args)| procfs::has_arg(&args, "--run-id", hex.as_bytes()))
}

/// Records this process (the launcher) as the owner of `run_id`'s domain, before any process of
/// the run creates a file in it: once the owner is gone, [`sweep_dead_domains`] may remove
/// whatever the run left behind.
pub fn claim_domain(run_id: u64) -> std::io::Result<()> {
    let pid = std::process::id();
    let started =
        procfs::start_time(pid).ok_or_else(|| std::io::Error::other("no /proc/self/stat"))?;
    std::fs::create_dir_all(ROOT_BASE)?;
    std::fs::write(owner_path(run_id), format!("{pid} {started}\n"))
}

/// Removes the domains of runs whose owner (see [`claim_domain`]) is no longer running: what a
/// launcher killed by SIGKILL or the OOM killer could not remove itself. Returns the run ids
/// swept. Domains without an owner record (a server started by hand) are left alone.
pub fn sweep_dead_domains() -> std::io::Result<Vec<u64>> {
    let mut swept = Vec::new();
    let entries = match std::fs::read_dir(ROOT_BASE) {
        Ok(entries) => entries,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(swept),
        Err(e) => return Err(e),
    };
    for entry in entries.flatten() {
        let name = entry.file_name();
        let Some(hex) = name
            .to_str()
            .and_then(|n| n.strip_prefix("aarl"))
            .and_then(|n| n.strip_suffix("_.owner"))
        else {
            continue;
        };
        let Ok(run_id) = u64::from_str_radix(hex, 16) else {
            continue;
        };
        let Ok(text) = std::fs::read_to_string(entry.path()) else {
            continue;
        };
        let mut fields = text.split_whitespace().map(str::parse::<u64>);
        let (Some(Ok(pid)), Some(Ok(started))) = (fields.next(), fields.next()) else {
            continue;
        };
        let alive = u32::try_from(pid).ok().and_then(procfs::start_time) == Some(started);
        // The owner's children end within moments of it (`follow_launcher`); wait for them.
        if !alive && !run_has_processes(run_id) {
            remove_domain_resources(run_id)?;
            swept.push(run_id);
        }
    }
    Ok(swept)
}

/// Files of a domain still present (shared memory and root path), for tests and the
/// launcher's leak check.
pub fn domain_leftovers(run_id: u64) -> Vec<PathBuf> {
    let prefix = domain_prefix(run_id);
    let mut left = Vec::new();
    if let Ok(entries) = std::fs::read_dir(SHM_DIR) {
        for entry in entries.flatten() {
            if entry.file_name().to_string_lossy().starts_with(&prefix) {
                left.push(entry.path());
            }
        }
    }
    let root = Path::new(ROOT_BASE).join(&prefix);
    if root.exists() {
        left.push(root);
    }
    left
}
