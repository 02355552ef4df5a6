//! LAMMPS: data files (read and write), input decks from templates, running `lmp`, and turning
//! its output into the run-folder files the native solver writes.

pub mod data;
pub mod deck;
pub mod import;
pub mod modulus_deck;
pub mod modulus_output;
pub mod output;
pub mod run_folder;
pub mod runner;
