//! Ensembles and verdicts: the statistics of a set and the tests between two ([`stats`]), the
//! comparison of two sets of runs with its verdicts ([`comparison`]), and the text of its report
//! and the reading of run sets ([`report`]). The report's charts are drawn by
//! `figures::comparison`.

pub mod comparison;
pub mod report;
pub mod stats;
