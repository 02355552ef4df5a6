//! LAMMPS decks: the data file of a network and the input script made from the commented
//! templates in `lammps_inputs/`, one per protocol, with the scene's values filled in.

use super::data::{write_data, NetworkOrigin};
use crate::integrate::IntegratorKind;
use crate::network::Network;
use crate::observe::files::write_atomic;
use crate::scene::RunConfig;
use std::fmt::Write as _;
use std::io;
use std::path::{Path, PathBuf};

/// Input template of the fracture protocol.
pub const FRACTURE_TEMPLATE: &str = include_str!("../../lammps_inputs/fracture.in");
/// Input template of the unbreakable protocol.
pub const UNBREAKABLE_TEMPLATE: &str = include_str!("../../lammps_inputs/unbreakable.in");

/// File names inside a deck folder.
pub const DATA_FILE: &str = "network.data";
/// The input script.
pub const INPUT_FILE: &str = "in.springnet";
/// The scene the deck was written for (a [`RunConfig`] as JSON), for `springnet import` to read
/// the deck's output back with.
pub const SCENE_FILE: &str = "scene.json";
/// The trace the deck writes (fix print).
pub const TRACE_FILE: &str = "trace.txt";
/// The broken-bond frames the deck writes (dump local of the intact bonds every check).
pub const BONDS_FILE: &str = "bonds.dump";

/// A deck: data file and input script, as text.
#[derive(Clone, Debug, PartialEq)]
pub struct Deck {
    /// `network.data`.
    pub data: String,
    /// `in.springnet`.
    pub input: String,
}

impl Deck {
    /// Writes `network.data` and `in.springnet` into `dir` (created), each atomically.
    pub fn write(&self, dir: &Path) -> Result<(), WriteDeckError> {
        std::fs::create_dir_all(dir).map_err(|source| WriteDeckError::Create {
            path: dir.to_path_buf(),
            source,
        })?;
        for (name, text) in [(DATA_FILE, &self.data), (INPUT_FILE, &self.input)] {
            let path = dir.join(name);
            write_atomic(&path, text.as_bytes())
                .map_err(|source| WriteDeckError::Write { path, source })?;
        }
        Ok(())
    }

    /// Whether `dir` holds exactly this deck.
    pub fn is_in(&self, dir: &Path) -> bool {
        [(DATA_FILE, &self.data), (INPUT_FILE, &self.input)]
            .iter()
            .all(|(name, text)| std::fs::read_to_string(dir.join(name)).is_ok_and(|t| &t == *text))
    }
}

/// A deck that could not be made or written.
#[derive(Debug, thiserror::Error)]
pub enum WriteDeckError {
    /// The scene has no LAMMPS deck.
    #[error(transparent)]
    Deck(#[from] DeckError),
    /// The deck's folder cannot be created.
    #[error("creating {}: {source}", path.display())]
    Create {
        /// The folder.
        path: PathBuf,
        /// What the system said.
        source: io::Error,
    },
    /// A deck file cannot be written.
    #[error("writing {}: {source}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// What the system said.
        source: io::Error,
    },
}

/// Writes the fracture (or unbreakable) deck of `cfg` on `network` into `dir`. When `dir` holds
/// a `network.json` (the network was read from a file), the deck's header and data-file title
/// name that file; otherwise the generated lattice of `cfg`.
pub fn write_deck(cfg: &RunConfig, network: &Network, dir: &Path) -> Result<(), WriteDeckError> {
    let origin = match crate::rundir::read_network_note(dir) {
        Ok(Some(note)) => NetworkOrigin::File {
            path: note.path,
            sha256: note.sha256,
        },
        _ => NetworkOrigin::Lattice,
    };
    render(cfg, network, &origin)?.write(dir)?;
    let path = dir.join(SCENE_FILE);
    let text = serde_json::to_string_pretty(cfg).expect("a scene serialises") + "\n";
    write_atomic(&path, text.as_bytes()).map_err(|source| WriteDeckError::Write { path, source })
}

/// Shortest decimal text that reads back as the same double (LAMMPS parses with strtod).
pub(crate) fn num(v: f64) -> String {
    format!("{v:?}")
}

/// A scene that LAMMPS cannot run as it stands.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum DeckError {
    #[error(
        "--integrator {0}: LAMMPS has no such integrator; decks exist for lammps (fix nve + \
        fix langevin) and gjf (fix langevin ... gjf vhalf)"
    )]
    NoLammpsIntegrator(&'static str),
}

/// Template fields every protocol's deck shares: springs, timestep and the integration fixes.
pub(crate) fn common_fields(cfg: &RunConfig) -> Result<Vec<(&'static str, String)>, DeckError> {
    Ok(vec![
        ("thermostat", thermostat_fixes(cfg)?),
        ("bond_k", num(crate::units::lammps_bond_k(cfg.mu))),
        ("rest_length", num(crate::units::REST_LENGTH)),
        ("dt", num(cfg.dt)),
        ("kt", num(cfg.kt())),
        ("damp", num(cfg.damp)),
        ("noise_seed", cfg.noise_seed.to_string()),
    ])
}

/// `template` with every `{{key}}` replaced by its value.
pub(crate) fn fill(template: &str, fields: &[(&'static str, String)]) -> String {
    let mut input = template.to_string();
    for (key, value) in fields {
        input = input.replace(&format!("{{{{{key}}}}}"), value);
    }
    debug_assert!(!input.contains("{{"), "unfilled template field");
    input
}

/// The integration fixes: `fix nve` with `fix langevin` (which GJF needs defined first).
fn thermostat_fixes(cfg: &RunConfig) -> Result<String, DeckError> {
    let langevin = format!(
        "fix             2 all langevin {} {} {} {}",
        num(cfg.kt()),
        num(cfg.kt()),
        num(cfg.damp),
        cfg.noise_seed
    );
    let nve = "fix             1 all nve";
    match cfg.integrator {
        IntegratorKind::Lammps => Ok(format!("{nve}\n{langevin}")),
        IntegratorKind::Gjf => Ok(format!(
            "{langevin} gjf vhalf   # GJF: must come before fix nve\n{nve}"
        )),
        IntegratorKind::Baoab => Err(DeckError::NoLammpsIntegrator("baoab")),
        IntegratorKind::Bd => Err(DeckError::NoLammpsIntegrator("bd")),
    }
}

/// The deck of `cfg` on `network`.
pub fn render(
    cfg: &RunConfig,
    network: &Network,
    origin: &NetworkOrigin,
) -> Result<Deck, DeckError> {
    let template = if cfg.break_stretch.is_some() {
        FRACTURE_TEMPLATE
    } else {
        UNBREAKABLE_TEMPLATE
    };
    let mut header = String::new();
    let _ = writeln!(header, "#");
    let _ = writeln!(
        header,
        "# Scene (reduced LJ units; l0 = m = 1, T* = kT / (mu l0^2)):"
    );
    let _ = writeln!(
        header,
        "#   network: {} nodes, {} bonds ({})",
        network.n_nodes(),
        network.bonds.len(),
        origin.describe(cfg)
    );
    let _ = writeln!(header, "#   T* = {}  ->  kT = {}", cfg.tstar, num(cfg.kt()));
    let _ = writeln!(
        header,
        "#   mu = {} (bond_coeff K = mu/2), damp = {} tau (friction m/damp), dt = {} tau",
        cfg.mu, cfg.damp, cfg.dt
    );
    let _ = writeln!(
        header,
        "#   strain rate {} / tau along y (x fixed) to strain {} in {} steps",
        cfg.strain_rate, cfg.max_strain, cfg.deform_steps
    );
    match cfg.break_stretch {
        Some(l) => {
            let _ = writeln!(
                header,
                "#   rupture beyond l0 + lambda = {} (lambda = {l}), checked every {} steps ({} \
                    tau)",
                num(1.0 + l),
                cfg.break_every,
                cfg.break_every as f64 * cfg.dt
            );
        }
        None => {
            let _ = writeln!(header, "#   unbreakable springs");
        }
    }
    let _ = writeln!(
        header,
        "#   equilibration {} steps, trace every {} steps ({} tau), noise seed {}",
        cfg.equilibrate_steps,
        cfg.thermo,
        cfg.thermo as f64 * cfg.dt,
        cfg.noise_seed
    );
    if let Some(scheme) = cfg.scheme {
        let _ = writeln!(
            header,
            "#   scheme {}: {:?} integrator at dt = {} tau",
            scheme.spec().name,
            cfg.integrator,
            cfg.dt
        );
    }
    let _ = write!(
        header,
        "#   written by springnet {}",
        env!("CARGO_PKG_VERSION")
    );
    let equilibrate = if cfg.equilibrate_steps > 0 {
        format!("run             {}", cfg.equilibrate_steps)
    } else {
        "# (none: --equilibrate 0)".to_string()
    };
    let screen_every = (cfg.deform_steps / 20).max(cfg.thermo).max(1);
    let mut fields = common_fields(cfg)?;
    fields.extend([
        ("header", header),
        ("thermo_screen", screen_every.to_string()),
        ("equilibrate", equilibrate),
        ("erate", num(cfg.strain_rate)),
        ("break_every", cfg.break_every.to_string()),
        ("break_length", num(cfg.break_length().unwrap_or(0.0))),
        ("deform_steps", cfg.deform_steps.to_string()),
        ("thermo", cfg.thermo.to_string()),
    ]);
    let input = fill(template, &fields);
    let title = origin.title(cfg);
    Ok(Deck {
        data: write_data(network, &title),
        input,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::Scene;

    #[test]
    fn every_template_field_is_filled() {
        for unbreakable in [false, true] {
            let scene = Scene {
                size: Some(8),
                unbreakable: Some(unbreakable),
                ..Default::default()
            };
            let cfg = scene.validate().unwrap();
            let net = Network::triangular(8, 0.65, 1).unwrap();
            let deck = render(&cfg, &net, &NetworkOrigin::Lattice).unwrap();
            assert!(!deck.input.contains("{{"), "{}", deck.input);
            assert!(deck.input.contains("bond_coeff      1 500.0 1.0"));
            assert_eq!(deck.input.contains("bond/break"), !unbreakable);
        }
    }
}
