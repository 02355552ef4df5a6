//! The size fit: at the library level it recovers known parameters from noisy synthetic data
//! within its standard errors, and its errors are calibrated (about 68 % of fits land within one
//! standard error); through the real binary `springnet fit-size` fits each group of a CSV.

mod support;

use rand::{Rng, SeedableRng};
use springnet::study::fit_size::{fit_size_law, size_law, SizePoint};

const SIZES: [f64; 7] = [16.0, 32.0, 64.0, 128.0, 256.0, 512.0, 1024.0];
const TRUE: (f64, f64, f64) = (1.5, 0.9, 0.02);

fn noisy(rng: &mut rand_chacha::ChaCha8Rng, sem: f64) -> Vec<SizePoint> {
    SIZES
        .iter()
        .map(|&l| {
            // Box-Muller normal deviate.
            let (u1, u2): (f64, f64) = (rng.gen::<f64>().max(1e-300), rng.gen());
            let z = (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos();
            SizePoint {
                size: l,
                peak_stress: size_law(l, TRUE.0, TRUE.1, TRUE.2) + sem * z,
                peak_stress_sem: sem,
            }
        })
        .collect()
}

#[test]
fn recovers_known_parameters_within_standard_errors() {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    let fit = fit_size_law(&noisy(&mut rng, 2e-4)).unwrap();
    assert!(fit.weighted);
    for (name, est, se, truth) in [
        ("alpha", fit.alpha, fit.alpha_se, TRUE.0),
        ("beta", fit.beta, fit.beta_se, TRUE.1),
        ("sigma_inf", fit.sigma_inf, fit.sigma_inf_se, TRUE.2),
    ] {
        assert!(
            se > 0.0 && (est - truth).abs() < 3.0 * se,
            "{name} = {est} +- {se}, true {truth}"
        );
    }
}

#[test]
fn standard_errors_are_calibrated() {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
    let trials = 300;
    let mut inside = [0usize; 3];
    for _ in 0..trials {
        let f = fit_size_law(&noisy(&mut rng, 5e-4)).unwrap();
        inside[0] += ((f.alpha - TRUE.0).abs() < f.alpha_se) as usize;
        inside[1] += ((f.beta - TRUE.1).abs() < f.beta_se) as usize;
        inside[2] += ((f.sigma_inf - TRUE.2).abs() < f.sigma_inf_se) as usize;
    }
    // Coverage of +-1 SE with 4 degrees of freedom and estimated scale: about 0.63 (t_4); the
    // binomial spread over 300 trials is 0.03, so 0.5..0.8 rejects only badly wrong errors.
    for (k, &n) in inside.iter().enumerate() {
        let coverage = n as f64 / trials as f64;
        assert!(
            (0.5..0.8).contains(&coverage),
            "parameter {k}: coverage {coverage}"
        );
    }
}

#[test]
fn fit_size_command_fits_each_group_and_finds_l_min() {
    let tmp = tempfile::tempdir().unwrap();
    let csv = tmp.path().join("points.csv");
    let mut text = String::from("size,p,tstar,peak_stress,peak_stress_sem,max_stress_drop\n");
    for (k, &l) in SIZES.iter().enumerate() {
        let drop = [0.3, 0.2, 0.1, 0.15, 0.2, 0.25, 0.3][k];
        text += &format!(
            "{l},0.7,1e-5,{},0,{drop}\n",
            size_law(l, TRUE.0, TRUE.1, TRUE.2)
        );
        text += &format!("{l},0.6,1e-5,{},0,{drop}\n", size_law(l, 3.0, 0.5, 0.01));
    }
    std::fs::write(&csv, text).unwrap();
    let o = support::command()
        .args(["fit-size", csv.to_str().unwrap(), "--quiet"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v = support::read_json(&tmp.path().join("fit.json"));
    let fits = v.as_array().unwrap();
    assert_eq!(fits.len(), 2);
    let p07 = fits.iter().find(|f| f["p"] == 0.7).unwrap();
    assert!((p07["beta"].as_f64().unwrap() - 0.9).abs() < 1e-6, "{p07}");
    assert_eq!(p07["l_min"], 64.0);
    let p06 = fits.iter().find(|f| f["p"] == 0.6).unwrap();
    assert!((p06["alpha"].as_f64().unwrap() - 3.0).abs() < 1e-5, "{p06}");
}

#[test]
fn fit_size_prints_group_parameters_as_numbers_not_options() {
    let tmp = tempfile::tempdir().unwrap();
    let csv = tmp.path().join("points.csv");
    let mut text = String::from("size,p,tstar,peak_stress,peak_stress_sem\n");
    for &l in &SIZES {
        text += &format!(
            "{l},0.65,0.0001,{},0\n",
            size_law(l, TRUE.0, TRUE.1, TRUE.2)
        );
    }
    std::fs::write(&csv, text).unwrap();
    let o = support::command()
        .args(["fit-size", csv.to_str().unwrap()])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(stdout.contains("p 0.65 T* 0.0001 lambda -:"), "{stdout}");
    assert!(!stdout.contains("Some("), "{stdout}");
}
