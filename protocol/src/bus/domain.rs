//! The run's own iceoryx2 domain (DEPENDENCIES.md, "Isolation of concurrent runs"): a short
//! prefix for its shared-memory files in `/dev/shm` and a root folder for its other files. Every
//! process gets both through the environment ([`super::ENV_PREFIX`], [`super::ENV_ROOT`]) and
//! [`super::Bus::open`] sets `cfg.global.prefix` and `cfg.global.set_root_path(..)` from them;
//! the supervisor removes both after the run.

use std::io;
use std::path::{Component, Path, PathBuf};

/// Where iceoryx2 puts its shared memory on Linux.
pub const SHM_DIR: &str = "/dev/shm";

/// One run's iceoryx2 domain.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BusDomain {
    /// Prefix of every shared-memory file of the run, e.g. `yr4d2_`.
    pub prefix: String,
    /// Folder for the run's non-shm files, e.g. `/tmp/yamor-bus/4d2`.
    pub root: PathBuf,
}

impl BusDomain {
    /// The domain of run `run_id`: prefix `yr<hex>_`, root `<tmp>/yamor-bus/<hex>`. Both stay
    /// short (the unix socket path limit is about 100 bytes and iceoryx2 appends its own names).
    pub fn for_run(run_id: u64) -> BusDomain {
        let hex = format!("{run_id:x}");
        BusDomain {
            prefix: format!("yr{hex}_"),
            root: std::env::temp_dir().join("yamor-bus").join(hex),
        }
    }

    /// Deletes `/dev/shm/<prefix>*` and the root folder with everything in it. Returns how many
    /// entries went: each shm entry, each file or folder inside the root, and the root itself.
    /// A missing `/dev/shm` or root counts as nothing to do. Refuses (InvalidInput) a prefix that
    /// is empty, has a `/` or is shorter than 3 characters, and a root that is not an absolute
    /// path at least two folders deep, so that a wrong domain cannot delete someone else's files.
    pub fn remove_resources(&self) -> io::Result<usize> {
        self.check()?;
        let shm = remove_prefixed(Path::new(SHM_DIR), &self.prefix)?;
        let root = remove_tree(&self.root)?;
        Ok(shm + root)
    }

    fn check(&self) -> io::Result<()> {
        let bad = |what: String| Err(io::Error::new(io::ErrorKind::InvalidInput, what));
        if self.prefix.len() < 3 || self.prefix.contains(['/', '\0']) || self.prefix.contains("..")
        {
            return bad(format!("refusing bus prefix {:?}", self.prefix));
        }
        let normal = self
            .root
            .components()
            .filter(|c| matches!(c, Component::Normal(_)))
            .count();
        let only_normal = self
            .root
            .components()
            .all(|c| matches!(c, Component::Normal(_) | Component::RootDir));
        if !self.root.is_absolute() || normal < 2 || !only_normal {
            return bad(format!("refusing bus root {}", self.root.display()));
        }
        Ok(())
    }
}

/// Removes the entries of `dir` whose name starts with `prefix`; returns how many.
fn remove_prefixed(dir: &Path, prefix: &str) -> io::Result<usize> {
    let entries = match std::fs::read_dir(dir) {
        Ok(entries) => entries,
        Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(0),
        Err(e) => return Err(e),
    };
    let mut removed = 0;
    for entry in entries {
        let entry = entry?;
        let name = entry.file_name();
        if !name.as_encoded_bytes().starts_with(prefix.as_bytes()) {
            continue;
        }
        let path = entry.path();
        let result = if entry.file_type()?.is_dir() {
            std::fs::remove_dir_all(&path)
        } else {
            std::fs::remove_file(&path)
        };
        match result {
            Ok(()) => removed += 1,
            Err(e) if e.kind() == io::ErrorKind::NotFound => {}
            Err(e) => return Err(e),
        }
    }
    Ok(removed)
}

/// Removes `root` and everything under it; returns how many entries went (root included).
fn remove_tree(root: &Path) -> io::Result<usize> {
    let meta = match std::fs::symlink_metadata(root) {
        Ok(meta) => meta,
        Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(0),
        Err(e) => return Err(e),
    };
    if !meta.is_dir() {
        std::fs::remove_file(root)?;
        return Ok(1);
    }
    let mut removed = 0;
    for entry in std::fs::read_dir(root)? {
        let entry = entry?;
        // symlink_metadata above: a symlink to a folder is removed, never followed.
        removed += remove_tree(&entry.path())?;
    }
    std::fs::remove_dir(root)?;
    Ok(removed + 1)
}
