//! Where a reproduced figure's runs live under the output folder (default runs/paper):
//! `pool/NAME/runs/RUN` holds the run folders, shared by every figure whose grid draws on them
//! (figures 4, 5, 6 and 8 share the L = 128 fracture runs), and `pool/NAME/L.._p.._T..` the
//! modulus points; `FIGURE/partK/` is one sweep of the figure (plan.json, results.csv,
//! summary.csv, its `runs` a link into the pool); `FIGURE/figures/` the panels, `FIGURE/tables/`
//! the CSVs and `FIGURE/reproduce.json` the grid, the scale and the commands.

use super::{Figure, Part};
use crate::scene::Scheme;
use crate::study::Solver;
use std::io;
use std::path::{Path, PathBuf};

/// The output folder of `springnet reproduce` and the engine whose pool it uses.
#[derive(Clone, Debug, PartialEq)]
pub struct Layout {
    /// The output folder (runs/paper by default).
    pub out: PathBuf,
    /// The solver of the runs and modulus points (each solver has pools of its own).
    pub solver: Solver,
    /// LAMMPS's K of the spring when it is not mu / 2 (`--bond-coeff`): its figures and pools
    /// have folders of their own, named with `_K` and the value.
    pub bond_coeff: Option<f64>,
}

impl Layout {
    /// The folder of one figure: its parts, panels, tables and reproduce.json.
    pub fn figure_dir(&self, figure: Figure) -> PathBuf {
        self.out
            .join(format!("{}{}", figure.name(), self.spring_suffix()))
    }

    /// "" for K = mu / 2, else "_K" and the value ("_K1000").
    fn spring_suffix(&self) -> String {
        self.bond_coeff.map_or(String::new(), |k| format!("_K{k}"))
    }

    /// Part `k` (0-based) of the figure in `fig_dir`: `partK`, K from 1.
    pub fn part_dir(fig_dir: &Path, k: usize) -> PathBuf {
        fig_dir.join(format!("part{}", k + 1))
    }

    /// The pool of a part's runs on `scheme`.
    pub fn pool_dir(&self, part: &Part, scheme: Scheme) -> PathBuf {
        let engine = match self.solver {
            Solver::Native => "native",
            Solver::Lammps => "lammps",
        };
        self.out.join("pool").join(format!(
            "{}{}",
            part.pool(scheme.spec().name, engine),
            self.spring_suffix()
        ))
    }

    /// The folder of one point (L, p, T*) of a modulus part, in its pool.
    pub fn modulus_point_dir(
        &self,
        part: &Part,
        scheme: Scheme,
        size: usize,
        p: f64,
        tstar: f64,
    ) -> PathBuf {
        self.pool_dir(part, scheme)
            .join(format!("L{size}_p{p}_T{tstar:e}"))
    }

    /// The finished points of a modulus part's grid (the pool may hold other sizes and p of
    /// earlier, scaled-down invocations; they are not this figure's).
    pub fn finished_modulus_points(&self, part: &Part, scheme: Scheme) -> Vec<PathBuf> {
        let mut dirs = Vec::new();
        for &size in &part.sizes {
            for &p in &part.p {
                for &t in &part.tstar {
                    dirs.push(self.modulus_point_dir(part, scheme, size, p, t));
                }
            }
        }
        dirs.retain(|d| d.join("modulus.json").exists());
        dirs
    }

    /// The part's folder, with its `runs` a link into the pool. A link into another pool (the
    /// part ran on another scheme or engine before, say before its T* entered the fast path's
    /// validated range) is pointed at this one; the other pool's runs stay where they are.
    pub fn link_pool(&self, part: &Part, scheme: Scheme, dir: &Path) -> io::Result<()> {
        let runs = std::path::absolute(self.pool_dir(part, scheme).join("runs"))?;
        let at = |path: &Path| {
            let path = path.display().to_string();
            move |e: io::Error| io::Error::new(e.kind(), format!("{path}: {e}"))
        };
        std::fs::create_dir_all(&runs).map_err(at(&runs))?;
        std::fs::create_dir_all(dir).map_err(at(dir))?;
        let link = dir.join("runs");
        match std::fs::read_link(&link) {
            Ok(target) if target == runs => return Ok(()),
            Ok(_) => std::fs::remove_file(&link).map_err(at(&link))?,
            Err(_) if std::fs::symlink_metadata(&link).is_ok() => {
                return Err(io::Error::other(format!(
                    "{} is not a link into the pool",
                    link.display()
                )))
            }
            Err(_) => {}
        }
        std::os::unix::fs::symlink(&runs, &link).map_err(at(&link))
    }
}
