//! What each command does, end to end, as one library call: the studies run and their figures
//! and reports written. The command line (and any other front end) parses its input into these
//! requests, calls them and prints what they return: [`compare`] (two sets of run folders and
//! their report), [`crosscheck`] (the same networks natively and in LAMMPS, compared),
//! [`accuracy`] (the speed-accuracy studies and their charts), [`reproduce`] (one figure of the
//! paper: its runs and its panels).

pub mod accuracy;
pub mod compare;
pub mod crosscheck;
pub mod reproduce;
