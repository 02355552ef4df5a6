//! A deck run by hand, read back: after `lmp -in in.springnet` (or `mpirun ... lmp`) in the
//! folder that `springnet deck` wrote, its trace.txt, broken-bond dump and log become
//! trace.csv, broken.csv and summary.json, the files `springnet lammps` writes for the same
//! deck, so the run enters `compare`, `analyze` and `plot`.

use super::data::{read_data_file, DataError};
use super::deck::{BONDS_FILE, SCENE_FILE};
use super::output::BondFrames;
use super::run_folder::{write_run_files, LammpsRunError};
use super::runner::{loop_seconds_of_output, version_of_output, LammpsTiming};
use crate::rundir::{run_in_folder, FolderError, Interruption, OnInterrupt, Summary};
use std::io::BufReader;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// The log LAMMPS writes by default in its working folder.
pub const LOG_FILE: &str = "log.lammps";

/// Where the output of a hand-run deck is.
#[derive(Clone, Debug, PartialEq)]
pub struct HandRun {
    /// The deck's folder: in.springnet, network.data, scene.json, trace.txt.
    pub dir: PathBuf,
    /// The broken-bond dump (`-var bondfile PATH`; default bonds.dump).
    pub bonds: PathBuf,
    /// LAMMPS's log or captured screen output (default log.lammps): the version and loop time.
    pub log: PathBuf,
}

impl HandRun {
    /// The deck in `dir` with its default output names.
    pub fn in_folder(dir: &Path) -> HandRun {
        HandRun {
            dir: dir.to_path_buf(),
            bonds: dir.join(BONDS_FILE),
            log: dir.join(LOG_FILE),
        }
    }
}

/// A hand-run deck that cannot be read back.
#[derive(Debug, Error)]
pub enum ImportError {
    /// The deck's scene is missing or unreadable.
    #[error(
        "{}: {message} (import reads decks written by `springnet deck`, which writes the scene \
         beside in.springnet)",
        path.display()
    )]
    Scene {
        /// scene.json.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// Its network cannot be read.
    #[error(transparent)]
    Network(#[from] DataError),
    /// A file of the run is missing or unreadable.
    #[error("{}: {message}", path.display())]
    File {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// The run's output does not fit its deck.
    #[error(transparent)]
    Run(#[from] LammpsRunError),
}

impl Interruption for ImportError {
    fn is_interruption(&self) -> bool {
        false
    }
}

/// Reads the hand-run deck back into its own folder (status.json finished when done).
pub fn import_run(run: &HandRun) -> Result<Summary, FolderError<ImportError>> {
    run_in_folder(
        &run.dir,
        || OnInterrupt {
            reason: "stopped".into(),
            resume: "run the same command again".into(),
            keep_checkpoint: false,
        },
        || read_back(run),
    )
}

fn read_back(run: &HandRun) -> Result<Summary, ImportError> {
    let scene_path = run.dir.join(SCENE_FILE);
    let scene_error = |message: String| ImportError::Scene {
        path: scene_path.clone(),
        message,
    };
    let cfg = super::deck::read_scene(&scene_path).map_err(scene_error)?;
    let network = read_data_file(&run.dir.join(super::deck::DATA_FILE))?.network;
    let file_error = |path: &Path| {
        let path = path.to_path_buf();
        move |e: std::io::Error| ImportError::File {
            path,
            message: e.to_string(),
        }
    };
    let frames = std::fs::File::open(&run.bonds)
        .and_then(|f| BondFrames::read(BufReader::new(f)))
        .map_err(file_error(&run.bonds))?;
    let log = std::fs::read_to_string(&run.log).map_err(file_error(&run.log))?;
    let loop_seconds = loop_seconds_of_output(&log);
    if !log.contains("Loop time of ") {
        return Err(ImportError::File {
            path: run.log.clone(),
            message: "no \"Loop time of\" line: LAMMPS did not finish the deck's runs (see the \
                      log's last lines)"
                .into(),
        });
    }
    let timing = LammpsTiming {
        loop_seconds,
        wall_seconds: loop_seconds,
        version: version_of_output(&log),
    };
    let ran = super::run_folder::LammpsRan::default();
    Ok(write_run_files(
        &cfg, &network, &run.dir, &timing, &frames, &ran,
    )?)
}
