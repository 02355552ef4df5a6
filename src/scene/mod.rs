//! Scenes: every parameter of a run, from a TOML file and/or command-line flags ([`Scene`],
//! layered), validated once into a typed [`RunConfig`]. Nothing below this layer sees a raw
//! string. The named schemes and their validated ranges are in `schemes`, the intervals and
//! their step counts in `intervals`, the memory check in `memory`.

mod config;
mod error;
mod intervals;
mod layers;
mod memory;
mod schemes;
mod validate;

pub use config::{derived_noise_seed, NoiseKind, ProtocolKind, Quasistatic, RestLength, RunConfig};
pub use error::SceneError;
pub use intervals::{steps_of, DEFAULT_BREAK_INTERVAL, DEFAULT_THERMO_INTERVAL};
pub use layers::{Scene, DEFAULT_SCENE};
pub use memory::{available_memory, check_lattice_fits, estimated_run_bytes};
pub use schemes::{
    gjf_defined, stable_on_any_network, RunKind, Scheme, SchemeSpec, FAST_SCHEME, FAST_SCHEME_MU,
    PAPER_SCHEME,
};

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_fast_paths_validated_range_follows_the_kind_of_run() {
        let fast = Scheme::Fast.spec();
        let at = |lambda: f64| fast.validated_up_to(RunKind::Fracture { lambda });
        // The grid's top point at lambda = 0.03 is inside, the next decade's 4.5e-4 is not.
        assert!(at(0.03) >= 3e-4 && at(0.03) < 3.001e-4);
        // 2/3 of lambda^2 / 2 at the other validated stretches, held at lambda = 0.3 above.
        approx::assert_relative_eq!(at(0.3), 0.03, max_relative = 1e-8);
        assert_eq!(at(1.0), at(0.3));
        assert!(
            at(0.3) >= 2.7e-2 && at(0.1) >= 3e-3 && at(0.15) >= 6.75e-3,
            "figure 7's T* / (lambda^2 / 2) = 0.6"
        );
        assert_eq!(fast.validated_up_to(RunKind::Unbreakable), 1e-2);
        assert_eq!(fast.validated_up_to(RunKind::Modulus), 1e-2);
        assert_eq!(
            Scheme::Paper.spec().validated_up_to(RunKind::Modulus),
            f64::INFINITY
        );
    }

    #[test]
    fn embedded_default_is_the_papers_figure_1b() {
        let c = Scene::default_scene().validate().unwrap();
        assert_eq!(
            (c.size, c.p, c.tstar, c.break_stretch, c.until_failure),
            (128, 0.65, 1e-4, Some(0.03), true)
        );
        assert_eq!(c.deform_steps, 1_000_000);
        assert_eq!(c.equilibrate_steps, 50_000);
    }

    #[test]
    fn unknown_keys_and_bad_values_name_the_line() {
        let err = Scene::from_toml("size = 16\nbogus = 3\n", "s.toml").unwrap_err();
        assert!(matches!(err, SceneError::File { line: 2, .. }), "{err}");
        let err = Scene::from_toml("size = \"big\"\n", "s.toml").unwrap_err();
        assert!(err.to_string().starts_with("s.toml:1:"), "{err}");
    }

    #[test]
    fn flags_override_file() {
        let file = Scene::from_toml("size = 16\np = 0.8\n", "s").unwrap();
        let flags = Scene {
            p: Some(0.5),
            ..Default::default()
        };
        let c = file.overlay(&flags).validate().unwrap();
        assert_eq!((c.size, c.p), (16, 0.5));
    }

    fn scene(toml: &str) -> Scene {
        Scene::from_toml(toml, "s.toml").unwrap()
    }

    #[test]
    fn intervals_are_times_and_their_steps_follow_dt() {
        for (dt, steps) in [(0.001, 100), (0.002, 50), (0.005, 20), (0.01, 10), (0.1, 1)] {
            let c = scene(&format!("size = 8\ndt = {dt}\n")).validate().unwrap();
            assert_eq!((c.break_every, c.thermo), (steps, steps), "dt = {dt}");
            assert_eq!(
                (c.break_interval, c.thermo_interval),
                (0.1, 0.1),
                "dt = {dt}"
            );
        }
        let c = scene("size = 8\ndt = 0.01\nbreak_interval = 0.5\nthermo_interval = 0.2\n")
            .validate()
            .unwrap();
        assert_eq!((c.break_every, c.thermo), (50, 20));
        // The embedded scene too: --dt alone keeps 0.1 tau.
        let c = Scene::default_scene()
            .overlay(&Scene {
                dt: Some(0.01),
                ..Default::default()
            })
            .validate()
            .unwrap();
        assert_eq!((c.break_every, c.thermo, c.break_interval), (10, 10, 0.1));
    }

    #[test]
    fn a_dt_that_does_not_divide_an_interval_is_refused_with_the_dts_that_fit() {
        let err = scene("size = 8\ndt = 0.03\n").validate().unwrap_err();
        let text = err.to_string();
        assert!(
            matches!(
                err,
                SceneError::Indivisible {
                    flag: "--break-interval",
                    ..
                }
            ),
            "{text}"
        );
        for fit in ["0.025", "0.033333333333", "0.05", "0.02"] {
            assert!(text.contains(fit), "{text} lacks {fit}");
        }
        assert!(
            text.contains("--dt 0.03") && text.contains("--break-every N"),
            "{text}"
        );
        // The trace interval too, and only intervals whose steps are derived.
        let err = scene("size = 8\nunbreakable = true\ndt = 0.03\n")
            .validate()
            .unwrap_err();
        assert!(
            matches!(
                err,
                SceneError::Indivisible {
                    flag: "--thermo-interval",
                    ..
                }
            ),
            "{err}"
        );
        scene("size = 8\nunbreakable = true\ndt = 0.03\nthermo = 7\n")
            .validate()
            .unwrap();
        // With a trace every 0.15 tau the fits divide both intervals: 0.05 / k, not 0.02.
        let err = scene("size = 8\ndt = 0.04\nthermo_interval = 0.15\n")
            .validate()
            .unwrap_err()
            .to_string();
        assert!(err.contains("fit: 0.016666666667, 0.025, 0.05;"), "{err}");
        // A dt above the interval.
        assert!(scene("size = 8\ndt = 0.2\n").validate().is_err());
    }

    #[test]
    fn explicit_steps_override_the_interval_and_do_not_follow_dt() {
        let c = scene("size = 8\ndt = 0.01\nbreak_every = 100\nthermo = 5\n")
            .validate()
            .unwrap();
        assert_eq!((c.break_every, c.thermo), (100, 5));
        assert!((c.break_interval - 1.0).abs() < 1e-12 && (c.thermo_interval - 0.05).abs() < 1e-12);
        // Flags over a file: the upper layer's form wins, whichever it is.
        let file = scene("size = 8\nbreak_every = 100\n");
        let c = file
            .clone()
            .overlay(&Scene {
                break_interval: Some(0.2),
                ..Default::default()
            })
            .validate()
            .unwrap();
        assert_eq!(c.break_every, 200);
        let file = scene("size = 8\nbreak_interval = 0.2\n");
        let c = file
            .overlay(&Scene {
                break_every: Some(7),
                ..Default::default()
            })
            .validate()
            .unwrap();
        assert_eq!(c.break_every, 7);
    }

    #[test]
    fn a_step_count_and_an_interval_of_one_thing_in_one_file_are_refused() {
        let err = Scene::from_toml(
            "size = 8\nbreak_every = 100\nbreak_interval = 0.1\n",
            "s.toml",
        )
        .unwrap_err();
        assert!(matches!(err, SceneError::File { line: 3, .. }), "{err}");
        let err =
            Scene::from_toml("size = 8\nscheme = \"fast\"\ndt = 0.001\n", "s.toml").unwrap_err();
        assert!(
            matches!(err, SceneError::File { line: 3, .. })
                && err.to_string().contains("dt and scheme"),
            "{err}"
        );
        let both = Scene {
            thermo: Some(10),
            thermo_interval: Some(0.1),
            ..Default::default()
        };
        assert!(matches!(
            both.validate(),
            Err(SceneError::Conflict {
                first: "--thermo",
                ..
            })
        ));
    }

    #[test]
    fn the_fast_path_takes_a_smaller_step_against_a_strong_friction_and_refuses_a_stronger_one() {
        let fast_at = |damp: f64| {
            Scene::default_scene()
                .overlay(&Scene {
                    scheme: Some(Scheme::Fast),
                    damp: Some(damp),
                    ..Default::default()
                })
                .validate()
        };
        for (damp, dt) in [
            (1.0, 0.02),
            (0.1, 0.02),
            (0.02, 0.02),
            (0.019, 0.01),
            (0.01, 0.01),
        ] {
            let c = fast_at(damp).unwrap();
            assert_eq!((c.dt, c.scheme), (dt, Some(Scheme::Fast)), "damp {damp}");
            // The rupture checks and trace rows stay every 0.1 tau.
            assert_eq!(c.break_every, (0.1 / dt).round() as u64);
        }
        let err = fast_at(0.009).unwrap_err();
        assert!(
            matches!(err, SceneError::BelowSchemesFriction { .. })
                && err.to_string().starts_with("--damp 0.009: ")
                && err.to_string().contains("0.01 tau"),
            "{err}"
        );
        assert_eq!(FAST_SCHEME.min_damp(), 0.01);
        assert_eq!(PAPER_SCHEME.dt_at(1e-4, 1e6), Some(PAPER_SCHEME.dt));
    }

    #[test]
    fn schemes_select_integrator_and_dt_and_a_lower_layers_scheme_can_be_refined() {
        use crate::integrate::IntegratorKind;
        let c = Scene::default_scene()
            .overlay(&Scene {
                scheme: Some(Scheme::Fast),
                ..Default::default()
            })
            .validate()
            .unwrap();
        assert_eq!(
            (c.integrator, c.dt, c.scheme),
            (FAST_SCHEME.integrator, FAST_SCHEME.dt, Some(Scheme::Fast))
        );
        assert_eq!(
            c.break_every,
            (DEFAULT_BREAK_INTERVAL / FAST_SCHEME.dt).round() as u64
        );
        let c = Scene::default_scene().validate().unwrap();
        assert_eq!(
            (c.integrator, c.dt, c.scheme),
            (IntegratorKind::Lammps, 0.001, Some(Scheme::Paper))
        );
        // A file's scheme, refined by a flag: the scheme's integrator at the flag's dt, unnamed.
        let c = scene("size = 8\nscheme = \"fast\"\n")
            .overlay(&Scene {
                dt: Some(0.005),
                ..Default::default()
            })
            .validate()
            .unwrap();
        assert_eq!(
            (c.integrator, c.dt, c.scheme, c.break_every),
            (IntegratorKind::Gjf, 0.005, None, 20)
        );
        // An integrator and dt that are a scheme's are named as that scheme.
        let c = scene(&format!(
            "size = 8\nintegrator = \"gjf\"\ndt = {}\n",
            FAST_SCHEME.dt
        ))
        .validate()
        .unwrap();
        assert_eq!(c.scheme, Some(Scheme::Fast));
        let clash = Scene {
            scheme: Some(Scheme::Fast),
            integrator: Some(IntegratorKind::Baoab),
            ..Default::default()
        };
        assert!(matches!(
            clash.validate(),
            Err(SceneError::Conflict {
                first: "--scheme",
                second: "--integrator"
            })
        ));
    }

    #[test]
    fn gjf_needs_dt_below_twice_the_damping_time_and_the_fast_path_a_stable_mu() {
        let err = scene("size = 8\nintegrator = \"gjf\"\ndt = 0.02\ndamp = 0.01\n")
            .validate()
            .unwrap_err();
        assert!(
            err.to_string().contains("--damp") && err.to_string().contains("dt < 2 damp"),
            "{err}"
        );
        assert!(scene("size = 8\nscheme = \"fast\"\ndamp = 0.03\n")
            .validate()
            .is_ok());
        assert!(
            scene("size = 8\nintegrator = \"gjf\"\ndt = 0.005\ndamp = 0.01\n")
                .validate()
                .is_ok()
        );
        // The paper's scheme has no such limit.
        assert!(scene("size = 8\ndamp = 0.0004\n").validate().is_ok());
        // A mu at which dt = 0.02 exceeds the bound of every network takes the fast path's
        // smaller step; one too stiff for that too is refused.
        assert!(
            stable_on_any_network(FAST_SCHEME.dt, 1000.0)
                && !stable_on_any_network(FAST_SCHEME.dt, 1200.0)
        );
        let stiffer = scene("size = 8\nscheme = \"fast\"\nmu = 1200.0\n").validate();
        assert_eq!(
            stiffer.map(|c| (c.dt, c.scheme)),
            Ok((0.01, Some(Scheme::Fast)))
        );
        let k1000 = scene("size = 8\nscheme = \"fast\"\nbond_coeff = 1000.0\n").validate();
        assert_eq!(k1000.map(|c| c.dt), Ok(0.01));
        let err = scene("size = 8\nscheme = \"fast\"\nmu = 5000.0\n")
            .validate()
            .unwrap_err();
        assert!(err.to_string().starts_with("--mu 5000: too stiff"), "{err}");
        assert!(
            scene("size = 8\nintegrator = \"gjf\"\ndt = 0.01\nmu = 1200.0\n")
                .validate()
                .is_ok()
        );
    }

    #[test]
    fn at_timestep_keeps_every_time_in_tau() {
        use crate::integrate::IntegratorKind;
        let paper = scene("size = 8\nequilibrate = 2.0\nerate = 0.01\nmax_strain = 0.1\n")
            .validate()
            .unwrap();
        let gjf = paper.at_timestep(IntegratorKind::Gjf, 0.01).unwrap();
        assert_eq!(
            (
                gjf.break_every,
                gjf.thermo,
                gjf.equilibrate_steps,
                gjf.deform_steps
            ),
            (10, 10, 200, 1000)
        );
        assert_eq!(
            (gjf.break_interval, gjf.thermo_interval, gjf.scheme),
            (0.1, 0.1, None)
        );
        // At the fast path's integrator and dt the scene is named the fast scheme.
        let fast = paper
            .at_timestep(FAST_SCHEME.integrator, FAST_SCHEME.dt)
            .unwrap();
        let steps = |tau: f64| (tau / FAST_SCHEME.dt).round() as u64;
        assert_eq!(
            (
                fast.break_every,
                fast.thermo,
                fast.equilibrate_steps,
                fast.deform_steps
            ),
            (steps(0.1), steps(0.1), steps(2.0), steps(10.0))
        );
        assert_eq!(fast.scheme, Some(Scheme::Fast));
        assert_eq!(
            fast.at_timestep(IntegratorKind::Lammps, 0.001).unwrap(),
            paper
        );
        assert!(matches!(
            paper.at_timestep(IntegratorKind::Gjf, 0.03),
            Err(SceneError::Indivisible { .. })
        ));
        // Explicit steps become their time, which then follows dt.
        let literal = scene("size = 8\nbreak_every = 50\n").validate().unwrap();
        assert_eq!(
            literal
                .at_timestep(IntegratorKind::Gjf, 0.01)
                .unwrap()
                .break_every,
            5
        );
    }

    #[test]
    fn run_configs_without_intervals_or_scheme_still_read() {
        let mut json = serde_json::to_value(Scene::default_scene().validate().unwrap()).unwrap();
        for key in ["break_interval", "thermo_interval", "scheme"] {
            json.as_object_mut().unwrap().remove(key);
        }
        let old: RunConfig = serde_json::from_value(json).unwrap();
        assert_eq!(
            (old.break_every, old.break_interval, old.scheme),
            (100, 0.0, None)
        );
        // A config read that way still moves to another dt by its steps.
        assert_eq!(
            old.at_timestep(crate::integrate::IntegratorKind::Gjf, 0.01)
                .unwrap()
                .break_every,
            10
        );
    }

    #[test]
    fn a_lattice_too_large_for_the_machine_is_refused_with_the_estimate() {
        let err = check_lattice_fits(20_000, 0.65, Some(24e9)).unwrap_err();
        let text = err.to_string();
        assert!(
            text.contains("--size 20000") && text.contains("GB") && text.contains("24.000 GB"),
            "{text}"
        );
        // More nodes than a 32-bit index: refused whatever the memory.
        assert!(check_lattice_fits(1_000_000, 0.65, None).is_err());
        assert!(check_lattice_fits(1024, 0.65, Some(24e9)).is_ok());
        assert!(check_lattice_fits(1024, 0.65, None).is_ok());
    }

    #[test]
    fn a_zero_strain_rate_is_refused_rather_than_running_no_deformation() {
        let err = Scene {
            erate: Some(0.0),
            ..Default::default()
        }
        .validate()
        .unwrap_err();
        assert!(
            err.to_string().starts_with("--erate 0:") && err.to_string().contains("--equilibrate"),
            "{err}"
        );
    }

    #[test]
    fn derived_noise_seeds_are_valid_and_differ() {
        for s in 0..1000 {
            let n = derived_noise_seed(s);
            assert!((1..=900_000_000).contains(&n));
        }
        assert_ne!(derived_noise_seed(1), derived_noise_seed(2));
    }
}
