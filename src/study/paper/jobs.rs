//! What each part of a reproduced figure runs: one sweep (fracture and unbreakable parts) or
//! one modulus point per (L, p, T*) (modulus parts), each as the library call that runs it here
//! ([`super::run`]) and as the `springnet` command that does the same (for `--dry-run`,
//! reproduce.json and the Slurm arrays).

use super::layout::Layout;
use super::{Part, Protocol};
use crate::protocol::modulus::{ModulusProtocol, ModulusTimes};
use crate::scene::{ProtocolKind, RunConfig, Scene, SceneError, Scheme};
use crate::study::modulus_point::is_measured;
use crate::study::sweep::Grid;
use crate::study::Solver;
use std::path::{Path, PathBuf};

/// How every part of a figure is run.
#[derive(Clone, Debug, PartialEq)]
pub struct Settings {
    /// Runs (sweeps) or networks (modulus points) at once; `None`: as many as there are cores.
    pub jobs: Option<usize>,
    /// The solver of the runs and of the modulus points.
    pub solver: Solver,
    /// MPI ranks of each LAMMPS run.
    pub np: usize,
    /// The LAMMPS executable (`None`: lmp on the PATH).
    pub lmp: Option<PathBuf>,
    /// Write Slurm arrays instead of running.
    pub emit: bool,
    /// LAMMPS's K of the scene's spring (`--bond-coeff`); `None`: mu / 2.
    pub bond_coeff: Option<f64>,
}

/// One sweep of a part, into its part folder.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepJob {
    /// The part.
    pub part: Part,
    /// The scheme it runs on.
    pub scheme: Scheme,
    /// LAMMPS's K of its spring; `None`: mu / 2.
    pub bond_coeff: Option<f64>,
    /// Its folder (FIGURE/partK).
    pub out: PathBuf,
}

/// One modulus point of a part, into its folder in the pool.
#[derive(Clone, Debug, PartialEq)]
pub struct ModulusJob {
    /// The part.
    pub part: Part,
    /// The scheme it runs on.
    pub scheme: Scheme,
    /// LAMMPS's K of its spring; `None`: mu / 2.
    pub bond_coeff: Option<f64>,
    /// Its lattice size, bond probability and reduced temperature.
    pub size: usize,
    pub p: f64,
    pub tstar: f64,
    /// Its folder (pool/NAME/L.._p.._T..).
    pub out: PathBuf,
}

/// What one part runs.
#[derive(Clone, Debug, PartialEq)]
pub enum PartJobs {
    /// A fracture, unbreakable or quasi-static part: one sweep.
    Sweep(SweepJob),
    /// A modulus part: its points, in (L, p, T*) order.
    Modulus(Vec<ModulusJob>),
}

/// The jobs of every part of the figure in `fig_dir`, in part order.
pub fn part_jobs(layout: &Layout, fig_dir: &Path, parts: &[(Part, Scheme)]) -> Vec<PartJobs> {
    parts
        .iter()
        .enumerate()
        .map(|(k, (part, scheme))| match part.protocol {
            Protocol::Modulus => {
                let mut points = Vec::new();
                for &size in &part.sizes {
                    for &p in &part.p {
                        for &tstar in &part.tstar {
                            points.push(ModulusJob {
                                part: part.clone(),
                                scheme: *scheme,
                                bond_coeff: layout.bond_coeff,
                                size,
                                p,
                                tstar,
                                out: layout.modulus_point_dir(part, *scheme, size, p, tstar),
                            });
                        }
                    }
                }
                PartJobs::Modulus(points)
            }
            Protocol::Fracture | Protocol::Unbreakable | Protocol::Aqs => {
                PartJobs::Sweep(SweepJob {
                    part: part.clone(),
                    scheme: *scheme,
                    bond_coeff: layout.bond_coeff,
                    out: Layout::part_dir(fig_dir, k),
                })
            }
        })
        .collect()
}

impl PartJobs {
    /// The `springnet` command of each of its jobs (one for a sweep, one per modulus point).
    pub fn commands(&self, settings: &Settings) -> Vec<Vec<String>> {
        match self {
            PartJobs::Sweep(job) => vec![job.command(settings)],
            PartJobs::Modulus(points) => points.iter().map(|p| p.command(settings)).collect(),
        }
    }
}

fn words(list: &[&str]) -> Vec<String> {
    list.iter().map(|w| w.to_string()).collect()
}

fn joined<T: ToString>(v: &[T]) -> String {
    v.iter()
        .map(|x| x.to_string())
        .collect::<Vec<_>>()
        .join(",")
}

/// The flags every job of a part shares: the seed, the driving, the scheme, the jobs, the
/// engine.
fn common_flags(part: &Part, scheme: Scheme, settings: &Settings) -> Vec<String> {
    let mut c = words(&["--seed", "1", "--erate"]);
    c.push(part.strain_rate.to_string());
    c.push("--damp".into());
    c.push(part.damp.to_string());
    c.extend(words(&["--scheme", scheme.spec().name, "--quiet"]));
    if let Some(k) = settings.bond_coeff {
        c.extend(["--bond-coeff".into(), k.to_string()]);
    }
    if let Some(j) = settings.jobs {
        c.extend(["--jobs".into(), j.to_string()]);
    }
    if settings.solver == Solver::Lammps {
        c.extend(words(&["--engine", "lammps", "--np"]));
        c.push(settings.np.to_string());
        if let Some(lmp) = &settings.lmp {
            c.extend(["--lmp".into(), lmp.display().to_string()]);
        }
    }
    c
}

/// The scene flags of a part's jobs as a scene: the figure's network seed, strain rate,
/// damping, scheme and spring.
fn part_scene(part: &Part, scheme: Scheme, bond_coeff: Option<f64>) -> Scene {
    Scene {
        seed: Some(1),
        erate: Some(part.strain_rate),
        damp: Some(part.damp),
        scheme: Some(scheme),
        bond_coeff,
        ..Default::default()
    }
}

impl SweepJob {
    /// `springnet sweep ...` with the flags that make this sweep.
    pub fn command(&self, settings: &Settings) -> Vec<String> {
        let part = &self.part;
        let tstars: Vec<String> = part.tstar.iter().map(|t| format!("{t:e}")).collect();
        let mut c = words(&["sweep"]);
        if part.protocol == Protocol::Aqs {
            c.extend(words(&["--protocol", "aqs"]));
        }
        c.push("--sizes".into());
        c.push(joined(&part.sizes));
        c.push("--p-values".into());
        c.push(joined(&part.p));
        c.push("--tstars".into());
        c.push(tstars.join(","));
        match part.lambda {
            Some(l) => c.extend(["--lambdas".into(), l.to_string()]),
            None => c.extend(words(&["--unbreakable", "--max-strain", "1.0"])),
        }
        c.extend(["--seeds".into(), part.seeds.to_string()]);
        c.extend(common_flags(part, self.scheme, settings));
        if settings.emit {
            c.extend(words(&["--emit", "slurm"]));
        }
        c.extend(["--out".into(), self.out.display().to_string()]);
        c
    }

    /// The base scene of its plan, as `springnet sweep` makes it from those flags.
    pub fn scene(&self) -> Scene {
        let mut scene = part_scene(&self.part, self.scheme, self.bond_coeff);
        if self.part.lambda.is_none() {
            scene.unbreakable = Some(true);
            scene.max_strain = Some(1.0);
        }
        if self.part.protocol == Protocol::Aqs {
            scene.protocol = Some(ProtocolKind::Aqs);
            scene.tstar = Some(0.0);
        }
        scene
    }

    /// Its grid around the validated base scene `base`.
    pub fn grid(&self, base: &crate::scene::RunConfig) -> Grid {
        let part = &self.part;
        Grid {
            sizes: part.sizes.clone(),
            p: part.p.clone(),
            tstar: part.tstar.clone(),
            lambda: match part.lambda {
                Some(l) => vec![Some(l)],
                None => vec![base.break_stretch],
            },
            seeds: part.seeds,
            first_seed: base.seed,
        }
    }
}

impl ModulusJob {
    /// `springnet modulus ...` with the flags that measure this point.
    pub fn command(&self, settings: &Settings) -> Vec<String> {
        let mut c = words(&["modulus", "--size"]);
        c.push(self.size.to_string());
        c.push("--p".into());
        c.push(self.p.to_string());
        c.push("--tstar".into());
        c.push(format!("{:e}", self.tstar));
        c.push("--seeds".into());
        c.push(self.part.seeds.to_string());
        c.extend(words(&[
            "--equilibrate",
            "100",
            "--average",
            "1900",
            "--strain",
            "0.015",
            "--reuse",
        ]));
        c.extend(common_flags(&self.part, self.scheme, settings));
        c.extend(["--out".into(), self.out.display().to_string()]);
        c
    }

    /// The scene of its first network, as `springnet modulus` makes it from those flags.
    pub fn scene(&self) -> Scene {
        Scene {
            size: Some(self.size),
            p: Some(self.p),
            tstar: Some(self.tstar),
            equilibrate: Some(100.0),
            unbreakable: Some(true),
            ..part_scene(&self.part, self.scheme, self.bond_coeff)
        }
    }

    /// The protocol's times: the paper's ([`ModulusTimes::PAPER`]).
    pub fn times(&self) -> ModulusTimes {
        ModulusTimes::PAPER
    }

    /// Its first network's validated scene and the protocol in steps, as the point runs them.
    pub fn base_and_protocol(&self) -> Result<(RunConfig, ModulusProtocol), SceneError> {
        let mut base = Scene::default_scene().overlay(&self.scene()).validate()?;
        base.check_timestep()?;
        let protocol = self.times().protocol(base.dt);
        base.equilibrate_steps = protocol.equilibrate_steps;
        Ok((base, protocol))
    }

    /// Whether its folder already holds this measurement by `solver`: what a run keeps
    /// ([`is_measured`]).
    pub fn is_measured(&self, solver: Solver) -> Result<bool, SceneError> {
        let (base, protocol) = self.base_and_protocol()?;
        Ok(is_measured(
            &self.out,
            &base,
            &protocol,
            solver,
            self.part.seeds,
        ))
    }
}
