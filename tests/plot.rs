//! `springnet plot` through the real binary: every figure of a small sweep, modulus runs and one
//! run's network is written as a non-empty SVG; bad input is exit 2.

mod support;

use support::springnet;

#[test]
fn plot_writes_the_paper_figures() {
    let tmp = tempfile::tempdir().unwrap();
    let (sweep, fig) = (tmp.path().join("sweep"), tmp.path().join("fig"));
    let o = springnet(&[
        "sweep",
        "--size",
        "8",
        "--erate",
        "0.01",
        "--max-strain",
        "0.1",
        "--equilibrate",
        "0.5",
        "--p-values",
        "0.7,0.9",
        "--tstars",
        "1e-6,1e-4",
        "--seeds",
        "2",
        "--quiet",
        "--out",
        sweep.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let mut moduli = Vec::new();
    for (p, t) in [
        ("0.8", "1e-6"),
        ("0.9", "1e-6"),
        ("0.8", "1e-5"),
        ("0.9", "1e-5"),
    ] {
        let dir = tmp.path().join(format!("mod_{p}_{t}"));
        let o = springnet(&[
            "modulus",
            "--size",
            "8",
            "--p",
            p,
            "--tstar",
            t,
            "--equilibrate",
            "0.2",
            "--average",
            "0.5",
            "--seeds",
            "2",
            "--quiet",
            "--out",
            dir.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        moduli.push(dir.to_str().unwrap().to_string());
    }
    let run = std::fs::read_dir(sweep.join("runs"))
        .unwrap()
        .next()
        .unwrap()
        .unwrap()
        .path();
    let o = springnet(&[
        "plot",
        sweep.to_str().unwrap(),
        "--modulus",
        &moduli.join(","),
        "--run",
        run.to_str().unwrap(),
        "--at-strain",
        "0.05",
        "--out",
        fig.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for name in [
        "stress_strain_p0.7.svg",
        "phi_vs_strain_p0.9.svg",
        "kurtosis_vs_strain_p0.7.svg",
        "gamma_vs_strain_p0.9.svg",
        "peak_stress_vs_tstar.svg",
        "phi_p_vs_tstar.svg",
        "kappa_vs_tstar.svg",
        "peak_stress_ratio_vs_p.svg",
        "modulus_vs_p.svg",
        "modulus_vs_tstar.svg",
        "modulus_rescaled.svg",
        "gamma_mech_vs_p.svg",
        "dr_fluc_vs_p.svg",
        "network_broken.svg",
        "network_extension.svg",
    ] {
        let text =
            std::fs::read_to_string(fig.join(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(
            text.contains("<svg") && text.len() > 2000,
            "{name} looks empty"
        );
    }
    assert!(std::fs::read_to_string(fig.join("network_extension.svg"))
        .unwrap()
        .contains("at strain 0.050"));
    assert_eq!(
        springnet(&["plot", "--out", fig.to_str().unwrap()])
            .status
            .code(),
        Some(2)
    );
    // The table of the four points, one row each.
    let table = std::fs::read_to_string(fig.join("modulus.csv")).unwrap();
    assert_eq!(table.lines().count(), 5, "{table}");
    // Points of two sizes are not drawn on one panel.
    let other = tmp.path().join("mod_L12");
    let o = springnet(&[
        "modulus",
        "--size",
        "12",
        "--p",
        "0.9",
        "--tstar",
        "1e-5",
        "--equilibrate",
        "0.2",
        "--average",
        "0.5",
        "--quiet",
        "--out",
        other.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = springnet(&[
        "plot",
        "--modulus",
        &format!("{},{}", moduli[0], other.display()),
        "--out",
        tmp.path().join("mixed").to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        o.status.code() == Some(2) && err.contains("several sizes") && err.contains("8, 12"),
        "{err}"
    );
}
