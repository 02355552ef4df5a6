//! A sweep as a Slurm job array: one array task per run of the plan, each running
//! `springnet sweep --task $SLURM_ARRAY_TASK_ID DIR`, and the shell and `#SBATCH` quoting
//! the scripts need.

use super::{file_error, Plan, SweepError, SLURM_FILE};
use crate::observe::files::write_atomic;
use crate::study::Solver;
use std::path::{Path, PathBuf};

/// Writes `DIR/sweep.slurm` (executable) for the plan in the sweep folder `dir`, with `exe` the
/// springnet binary the tasks run, and the folder the tasks' logs go to (Slurm opens each
/// task's --output file before the script runs, so it must exist when the array is submitted).
/// Returns the script's path.
pub fn write_array(plan: &Plan, exe: &Path, dir: &Path) -> Result<PathBuf, SweepError> {
    let absolute = |p: &Path| std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf());
    let script = slurm_script(plan, &absolute(exe), &absolute(dir));
    let logs = dir.join("slurm");
    std::fs::create_dir_all(&logs).map_err(|e| file_error(&logs, e))?;
    let path = dir.join(SLURM_FILE);
    write_atomic(&path, script.as_bytes()).map_err(|e| file_error(&path, e))?;
    set_executable(&path);
    Ok(path)
}

#[cfg(unix)]
fn set_executable(path: &Path) {
    use std::os::unix::fs::PermissionsExt;
    let _ = std::fs::set_permissions(path, std::fs::Permissions::from_mode(0o755));
}

#[cfg(not(unix))]
fn set_executable(_path: &Path) {}

/// The Slurm job-array script: one array task per run of the plan, each running
/// `springnet sweep --task $SLURM_ARRAY_TASK_ID DIR` (a finished run is skipped, so resubmitting
/// the array is safe). `exe` and `dir` should be absolute.
pub fn slurm_script(plan: &Plan, exe: &Path, dir: &Path) -> String {
    let n = plan.runs.len();
    let engine = match plan.solver {
        Solver::Native => "native",
        Solver::Lammps => "lammps",
    };
    format!(
        "#!/bin/bash\n\
         # springnet sweep: {n} {engine} runs as a Slurm job array (one task per run).\n\
         # Submit with: sbatch {script}\n\
         # Each task is idempotent: a finished run folder is skipped. Afterwards gather the\n\
         # tables with: {exe} sweep --collect {dir}\n\
         #SBATCH --job-name=springnet-sweep\n\
         #SBATCH --array=0-{last}\n\
         #SBATCH --ntasks={ranks}\n\
         #SBATCH --cpus-per-task=1\n\
         #SBATCH --output={output}\n\
         set -euo pipefail\n\
         mkdir -p {dir}/slurm\n\
         exec {exe} sweep --quiet --task \"${{SLURM_ARRAY_TASK_ID:?run under sbatch or set \
             SLURM_ARRAY_TASK_ID}}\" {dir}\n",
        script = dir.join(SLURM_FILE).display(),
        exe = shell_quote(exe),
        dir = shell_quote(dir),
        output = sbatch_output(&dir.join("slurm"), "task_%a.out"),
        last = n.saturating_sub(1),
        // A LAMMPS run under mpirun takes one Slurm task per rank.
        ranks = if plan.solver == Solver::Lammps {
            plan.np.max(1)
        } else {
            1
        },
    )
}

/// The `#SBATCH --output` value for files `pattern` (a Slurm filename pattern such as
/// `task_%a.out`) in folder `dir`: a `%` in the folder's name is doubled so that Slurm takes it
/// literally, and a name with spaces or other shell characters is double-quoted, the only quoting
/// Slurm reads on `#SBATCH` lines.
pub fn sbatch_output(dir: &Path, pattern: &str) -> String {
    let s = format!("{}/{pattern}", dir.display().to_string().replace('%', "%%"));
    if s.chars()
        .all(|c| c.is_ascii_alphanumeric() || "/._-+=%".contains(c))
    {
        s
    } else {
        format!("\"{s}\"")
    }
}

/// `p` as one shell word.
pub fn shell_quote(p: &Path) -> String {
    let s = p.display().to_string();
    if s.chars()
        .all(|c| c.is_ascii_alphanumeric() || "/._-+=".contains(c))
    {
        s
    } else {
        format!("'{}'", s.replace('\'', "'\\''"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sbatch_output_quotes_spaces_and_keeps_only_the_pattern_percent() {
        assert_eq!(
            sbatch_output(Path::new("/a/b"), "task_%a.out"),
            "/a/b/task_%a.out"
        );
        assert_eq!(
            sbatch_output(Path::new("/my runs/50%"), "task_%a.out"),
            "\"/my runs/50%%/task_%a.out\""
        );
    }
}
