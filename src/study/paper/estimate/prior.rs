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

/// The committed study's quasi-static runs (docs/paper/aqs), each table with the FIRE tolerance
/// and the largest strain its runs had (`--fire-force-tolerance`, `--max-strain`), all at the
/// default strain step.
const PRIOR_QUASISTATIC: [(&str, f64, f64); 5] = [
    (
        include_str!("../../../../docs/paper/aqs/L64_aqs_ftol1e-3/results.csv"),
        1e-3,
        1.0,
    ),
    (
        include_str!("../../../../docs/paper/aqs/L64_aqs_ftol1e-4/results.csv"),
        1e-4,
        1.0,
    ),
    (
        include_str!("../../../../docs/paper/aqs/L128_p0.9_aqs_ftol1e-3/results.csv"),
        1e-3,
        1.0,
    ),
    (
        include_str!(
            "../../../../docs/paper/aqs/L128_p0.65_aqs_ftol1e-3_to0.2_seeds1-10/results.csv"
        ),
        1e-3,
        0.2,
    ),
    (
        include_str!(
            "../../../../docs/paper/aqs/L128_p0.65_aqs_ftol1e-3_to0.2_seeds11-20/results.csv"
        ),
        1e-3,
        0.2,
    ),
];

/// A quasi-static run of the committed study: its point and tolerance, its wall seconds per
/// strain step, and where it failed.
pub(super) struct PriorQuasistatic {
    size: usize,
    p: f64,
    lambda: f64,
    tolerance: f64,
    seconds_per_step: f64,
    /// `None`: it did not fail by its largest strain.
    failure_strain: Option<f64>,
    /// The largest strain its table's runs had.
    largest: f64,
}

/// Every run of the committed study's quasi-static tables.
pub(super) fn prior_quasistatic() -> Vec<PriorQuasistatic> {
    #[derive(Deserialize)]
    struct Row {
        size: usize,
        p: f64,
        lambda: Option<f64>,
        failure_strain: Option<f64>,
        wall_seconds: f64,
    }
    let step = crate::scene::Quasistatic::STRAIN_STEP;
    PRIOR_QUASISTATIC
        .iter()
        .flat_map(|&(table, tolerance, largest)| {
            csv::Reader::from_reader(table.as_bytes())
                .into_deserialize::<Row>()
                .filter_map(Result::ok)
                .filter_map(move |r| {
                    let reached = r.failure_strain.unwrap_or(largest);
                    Some(PriorQuasistatic {
                        size: r.size,
                        p: r.p,
                        lambda: r.lambda?,
                        tolerance,
                        seconds_per_step: r.wall_seconds / (reached / step).max(1.0),
                        failure_strain: r.failure_strain,
                        largest,
                    })
                })
        })
        .collect()
}

/// The wall seconds of one quasi-static run of `cfg`'s point from the committed quasi-static
/// runs at its (p, lambda) and at the tolerance nearest its own (in decades): their mean seconds
/// per strain step at the nearest L, times (L / L')^3, times the steps to their mean failure
/// strain at the nearest L where some failed (at most `cfg`'s largest strain; only runs that
/// went at least as far as `cfg` would count, since one stopped earlier says little of where
/// it would have failed), and whether that strain is a bound (none failed: counted to the
/// largest strain). `None` without such runs.
pub(super) fn prior_quasistatic_seconds(
    cfg: &RunConfig,
    prior: &[PriorQuasistatic],
) -> Option<(f64, bool)> {
    let (lambda, aqs) = (cfg.break_stretch?, cfg.aqs?);
    let decades = |r: &PriorQuasistatic| (r.tolerance / aqs.force_tolerance).log10().abs();
    let here: Vec<&PriorQuasistatic> = prior
        .iter()
        .filter(|r| r.p == cfg.p && r.lambda == lambda)
        .collect();
    let nearest = here.iter().map(|r| decades(r)).min_by(f64::total_cmp)?;
    let here: Vec<&PriorQuasistatic> = here.into_iter().filter(|r| decades(r) == nearest).collect();
    let size_of = |r: &&PriorQuasistatic| r.size;
    let near = here
        .iter()
        .map(size_of)
        .min_by_key(|l| l.abs_diff(cfg.size))?;
    let per_step = mean_at_nearest_size(here.iter(), cfg.size, size_of, |r| r.seconds_per_step)?
        * (cfg.size as f64 / near as f64).powi(3);
    let failed: Vec<&&PriorQuasistatic> = here
        .iter()
        .filter(|r| r.failure_strain.is_some() && r.largest >= cfg.max_strain)
        .collect();
    let strain = mean_at_nearest_size(failed.iter().copied(), cfg.size, size_of, |r| {
        r.failure_strain.unwrap_or(cfg.max_strain)
    });
    let bound = strain.is_none();
    let strain = strain.map_or(cfg.max_strain, |s| s.min(cfg.max_strain));
    Some((per_step * strain / aqs.strain_step, bound))
}

/// Rule 4 for a quasi-static run: the largest seconds per strain step of any committed
/// quasi-static run at the tolerance nearest `cfg`'s, scaled from its L to `cfg`'s by
/// (L / L')^3, times the steps to the largest strain; always a bound.
pub(super) fn slowest_quasistatic(cfg: &RunConfig, prior: &[PriorQuasistatic]) -> (f64, bool) {
    let Some(aqs) = cfg.aqs else {
        return (0.0, true);
    };
    let decades = |r: &PriorQuasistatic| (r.tolerance / aqs.force_tolerance).log10().abs();
    let nearest = prior.iter().map(decades).fold(f64::INFINITY, f64::min);
    let per_step = prior
        .iter()
        .filter(|r| decades(r) == nearest)
        .map(|r| r.seconds_per_step * (cfg.size as f64 / r.size as f64).powi(3))
        .fold(0.0, f64::max);
    (per_step * cfg.max_strain / aqs.strain_step, true)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_quasistatic_prior_prefers_the_nearest_tolerance_and_scales_with_the_size() {
        let prior = prior_quasistatic();
        assert!(prior.iter().any(|r| r.tolerance == 1e-4));
        let scene = |size: usize, tolerance: f64| {
            crate::scene::Scene {
                size: Some(size),
                p: Some(0.65),
                tstar: Some(0.0),
                protocol: Some(crate::scene::ProtocolKind::Aqs),
                fire_force_tolerance: Some(tolerance),
                ..crate::scene::Scene::default_scene()
            }
            .validate()
            .unwrap()
        };
        // At L = 64, the 1e-4 table's own runs: their mean seconds per step times the steps to
        // their mean failure strain.
        let rows: Vec<&PriorQuasistatic> = prior
            .iter()
            .filter(|r| r.size == 64 && r.p == 0.65 && r.tolerance == 1e-4)
            .collect();
        let n = rows.len() as f64;
        let per_step = rows.iter().map(|r| r.seconds_per_step).sum::<f64>() / n;
        let strain = rows.iter().filter_map(|r| r.failure_strain).sum::<f64>() / n;
        let (seconds, bound) = prior_quasistatic_seconds(&scene(64, 1e-4), &prior).unwrap();
        assert!(!bound);
        assert!((seconds - per_step * strain / 1e-3).abs() < 1e-9 * seconds);
        // Twice the size: eight times the seconds per step.
        let (at_128, _) = prior_quasistatic_seconds(&scene(128, 1e-4), &prior).unwrap();
        assert!((at_128 / seconds - 8.0).abs() < 1e-9, "{at_128} {seconds}");
        // The 1e-3 runs cost less per step than the 1e-4 ones at p = 0.65.
        let (looser, _) = prior_quasistatic_seconds(&scene(64, 1e-3), &prior).unwrap();
        assert_ne!(looser, seconds);
        // No committed run at this p: no prior; the slowest run's steps to the largest strain,
        // more than either p's own estimate.
        let mut other = scene(64, 1e-4);
        other.p = 0.7;
        assert!(prior_quasistatic_seconds(&other, &prior).is_none());
        let (slowest, bound) = slowest_quasistatic(&other, &prior);
        assert!(bound && slowest > seconds, "{slowest} {seconds}");
    }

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
