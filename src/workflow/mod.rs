//! What each command does, end to end, as one library call: the studies run and their figures
//! and reports written. The command line (and any other front end) parses its input into these
//! requests, calls them and prints what they return:
//! - [`run`]: one native simulation into a run folder;
//! - [`deck`]: a scene's LAMMPS deck, and LAMMPS run on it;
//! - [`modulus`]: the linear protocol's point, checked;
//! - [`compare`]: two sets of run folders and their report;
//! - [`crosscheck`]: the same networks natively and in LAMMPS, compared;
//! - [`accuracy`]: the speed-accuracy studies and their charts;
//! - [`reproduce`]: one figure of the paper, its runs and its panels;
//! - [`front_end`]: what every front end shows alike (progress bars, error messages).

pub mod accuracy;
pub mod compare;
pub mod crosscheck;
pub mod deck;
pub mod front_end;
pub mod modulus;
pub mod reproduce;
pub mod run;
