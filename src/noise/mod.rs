//! Sources of the uniform random numbers in the Langevin force.
//!
//! Each source yields, per node and per thermostat call, the two numbers `U - 0.5` (x and y) with
//! U uniform in (0, 1). `fix langevin` multiplies them by gamma2 = sqrt(24 m kT / (damp dt)), so
//! the force variance 2 m gamma kT / dt is the same whichever source is used.
//! - [`RanMarsNoise`]: LAMMPS's own generator and draw order (three draws per atom, z included),
//!   for trajectory-level agreement with serial LAMMPS.
//! - [`CounterNoise`]: a counter-based hash of (seed, call, node), two draws per node; fast,
//!   vectorisable and independent of how nodes are split between threads.
//!
//! The Gaussian integrators (GJF, BAOAB, Brownian) ask for standard normal pairs instead:
//! RanMars's polar method in LAMMPS's order (three per atom, z included), or Box-Muller on the
//! counter's word ([`normal`]), vectorised.

mod counter;
pub mod normal;
mod ranmars;

pub use counter::CounterNoise;
pub use ranmars::{RanMars, RanMarsError};

/// A stream of centred uniforms for the thermostat.
pub trait Noise: Send {
    /// Marks the start of a thermostat call (one per step, one per run setup).
    fn begin_call(&mut self);
    /// The pair (Ux - 0.5, Uy - 0.5) for `node`; nodes are asked for in increasing order.
    fn centred_pair(&mut self, node: usize) -> (f64, f64);
    /// Two standard normal numbers (x, y) for `node`; nodes are asked for in increasing order.
    fn normal_pair(&mut self, node: usize) -> (f64, f64);
    /// [`Noise::normal_pair`] and the z normal the generator draws beside them (LAMMPS's), or 0.
    fn normal_triple(&mut self, node: usize) -> (f64, f64, f64) {
        let (x, y) = self.normal_pair(node);
        (x, y, 0.0)
    }
    /// A serialisable description of the generator state, for checkpoints.
    fn state(&self) -> NoiseState;
    /// The counter-based generator, whose numbers any thread can compute in any order.
    fn as_counter(&self) -> Option<&CounterNoise> {
        None
    }
}

/// Snapshot of a noise generator.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum NoiseState {
    /// Counter-based noise: its seed and the number of calls so far.
    Counter { seed: u64, calls: u64 },
    /// RanMars: the full state.
    RanMars {
        u: Vec<f64>,
        i97: usize,
        j97: usize,
        c: f64,
        cd: f64,
        cm: f64,
        /// The kept second normal of a polar-method pair (absent in older checkpoints).
        #[serde(default)]
        saved: Option<f64>,
    },
}

/// LAMMPS's generator in `fix langevin`'s draw order.
pub struct RanMarsNoise(pub RanMars);

impl Noise for RanMarsNoise {
    fn begin_call(&mut self) {}

    #[inline]
    fn centred_pair(&mut self, _node: usize) -> (f64, f64) {
        let ux = self.0.uniform() - 0.5;
        let uy = self.0.uniform() - 0.5;
        // fix langevin draws a z component too, even in 2D; enforce2d then zeroes its force.
        self.0.uniform();
        (ux, uy)
    }

    #[inline]
    fn normal_pair(&mut self, node: usize) -> (f64, f64) {
        let (zx, zy, _) = self.normal_triple(node);
        (zx, zy)
    }

    #[inline]
    fn normal_triple(&mut self, _node: usize) -> (f64, f64, f64) {
        // `fix langevin ... gjf` draws x, y and z normals per atom; the pairs of the polar
        // method straddle atoms.
        let zx = self.0.gaussian();
        let zy = self.0.gaussian();
        (zx, zy, self.0.gaussian())
    }

    fn state(&self) -> NoiseState {
        self.0.state()
    }
}

/// No noise at all (T* = 0): draws nothing, so the thermostat reduces to friction.
#[derive(Clone, Copy, Debug, Default)]
pub struct Silent;

impl Noise for Silent {
    fn begin_call(&mut self) {}

    #[inline(always)]
    fn centred_pair(&mut self, _node: usize) -> (f64, f64) {
        (0.0, 0.0)
    }

    #[inline(always)]
    fn normal_pair(&mut self, _node: usize) -> (f64, f64) {
        (0.0, 0.0)
    }

    fn state(&self) -> NoiseState {
        NoiseState::Counter { seed: 0, calls: 0 }
    }
}

/// Whether a noise source is [`Silent`], known at compile time.
pub trait IsSilent {
    /// True for [`Silent`].
    const SILENT: bool;
}
impl IsSilent for Silent {
    const SILENT: bool = true;
}
impl IsSilent for CounterNoise {
    const SILENT: bool = false;
}
impl IsSilent for RanMarsNoise {
    const SILENT: bool = false;
}
