//! The processes a test started, found by where they run: LAMMPS runs in its run folder.

use std::path::Path;

/// Names of the processes whose working directory is `dir` or lies inside it.
pub fn under(dir: &Path) -> Vec<String> {
    let dir = dir.canonicalize().unwrap();
    std::fs::read_dir("/proc")
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| {
            e.file_name()
                .to_string_lossy()
                .chars()
                .all(|c| c.is_ascii_digit())
        })
        .filter(|e| std::fs::read_link(e.path().join("cwd")).is_ok_and(|cwd| cwd.starts_with(&dir)))
        .map(|e| {
            std::fs::read_to_string(e.path().join("comm"))
                .unwrap_or_default()
                .trim()
                .to_string()
        })
        .collect()
}

/// The processes still running under `dir` once `patience` has passed, polled every 20 ms
/// (empty as soon as none is left). A stopped serial LAMMPS leaves Open MPI's singleton daemon
/// `orted`, in a session of its own, for up to about 2 s after it.
pub fn left_after(dir: &Path, patience: std::time::Duration) -> Vec<String> {
    let deadline = std::time::Instant::now() + patience;
    loop {
        let left = under(dir);
        if left.is_empty() || std::time::Instant::now() > deadline {
            return left;
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
}
