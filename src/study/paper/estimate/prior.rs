//! The committed study's fracture runs (docs/paper/: figures 4, 7 (all four pairs), 8 and S4 at
//! reduced counts, L = 8 ... 256), embedded: where they failed, the prior of a run's length that
//! the pool has no finished run of.

use super::super::Part;
use super::mean_at_nearest_size;
use crate::scene::RunConfig;
use serde::Deserialize;

/// A fracture run of the committed study: its point and driving, and where it failed.
pub(super) struct PriorRun {
    size: usize,
    p: f64,
    tstar: f64,
    lambda: f64,
    strain_rate: f64,
    damp: f64,
    /// `None`: it never failed (it ran to its largest strain).
    failure_strain: Option<f64>,
}

/// The committed study's fracture tables at the paper's rate and friction.
const PRIOR_AT_PAPER_DRIVING: [&str; 8] = [
    include_str!("../../../../docs/paper/macro/tables/part1_results.csv"),
    include_str!("../../../../docs/paper/heterogeneity/tables/part1_results.csv"),
    include_str!("../../../../docs/paper/size/tables/part1_results.csv"),
    include_str!("../../../../docs/paper/size/tables/part2_results.csv"),
    include_str!("../../../../docs/paper/size/tables/part3_results.csv"),
    include_str!("../../../../docs/paper/size/tables/part4_results.csv"),
    include_str!("../../../../docs/paper/size_other_pairs/tables/part1_results.csv"),
    include_str!("../../../../docs/paper/size_other_pairs/tables/part2_results.csv"),
];

/// Figure S4's tables, one per part of [`super::super::Figure::Driving`] in its order (each its own
/// strain rate or friction).
const PRIOR_DRIVING: [&str; 9] = [
    include_str!("../../../../docs/paper/driving/tables/part1_results.csv"),
    include_str!("../../../../docs/paper/driving/tables/part2_results.csv"),
    include_str!("../../../../docs/paper/driving/tables/part3_results.csv"),
    include_str!("../../../../docs/paper/driving/tables/part4_results.csv"),
    include_str!("../../../../docs/paper/driving/tables/part5_results.csv"),
    include_str!("../../../../docs/paper/driving/tables/part6_results.csv"),
    include_str!("../../../../docs/paper/driving/tables/part7_results.csv"),
    include_str!("../../../../docs/paper/driving/tables/part8_results.csv"),
    include_str!("../../../../docs/paper/driving/tables/part9_results.csv"),
];

/// The rows of one results table (a sweep's results.csv) driven at `strain_rate` and `damp`.
fn prior_rows(table: &str, strain_rate: f64, damp: f64) -> Vec<PriorRun> {
    #[derive(Deserialize)]
    struct Row {
        size: usize,
        p: f64,
        tstar: f64,
        lambda: Option<f64>,
        failure_strain: Option<f64>,
    }
    csv::Reader::from_reader(table.as_bytes())
        .deserialize::<Row>()
        .filter_map(Result::ok)
        .filter_map(|r| {
            Some(PriorRun {
                size: r.size,
                p: r.p,
                tstar: r.tstar,
                lambda: r.lambda?,
                strain_rate,
                damp,
                failure_strain: r.failure_strain,
            })
        })
        .collect()
}

/// Every run of the committed study's fracture tables.
pub(super) fn prior() -> Vec<PriorRun> {
    let paper = PRIOR_AT_PAPER_DRIVING
        .iter()
        .flat_map(|t| prior_rows(t, super::super::RATE, super::super::DAMP));
    let driving = super::super::Figure::Driving
        .parts()
        .into_iter()
        .zip(PRIOR_DRIVING)
        .flat_map(|(part, t)| prior_rows(t, part.strain_rate, part.damp));
    paper.chain(driving).collect()
}

/// Rule 3: the simulated time of a run of `cfg`'s point from the committed study's runs at the
/// same (p, T*, lambda, driving), nearest L first.
pub(super) fn prior_tau(part: &Part, cfg: &RunConfig, prior: &[PriorRun]) -> Option<f64> {
    let lambda = cfg.break_stretch?;
    let same = |r: &&PriorRun| {
        r.p == cfg.p
            && r.tstar == cfg.tstar
            && r.lambda == lambda
            && r.strain_rate == part.strain_rate
            && r.damp == part.damp
    };
    let equilibration = cfg.equilibrate_steps as f64 * cfg.dt;
    let deformation = cfg.deform_steps as f64 * cfg.dt;
    mean_at_nearest_size(
        prior.iter().filter(same),
        cfg.size,
        |r| r.size,
        |r| {
            let strain = r
                .failure_strain
                .map_or(cfg.max_strain, |s| s.min(cfg.max_strain));
            equilibration + (strain / cfg.strain_rate).min(deformation)
        },
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_embedded_tables_are_read_and_each_driving_table_is_its_parts_grid() {
        for table in PRIOR_AT_PAPER_DRIVING {
            assert!(!prior_rows(table, 0.001, 0.1).is_empty());
        }
        let driving = super::super::super::Figure::Driving.parts();
        for (part, table) in driving.iter().zip(PRIOR_DRIVING) {
            let rows = prior_rows(table, part.strain_rate, part.damp);
            assert!(!rows.is_empty());
            assert!(rows
                .iter()
                .all(|r| part.p.contains(&r.p) && part.tstar.contains(&r.tstar)));
        }
    }
}
