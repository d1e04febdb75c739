//! Stale run domains found from the files themselves, not from the registry: a supervisor
//! killed with SIGKILL cannot remove its run's `/dev/shm/yr<hex>_*` files and bus folder
//! `<tmp>/yamor-bus/<hex>`, and its registry entry may be gone already (an earlier `yamor ps`
//! dropped it while the children were still dying). [`sweep`] removes every such domain that no
//! live process owns.
//!
//! A process owns a domain when it has one of the domain's files mapped or open, or carries the
//! domain's prefix in its environment (a child spawned but not yet on the bus). Zombies own
//! nothing ([`super::registry::pid_alive`]). Only domains whose files are all at least
//! [`MIN_AGE`] old are swept, so that a run being set up, or a test's fake files, are left alone.

use super::registry::LiveRun;
use protocol::bus::{BusDomain, SHM_DIR};
use std::path::{Path, PathBuf};
use std::time::{Duration, SystemTime};

/// Files younger than this are never swept.
pub const MIN_AGE: Duration = Duration::from_secs(10);

/// The hex run id of a `/dev/shm` entry of a run domain (`yr<hex>_...`).
fn shm_hex(name: &str) -> Option<&str> {
    let rest = name.strip_prefix("yr")?;
    let (hex, _) = rest.split_once('_')?;
    is_hex(hex).then_some(hex)
}

fn is_hex(s: &str) -> bool {
    !s.is_empty() && s.len() <= 16 && s.bytes().all(|b| b.is_ascii_hexdigit())
}

/// The domain of the run whose id is `hex`, as [`BusDomain::for_run`] names it.
fn domain_of(hex: &str) -> Option<BusDomain> {
    u64::from_str_radix(hex, 16).ok().map(BusDomain::for_run)
}

/// Every run domain that has files: from the `/dev/shm` prefixes and the bus folders.
pub fn domains_on_disk() -> Vec<BusDomain> {
    let mut hexes: Vec<String> = Vec::new();
    if let Ok(entries) = std::fs::read_dir(SHM_DIR) {
        for e in entries.flatten() {
            if let Some(hex) = shm_hex(&e.file_name().to_string_lossy()) {
                hexes.push(hex.to_string());
            }
        }
    }
    let folders = BusDomain::for_run(1)
        .root
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_default();
    if let Ok(entries) = std::fs::read_dir(&folders) {
        for e in entries.flatten() {
            let name = e.file_name().to_string_lossy().to_string();
            if is_hex(&name) {
                hexes.push(name);
            }
        }
    }
    hexes.sort();
    hexes.dedup();
    hexes.iter().filter_map(|h| domain_of(h)).collect()
}

/// The domain's files: its `/dev/shm` entries and its bus folder (if any).
fn files_of(domain: &BusDomain) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(SHM_DIR)
        .map(|entries| {
            entries
                .flatten()
                .filter(|e| {
                    e.file_name()
                        .as_encoded_bytes()
                        .starts_with(domain.prefix.as_bytes())
                })
                .map(|e| e.path())
                .collect()
        })
        .unwrap_or_default();
    if domain.root.exists() {
        files.push(domain.root.clone());
    }
    files
}

/// What every live process of this user holds: its environment, mappings and open files, as
/// one text per process.
fn holdings() -> Vec<String> {
    let me = std::process::id();
    let Ok(procs) = std::fs::read_dir("/proc") else {
        return Vec::new();
    };
    let mut all = Vec::new();
    for p in procs.flatten() {
        let name = p.file_name().to_string_lossy().to_string();
        let Ok(pid) = name.parse::<u32>() else {
            continue;
        };
        if pid == me || !super::registry::pid_alive(pid) {
            continue;
        }
        let dir = p.path();
        let mut text = String::new();
        if let Ok(env) = std::fs::read(dir.join("environ")) {
            text.push_str(&String::from_utf8_lossy(&env).replace('\0', "\n"));
        }
        if let Ok(maps) = std::fs::read_to_string(dir.join("maps")) {
            text.push_str(&maps);
        }
        if let Ok(fds) = std::fs::read_dir(dir.join("fd")) {
            for fd in fds.flatten() {
                if let Ok(target) = std::fs::read_link(fd.path()) {
                    text.push('\n');
                    text.push_str(&target.to_string_lossy());
                }
            }
        }
        all.push(text);
    }
    all
}

/// Whether a process holding `text` owns `domain`.
fn owns(text: &str, domain: &BusDomain) -> bool {
    let shm = format!("{SHM_DIR}/{}", domain.prefix);
    let env = format!("{}={}", protocol::bus::ENV_PREFIX, domain.prefix);
    let root = domain.root.to_string_lossy();
    let inside = format!("{root}/");
    text.contains(&shm)
        || text.contains(&inside)
        || text.lines().any(|l| l == env || l.ends_with(root.as_ref()))
}

fn young(files: &[PathBuf], now: SystemTime) -> bool {
    files.iter().any(|f| {
        std::fs::symlink_metadata(f)
            .and_then(|m| m.modified())
            .map_or(true, |t| {
                now.duration_since(t).unwrap_or_default() < MIN_AGE
            })
    })
}

/// Removes every run domain on disk that no run in `live` (the registry's live runs) names and
/// no live process owns; returns each removed domain and how many entries went.
pub fn sweep(live: &[LiveRun]) -> Vec<(BusDomain, usize)> {
    let candidates: Vec<(BusDomain, Vec<PathBuf>)> = domains_on_disk()
        .into_iter()
        .filter(|d| !live.iter().any(|r| r.bus_prefix == d.prefix))
        .map(|d| {
            let files = files_of(&d);
            (d, files)
        })
        .filter(|(_, files)| !files.is_empty() && !young(files, SystemTime::now()))
        .collect();
    if candidates.is_empty() {
        return Vec::new();
    }
    let held = holdings();
    let mut removed = Vec::new();
    for (domain, _) in candidates {
        if held.iter().any(|text| owns(text, &domain)) {
            continue;
        }
        match domain.remove_resources() {
            Ok(n) => {
                tracing::info!(prefix = %domain.prefix, removed = n, "stale run domain removed");
                removed.push((domain, n));
            }
            Err(e) => {
                tracing::warn!(prefix = %domain.prefix, error = %e, "cannot remove a stale run domain")
            }
        }
    }
    removed
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_run_domain_is_named_by_its_shm_prefix_or_its_folder() {
        assert_eq!(shm_hex("yr4d2_service.dynamic"), Some("4d2"));
        assert_eq!(shm_hex("yr4d2"), None);
        assert_eq!(shm_hex("yrxyz_a"), None);
        assert_eq!(shm_hex("other_4d2"), None);
        assert_eq!(domain_of("4d2"), Some(BusDomain::for_run(0x4d2)));
    }

    #[test]
    fn a_process_owns_a_domain_by_its_mappings_files_or_environment() {
        let d = BusDomain::for_run(0x4d2);
        assert!(owns("7f00-7f10 rw-s 0 00:1a 5 /dev/shm/yr4d2_x\n", &d));
        assert!(owns("PATH=/bin\nYAMOR_BUS_PREFIX=yr4d2_\n", &d));
        assert!(owns(&format!("\n{}/nodes/a", d.root.display()), &d));
        assert!(!owns("YAMOR_BUS_PREFIX=yr4d20_\n/dev/shm/yr4d20_x", &d));
    }
}
