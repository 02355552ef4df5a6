//! Reports of a comparison of two sets of runs: the table (text and Markdown), `comparison.csv`
//! (one row per quantity or bin, pandas-friendly), `report.md` with the charts, and the loading
//! of run sets ([`compare_sets`]) that `springnet compare` and `springnet crosscheck` share.

pub mod sets;

pub use sets::{compare_sets, load_set, CompareError, LoadedSet};

use crate::compare::comparison::{Comparison, Design, QuantityRow};
use serde::Serialize;
use std::fmt::Write as _;
use std::path::PathBuf;

/// `x` with about four significant digits.
pub fn sig(x: f64) -> String {
    if !x.is_finite() {
        return format!("{x}");
    }
    if x == 0.0 {
        return "0".into();
    }
    let magnitude = x.abs().log10().floor() as i32;
    if !(-4..6).contains(&magnitude) {
        return format!("{x:.3e}");
    }
    format!("{x:.*}", (3 - magnitude).max(0) as usize)
}

/// p-values keep their size when tiny.
fn p(x: f64) -> String {
    if x > 0.0 && x < 1e-4 {
        format!("{x:.1e}")
    } else {
        format!("{x:.4}")
    }
}

/// The quantity's name with its strain bin.
pub fn quantity_label(row: &QuantityRow) -> String {
    match row.bin {
        Some((low, high)) => format!("{} [{low:.3}, {high:.3})", row.quantity),
        None => row.quantity.clone(),
    }
}

/// Cells of the table: quantity, A mean ± SEM, B mean ± SEM, difference, test, p (Holm), verdict.
pub fn table_cells(cmp: &Comparison) -> Vec<[String; 7]> {
    cmp.rows
        .iter()
        .map(|r| {
            let difference = if r.outcome.difference.is_finite() {
                sig(r.outcome.difference)
            } else {
                format!("D = {}", sig(r.outcome.statistic))
            };
            [
                quantity_label(r),
                format!("{} ± {}", sig(r.a.mean), sig(r.a.sem)),
                format!("{} ± {}", sig(r.b.mean), sig(r.b.sem)),
                difference,
                r.outcome.test.label().to_string(),
                format!("{} ({})", p(r.outcome.p_value), p(r.p_adjusted)),
                r.verdict.label().to_string(),
            ]
        })
        .collect()
}

const HEADER: [&str; 7] = [
    "quantity",
    "A mean ± SEM",
    "B mean ± SEM",
    "B - A",
    "test",
    "p (Holm)",
    "verdict",
];

/// One paragraph: design, sizes, verdict, and what differs.
pub fn verdict_text(cmp: &Comparison) -> String {
    let design = match cmp.design {
        Design::Paired => "paired by network seed",
        Design::Unpaired => "unpaired (the sets do not hold the same network seeds)",
    };
    let mut text = format!(
        "{} runs in A, {} in B, {design}; {} tests, Holm-corrected together at alpha = {}; \
         equivalence margin {} % of each quantity's scale; bins of {} strain up to {}.\n",
        cmp.n_a,
        cmp.n_b,
        cmp.rows.len(),
        cmp.options.alpha,
        cmp.options.margin * 100.0,
        cmp.options.bin,
        sig(cmp.common_max_strain)
    );
    if cmp.agree() {
        text += if cmp.equivalent() {
            "VERDICT: AGREE - no quantity differs, and every one is within the margin.\n"
        } else {
            "VERDICT: AGREE - no quantity differs (some could not be shown within the margin).\n"
        };
    } else {
        let names: Vec<String> = cmp.differing().map(quantity_label).collect();
        let _ = writeln!(text, "VERDICT: DIFFER - {}.", names.join(", "));
    }
    let small: Vec<String> = cmp
        .different_within_margin()
        .map(|r| {
            let relative = if r.a.mean != 0.0 {
                format!(
                    ", {:+.3} % of A",
                    100.0 * (r.b.mean - r.a.mean) / r.a.mean.abs()
                )
            } else {
                String::new()
            };
            format!(
                "{} (B - A = {}{relative}, margin {})",
                quantity_label(r),
                sig(r.b.mean - r.a.mean),
                r.margin.map_or("-".into(), sig)
            )
        })
        .collect();
    if !small.is_empty() {
        let _ = writeln!(
            text,
            "Detected but within the margin: {}.",
            small.join("; ")
        );
    }
    text += &resolution_text(cmp);
    for q in &cmp.not_compared {
        let _ = writeln!(text, "not compared: {q}");
    }
    for e in &cmp.excluded {
        let _ = writeln!(text, "left out: {e}");
    }
    text
}

/// What the comparison could see: for each headline observable, B - A relative to A with its
/// 95 % interval and the smallest difference it would detect; with `resolve`, the networks per
/// set a resolution needs.
pub fn resolution_text(cmp: &Comparison) -> String {
    let rows = cmp.resolution();
    if rows.is_empty() {
        return String::new();
    }
    let mut text = format!(
        "Resolution: the smallest |B - A| each test detects in 80 % of repetitions at Holm's \
         strictest level alpha / {} = {}, from the measured spread and {} network(s) per set; \
         every test added to the family lowers that level and coarsens every row:\n",
        cmp.rows.len(),
        sig(cmp.strictest_level()),
        cmp.n_a.min(cmp.n_b)
    );
    let pct = |x: f64| format!("{:.2} %", 100.0 * x);
    let signed = |x: f64| format!("{:+.2} %", 100.0 * x);
    for r in &rows {
        let seen = if r.difference.is_finite() {
            format!(
                "B - A = {} of A (95 % CI {} to {}); ",
                signed(r.difference),
                signed(r.ci95.0),
                signed(r.ci95.1)
            )
        } else {
            "median over the stress bins: ".to_string()
        };
        let _ = write!(
            text,
            "- {}: {seen}could detect {}",
            r.quantity,
            pct(r.detectable)
        );
        if let Some(target) = cmp.options.resolve {
            match r.networks_needed {
                Some(n) => {
                    let _ = write!(text, "; {} needs {n} networks per set", pct(target));
                }
                None => {
                    let _ = write!(text, "; {} needs more than a million networks", pct(target));
                }
            }
        }
        text.push('\n');
    }
    text
}

/// The table as aligned text, for a terminal.
pub fn text_table(cmp: &Comparison) -> String {
    let cells = table_cells(cmp);
    let mut width = HEADER.map(|h| h.chars().count());
    for row in &cells {
        for (w, c) in width.iter_mut().zip(row) {
            *w = (*w).max(c.chars().count());
        }
    }
    let line = |row: &[String]| {
        let mut s = String::new();
        for (c, w) in row.iter().zip(width) {
            let _ = write!(s, "{c:<w$}  ");
        }
        s.trim_end().to_string() + "\n"
    };
    let mut out = line(&HEADER.map(String::from));
    for row in &cells {
        out += &line(row);
    }
    out
}

pub fn markdown_table(cmp: &Comparison) -> String {
    let mut out = format!(
        "| {} |\n|{}\n",
        HEADER.join(" | "),
        "---|".repeat(HEADER.len())
    );
    for row in table_cells(cmp) {
        let _ = writeln!(out, "| {} |", row.join(" | "));
    }
    out
}

/// One row of `comparison.csv`.
#[derive(Serialize)]
struct CsvRow<'a> {
    quantity: &'a str,
    family: crate::compare::comparison::Family,
    bin_low: Option<f64>,
    bin_high: Option<f64>,
    a_mean: f64,
    a_sem: f64,
    a_n: usize,
    b_mean: f64,
    b_sem: f64,
    b_n: usize,
    difference: f64,
    ci95_low: f64,
    ci95_high: f64,
    test: &'static str,
    statistic: f64,
    p_value: f64,
    p_holm: f64,
    margin: Option<f64>,
    p_equivalence: Option<f64>,
    verdict: crate::compare::comparison::Verdict,
}

/// `comparison.csv` as bytes.
pub fn comparison_csv(cmp: &Comparison) -> Vec<u8> {
    let mut writer = csv::Writer::from_writer(Vec::new());
    for r in &cmp.rows {
        writer
            .serialize(CsvRow {
                quantity: &r.quantity,
                family: r.family,
                bin_low: r.bin.map(|b| b.0),
                bin_high: r.bin.map(|b| b.1),
                a_mean: r.a.mean,
                a_sem: r.a.sem,
                a_n: r.a.n,
                b_mean: r.b.mean,
                b_sem: r.b.sem,
                b_n: r.b.n,
                difference: r.outcome.difference,
                ci95_low: r.outcome.ci95.0,
                ci95_high: r.outcome.ci95.1,
                test: r.outcome.test.label(),
                statistic: r.outcome.statistic,
                p_value: r.outcome.p_value,
                p_holm: r.p_adjusted,
                margin: r.margin,
                p_equivalence: r.outcome.p_equivalence,
                verdict: r.verdict,
            })
            .expect("rows serialise");
    }
    writer.into_inner().expect("writing to memory")
}

/// The text of `report.md`: the verdict, the table, and the charts (files in the same folder)
/// linked by name. `a_name` and `b_name` label the sets.
pub fn report_markdown(cmp: &Comparison, a_name: &str, b_name: &str, charts: &[PathBuf]) -> String {
    let mut md = format!("# Comparison of {b_name} (B) with {a_name} (A)\n\n");
    md += &verdict_text(cmp).replace('\n', "\n\n");
    md += "p is the two-sided p-value of \"no difference\", (Holm) the same after Holm's \
           correction over every test below. Differences are B - A. The breaking-strain KS test \
           pools the breaking strains of all runs of a set; since bonds of one run break in \
           correlated avalanches, its p-value is approximate (too small, if anything).\n\n";
    md += &markdown_table(cmp);
    md += "\n";
    for chart in charts {
        let name = chart
            .file_name()
            .and_then(|n| n.to_str())
            .unwrap_or_default();
        let _ = writeln!(md, "![{name}]({name})\n");
    }
    md
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn significant_digits() {
        assert_eq!(sig(0.012345), "0.01235");
        assert_eq!(sig(123.456), "123.5");
        assert_eq!(sig(1.5e-7), "1.500e-7");
    }
}
