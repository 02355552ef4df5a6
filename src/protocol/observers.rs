//! The observers a run can carry in front of its sink ([`super::tap::Tap`]): the descriptor
//! sampler (kurtosis and non-affinity every 1 % of strain, for a sweep's descriptors.csv) and the
//! dump writer (LAMMPS dump frames for OVITO or VMD).

use super::phase::Phase;
use super::sink::{RunSink, Snapshot};
use super::tap::{SnapshotObserver, Tap};
use crate::observe::descriptors::StrainSeries;
use crate::observe::dump::{
    write_bond_frame, write_frame, ImageFlags, BONDS_DUMP_FILE, DUMP_FILE, EQUILIBRATE_DUMP_FILE,
};
use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::Path;

/// Samples [`StrainSeries`] from a run's snapshots (every `rest_every` steps of the
/// equilibration, every `deform_every` steps of the deformation); put it in front of a sink with
/// [`Tap`].
pub struct DescriptorSampler {
    rest_every: u64,
    deform_every: u64,
    /// What was sampled.
    pub series: StrainSeries,
}

/// A run sink that also samples the descriptors.
pub type DescriptorSink<'a> = Tap<'a, DescriptorSampler>;

impl DescriptorSampler {
    /// A sampler with an empty series.
    pub fn new(rest_every: u64, deform_every: u64) -> Self {
        DescriptorSampler {
            rest_every: rest_every.max(1),
            deform_every: deform_every.max(1),
            series: StrainSeries::new(),
        }
    }
}

impl SnapshotObserver for DescriptorSampler {
    fn wants(&self, phase: Phase, step: u64) -> bool {
        match phase {
            Phase::Equilibrate => step.is_multiple_of(self.rest_every),
            Phase::Deform => step.is_multiple_of(self.deform_every),
        }
    }
    fn observe(&mut self, s: &Snapshot) -> io::Result<()> {
        match s.phase {
            Phase::Equilibrate => self.series.rest_frame(s.cell, s.x, s.y),
            Phase::Deform => self
                .series
                .deformed_frame(s.step, s.strain, s.cell, s.x, s.y, s.bonds),
        }
        Ok(())
    }
}

/// Writes a dump frame every `every` steps of each run (snapshots come on trace-row steps, so
/// `every` should be a multiple of `thermo`); put it in front of a sink with [`Tap`].
pub struct DumpWriter {
    every: u64,
    deform: BufWriter<File>,
    /// None when the run has no equilibration (no empty file is left behind).
    equilibrate: Option<BufWriter<File>>,
    /// The intact bonds of each deformation frame, and the length their extension is measured
    /// from, by bond kind (the rupture length, or r0 when unbreakable); None without
    /// `--dump-bonds`.
    bonds: Option<(BufWriter<File>, Vec<f64>)>,
    /// Image flags over every frame written, both runs.
    images: ImageFlags,
}

/// What a run's dumps hold.
#[derive(Clone, Debug, PartialEq)]
pub struct DumpOptions {
    /// Steps between frames.
    pub every: u64,
    /// Whether the run equilibrates (then dump.equilibrate.lammpstrj is written too).
    pub equilibrates: bool,
    /// With the intact bonds of each deformation frame (dump.bonds.lammpstrj): the length their
    /// extension is measured from, by bond kind ([`crate::forces::BondList::kind`]).
    pub bonds_from: Option<Vec<f64>>,
}

/// A run sink that also writes dumps.
pub type DumpSink<'a> = Tap<'a, DumpWriter>;

impl DumpWriter {
    /// Creates the dump files in `dir`: the deformation's, and the equilibration's if the run
    /// `equilibrates`.
    pub fn create(dir: &Path, options: DumpOptions) -> io::Result<Self> {
        let DumpOptions {
            every,
            equilibrates,
            bonds_from,
        } = options;
        let bonds = match bonds_from {
            Some(reference) => Some((
                BufWriter::new(File::create(dir.join(BONDS_DUMP_FILE))?),
                reference,
            )),
            None => None,
        };
        let equilibrate = if equilibrates {
            Some(BufWriter::new(File::create(
                dir.join(EQUILIBRATE_DUMP_FILE),
            )?))
        } else {
            None
        };
        Ok(DumpWriter {
            every: every.max(1),
            deform: BufWriter::new(File::create(dir.join(DUMP_FILE))?),
            equilibrate,
            bonds,
            images: ImageFlags::default(),
        })
    }

    /// Flushes the files.
    pub fn finish(&mut self) -> io::Result<()> {
        self.deform.flush()?;
        if let Some((file, _)) = self.bonds.as_mut() {
            file.flush()?;
        }
        self.equilibrate.as_mut().map_or(Ok(()), |f| f.flush())
    }
}

impl SnapshotObserver for DumpWriter {
    fn wants(&self, phase: Phase, step: u64) -> bool {
        step.is_multiple_of(self.every) && (phase == Phase::Deform || self.equilibrate.is_some())
    }
    fn observe(&mut self, s: &Snapshot) -> io::Result<()> {
        let out = match s.phase {
            Phase::Deform => &mut self.deform,
            Phase::Equilibrate => match self.equilibrate.as_mut() {
                Some(file) => file,
                None => return Ok(()),
            },
        };
        self.images.update(s.cell, s.x, s.y);
        write_frame(out, s.step, s.cell, s.tags, s.x, s.y, &self.images)?;
        out.flush()?;
        if let (Phase::Deform, Some((file, reference))) = (s.phase, self.bonds.as_mut()) {
            write_bond_frame(file, s.step, s.cell, s.tags, s.x, s.y, s.bonds, reference)?;
            file.flush()?;
        }
        Ok(())
    }
}

/// Runs `run` with a [`DumpWriter`] in front of `sink`, writing into `dir` as `options` say.
pub fn with_dump<T, E: From<io::Error>>(
    dir: &Path,
    options: DumpOptions,
    sink: &mut dyn RunSink,
    run: impl FnOnce(&mut dyn RunSink) -> Result<T, E>,
) -> Result<T, E> {
    let mut tap = Tap::new(sink, DumpWriter::create(dir, options)?);
    let result = run(&mut tap);
    tap.observer.finish()?;
    result
}
