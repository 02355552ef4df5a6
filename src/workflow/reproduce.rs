//! `springnet reproduce FIGURE`: the paper's grid for one figure ([`crate::study::paper`]) at
//! its own scale or scaled down, run here as sweeps and modulus points (resumable: finished runs
//! and points are kept) or written as Slurm arrays, then the figure's panels and tables
//! ([`crate::figures::paper`]) and `FIGURE/reproduce.json`: the grid, the scale, the scheme of
//! each part, the equivalent commands and what the runs cost.

use crate::figures::paper::draw;
use crate::figures::FigureError;
use crate::observe::files::write_atomic;
use crate::scene::{Scheme, FAST_SCHEME_MU};
use crate::study::paper::estimate::{Calibration, EstimateError, Estimator, PartEstimate};
use crate::study::paper::jobs::{part_jobs, PartJobs, Settings};
use crate::study::paper::layout::Layout;
use crate::study::paper::run::{run_cost, run_parts, PaperRunError, PartRun};
use crate::study::paper::{
    quasistatic_references, with_schemes, Figure, PaperError, Part, Protocol, Scale,
};
use crate::study::sweep::slurm::shell_quote;
use crate::study::Solver;
use serde::Serialize;
use std::fmt::Write as _;
use std::io;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// What to reproduce, and how.
#[derive(Clone, Debug, PartialEq)]
pub struct Reproduce {
    /// The figure.
    pub figure: Figure,
    /// Its scale: networks per point, sizes, p (all the paper's when `None`).
    pub scale: Scale,
    /// The scheme wanted (the paper's replaces it where it is not validated).
    pub scheme: Scheme,
    /// Add the quasi-static athermal reference (`--protocol aqs`): an AQS part at T* = 0 for
    /// the fracture parts, which the figure's sigma_p / sigma_p,ath is drawn against as well.
    pub quasistatic: bool,
    /// Jobs, engine, emission.
    pub settings: Settings,
    /// The output folder (pools and figures).
    pub out: PathBuf,
}

/// A figure's plan: its parts at this scale with the scheme of each, and what each runs.
#[derive(Clone, Debug, PartialEq)]
pub struct ReproducePlan {
    /// What was asked.
    pub request: Reproduce,
    /// The parts and the scheme each runs on.
    pub parts: Vec<(Part, Scheme)>,
    /// What was scaled or moved to the paper's scheme ("" for neither).
    pub note: String,
    /// Where the runs live.
    pub layout: Layout,
    /// FIGURE's folder.
    pub fig_dir: PathBuf,
    /// Each part's jobs.
    pub jobs: Vec<PartJobs>,
}

/// A figure that could not be reproduced.
#[derive(Debug, Error)]
pub enum ReproduceError {
    /// The scale asked for does not fit the figure.
    #[error(transparent)]
    Plan(#[from] PaperError),
    /// A part could not be run.
    #[error(transparent)]
    Run(Box<PaperRunError>),
    /// The figure could not be drawn.
    #[error(transparent)]
    Figure(#[from] FigureError),
    /// A folder or reproduce.json cannot be written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// What the system said.
        source: io::Error,
    },
}

impl From<PaperRunError> for ReproduceError {
    fn from(e: PaperRunError) -> Self {
        ReproduceError::Run(Box::new(e))
    }
}

impl ReproduceError {
    /// Whether a run became unstable or LAMMPS failed on a deck (rather than bad input).
    pub fn is_numerical(&self) -> bool {
        matches!(self, ReproduceError::Run(e) if e.is_numerical())
    }

    /// Whether a stop request ended it.
    pub fn is_stop(&self) -> bool {
        matches!(self, ReproduceError::Run(e) if e.is_stop())
    }
}

/// What reproduce.json records.
#[derive(Serialize)]
struct Record<'a> {
    figure: &'a str,
    paper_figure: &'a str,
    scheme: Scheme,
    engine: Solver,
    /// Whether the quasi-static reference was added (`--protocol aqs`).
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    quasistatic_reference: bool,
    scaled: &'a str,
    parts: &'a [PartRecord],
    commands: Vec<String>,
    /// Wall time of this invocation (a resumed or --plot-only call counts only its own part).
    wall_seconds: f64,
    /// What the figure's finished runs cost, whenever they ran: the sum of their summaries'
    /// wall_seconds, each run on one core (fracture and unbreakable parts), and of the modulus
    /// points' network_seconds (0 for points whose report predates that field).
    run_core_seconds: f64,
    /// The finished runs (a modulus point: its percolating networks) that sum counts.
    runs_finished: usize,
    /// What this invocation expected the runs still to do to cost, before it ran them
    /// (`reproduce --dry-run` prints the same); only when it ran the figure here with the
    /// native solver.
    #[serde(skip_serializing_if = "Option::is_none")]
    estimate: Option<EstimateRecord<'a>>,
    cores: usize,
    figures: Vec<String>,
}

/// The estimate made before the runs, next to what they cost.
#[derive(Serialize)]
struct EstimateRecord<'a> {
    /// The whole figure: runs, finished before this invocation, core-seconds to go, runs
    /// counted to their largest strain.
    #[serde(flatten)]
    total: PartEstimate,
    /// Each part's.
    parts: &'a [PartEstimate],
    /// The calibration the core-seconds come from: one core's wall seconds per simulated tau,
    /// and per run besides its steps.
    seconds_per_tau: &'a std::collections::BTreeMap<String, f64>,
    seconds_per_run: &'a std::collections::BTreeMap<String, f64>,
}

/// A part and the scheme that ran it.
#[derive(Serialize)]
struct PartRecord {
    #[serde(flatten)]
    part: Part,
    scheme: Scheme,
}

impl Reproduce {
    /// The figure's parts at this scale, the scheme each runs on, and their jobs.
    pub fn plan(&self) -> Result<ReproducePlan, PaperError> {
        let scale = &self.scale;
        let bad_size = |l: &usize| *l < 4 || !l.is_multiple_of(2);
        if scale.seeds == Some(0) || scale.sizes.iter().flatten().any(bad_size) {
            return Err(PaperError::BadScale);
        }
        if let Some(k) = self
            .settings
            .bond_coeff
            .filter(|k| !(*k > 0.0 && k.is_finite()))
        {
            return Err(PaperError::BadBondCoeff(k));
        }
        // Refused before any calibration or estimate, not when the first run starts.
        let lammps_flags = self.settings.np > 1 || self.settings.lmp.is_some();
        if self.settings.solver == Solver::Native && lammps_flags {
            return Err(PaperError::LammpsFlagsForNative);
        }
        if self.quasistatic && self.figure != Figure::Macro {
            return Err(PaperError::NoQuasistaticReference(format!(
                "figure {}",
                self.figure.name()
            )));
        }
        if self.quasistatic && self.settings.solver == Solver::Lammps {
            return Err(PaperError::QuasistaticInLammps);
        }
        let (mut scaled, scale_note) = scale.apply(&self.figure.parts())?;
        if self.quasistatic {
            scaled.extend(quasistatic_references(&scaled));
        }
        // A K the fast path was not validated at runs the paper's scheme.
        let fast = Scheme::Fast.spec();
        let (parts, scheme_note) = match self.settings.bond_coeff {
            Some(k)
                if self.scheme != Scheme::Paper
                    && !fast.validated_at_force_constant(2.0 * k, FAST_SCHEME_MU) =>
            {
                let (parts, _) = with_schemes(&scaled, Scheme::Paper);
                let validated: Vec<String> = fast
                    .validated_bond_coeffs
                    .iter()
                    .map(|k| k.to_string())
                    .collect();
                let note = format!(
                    "every part on the paper's scheme: the fast path is validated at K = mu / 2 \
                     and {}, not at --bond-coeff {k}",
                    validated.join(", ")
                );
                (parts, note)
            }
            _ => with_schemes(&scaled, self.scheme),
        };
        let note = [scale_note, scheme_note]
            .into_iter()
            .filter(|n| !n.is_empty())
            .collect::<Vec<_>>()
            .join("; ");
        let layout = Layout {
            out: self.out.clone(),
            solver: self.settings.solver,
            bond_coeff: self.settings.bond_coeff,
        };
        let fig_dir = layout.figure_dir(self.figure);
        let jobs = part_jobs(&layout, &fig_dir, &parts);
        Ok(ReproducePlan {
            request: self.clone(),
            parts,
            note,
            layout,
            fig_dir,
            jobs,
        })
    }
}

impl ReproducePlan {
    /// Each part's estimate from the runs already in the pool, by `estimator` (which counts a
    /// run shared with a part it estimated before only once); `None` for LAMMPS runs, which
    /// the calibration does not time.
    pub fn estimate(
        &self,
        estimator: &mut Estimator,
    ) -> Result<Option<Vec<PartEstimate>>, EstimateError> {
        let parts = self
            .jobs
            .iter()
            .map(|jobs| estimator.part(&self.layout, jobs))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(parts.into_iter().collect())
    }

    /// Runs in the figure's grid.
    pub fn total_runs(&self) -> u64 {
        self.parts.iter().map(|(p, _)| p.runs()).sum()
    }

    /// The grid, part by part, with the equivalent `springnet` commands (one a line) and, when
    /// given, each part's estimate and the figure's.
    pub fn describe(&self, estimates: Option<&[PartEstimate]>) -> String {
        let figure = self.request.figure;
        let mut text = format!(
            "reproduce {} (figure {}): {} parts, {} runs{}\n",
            figure.name(),
            figure.number(),
            self.parts.len(),
            self.total_runs(),
            if self.note.is_empty() {
                String::new()
            } else {
                format!("; {}", self.note)
            }
        );
        for (k, ((part, scheme), jobs)) in self.parts.iter().zip(&self.jobs).enumerate() {
            let how = match part.protocol {
                Protocol::Aqs => "quasi-static, no time step".to_string(),
                _ => format!("{} scheme", scheme.spec().name),
            };
            let _ = writeln!(text, "  {} runs ({how}): {}", part.runs(), part.source);
            if let Some(estimate) = estimates.and_then(|e| e.get(k)) {
                let _ = writeln!(text, "    estimate: {}", estimate.describe());
            }
            for command in jobs.commands(&self.request.settings) {
                let quoted: Vec<String> =
                    command.iter().map(|w| shell_quote(Path::new(w))).collect();
                let _ = writeln!(text, "    {}", quoted.join(" "));
            }
        }
        if let Some(estimates) = estimates {
            let _ = writeln!(
                text,
                "  figure {}: {}",
                figure.number(),
                PartEstimate::total(estimates).describe()
            );
        }
        text
    }

    /// Every job's command, as one line each (what reproduce.json records).
    pub fn commands(&self) -> Vec<String> {
        self.jobs
            .iter()
            .flat_map(|jobs| jobs.commands(&self.request.settings))
            .map(|words| words.join(" "))
            .collect()
    }

    /// Runs every part (or writes its Slurm arrays and FIGURE/submit.sh, whose path it returns).
    pub fn run(&self, run: &PartRun) -> Result<Option<PathBuf>, ReproduceError> {
        self.create_fig_dir()?;
        Ok(run_parts(
            self.request.figure,
            &self.layout,
            &self.fig_dir,
            &self.parts,
            &self.jobs,
            run,
        )?)
    }

    fn create_fig_dir(&self) -> Result<(), ReproduceError> {
        std::fs::create_dir_all(&self.fig_dir).map_err(|source| ReproduceError::Io {
            path: self.fig_dir.clone(),
            source,
        })
    }

    /// Draws the figure from the runs there and writes FIGURE/reproduce.json (its wall_seconds:
    /// the time since `started`, when this invocation began; its estimate: `estimate`, the
    /// parts' estimates made before the runs and the calibration they used). Returns the
    /// figures and tables written.
    pub fn draw(
        &self,
        started: std::time::Instant,
        estimate: Option<(&[PartEstimate], &Calibration)>,
    ) -> Result<Vec<PathBuf>, ReproduceError> {
        self.create_fig_dir()?;
        let figure = self.request.figure;
        let figures = draw(figure, &self.layout, &self.fig_dir, &self.parts, &self.note)?;
        let (run_core_seconds, runs_finished) = run_cost(&self.layout, &self.fig_dir, &self.parts)?;
        let record = Record {
            figure: figure.name(),
            paper_figure: figure.number(),
            scheme: self.request.scheme,
            engine: self.request.settings.solver,
            quasistatic_reference: self.request.quasistatic,
            scaled: &self.note,
            parts: &self
                .parts
                .iter()
                .map(|(p, s)| PartRecord {
                    part: p.clone(),
                    scheme: *s,
                })
                .collect::<Vec<_>>(),
            commands: self.commands(),
            wall_seconds: started.elapsed().as_secs_f64(),
            run_core_seconds,
            runs_finished,
            estimate: estimate.map(|(parts, calibration)| EstimateRecord {
                total: PartEstimate::total(parts),
                parts,
                seconds_per_tau: &calibration.seconds_per_tau,
                seconds_per_run: &calibration.seconds_per_run,
            }),
            cores: crate::study::machine::cores(),
            figures: figures.iter().map(|f| f.display().to_string()).collect(),
        };
        let text = serde_json::to_string_pretty(&record).expect("record serialises") + "\n";
        let path = self.fig_dir.join("reproduce.json");
        write_atomic(&path, text.as_bytes())
            .map_err(|source| ReproduceError::Io { path, source })?;
        Ok(figures)
    }
}
