//! LAMMPS decks: the data file of a network and the input script made from the commented
//! templates in `lammps_inputs/`, one per protocol, with the scene's values filled in.

use super::data::{write_data_with, DataLayout, NetworkOrigin};
use crate::integrate::IntegratorKind;
use crate::network::Harmonic;
use crate::network::Network;
use crate::observe::files::write_atomic;
use crate::protocol::bond_types::BondTypes;
use crate::protocol::fire::Fire;
use crate::scene::{Quasistatic, RunConfig};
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
    /// The scene as the deck states it (`scene.json`): the bond types numbered as the deck
    /// numbers them, their rest lengths in its `Bond Coeffs`, so that the deck's `network.data`
    /// and `scene.json` read back run the deck's physics. The scene itself for a network whose
    /// bonds are the scene's spring.
    pub scene: RunConfig,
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
    let deck = render(cfg, network, &origin)?;
    deck.write(dir)?;
    let path = dir.join(SCENE_FILE);
    let text = serde_json::to_string_pretty(&deck.scene).expect("a scene serialises") + "\n";
    write_atomic(&path, text.as_bytes()).map_err(|source| WriteDeckError::Write { path, source })
}

/// Reads a deck's `scene.json` and checks it as a scene the tool wrote; the error says what is
/// wrong (the caller names the file).
pub fn read_scene(path: &Path) -> Result<RunConfig, String> {
    let text = std::fs::read_to_string(path).map_err(|e| e.to_string())?;
    let cfg: RunConfig =
        serde_json::from_str(&text).map_err(|e| format!("line {}: {e}", e.line()))?;
    cfg.check().map_err(|e| e.to_string())?;
    Ok(cfg)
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
    #[error(
        "--protocol aqs with rupture has no LAMMPS deck: fix bond/break acts only during `run`, \
         not during `minimize`; give --unbreakable for the deck of the unbreakable AQS curve"
    )]
    QuasistaticRupture,
    #[error(transparent)]
    BondTypes(#[from] crate::protocol::bond_types::BondTypesError),
    #[error(
        "the network's bonds have {types} distinct springs and rupture lengths, each a LAMMPS \
         bond type with its own fix bond/break (a pass over every bond at each check); a deck \
         holds at most {max}: this scene runs natively only (`springnet run`){hint}"
    )]
    TooManyBondTypes {
        types: usize,
        max: usize,
        hint: &'static str,
    },
}

/// Most bond types a fracture deck is written with: LAMMPS runs one `fix bond/break` per type,
/// each a pass over all bonds at every check with three per-atom arrays of its own.
pub const DECK_MAX_BOND_TYPES: usize = 256;

/// Template fields every protocol's deck shares: springs, timestep and the integration fixes.
pub(crate) fn common_fields(cfg: &RunConfig) -> Result<Vec<(&'static str, String)>, DeckError> {
    Ok(vec![
        ("thermostat", thermostat_fixes(cfg)?),
        ("bond_k", num(cfg.spring_k())),
        ("rest_length", num(crate::units::REST_LENGTH)),
        ("dt", num(cfg.dt)),
        ("kt", num(cfg.kt())),
        ("damp", num(cfg.damp)),
        ("noise_seed", cfg.noise_seed.to_string()),
    ])
}

/// LAMMPS's timestep at the start of the deformation in the deck of `cfg`: 0 after the deck's
/// `reset_timestep 0`, or the equilibration's steps when bonds break in both runs. The bond dump
/// is then active across the two, and LAMMPS (22 Jul 2025; 29 Sep 2021 allows it) refuses to reset the timestep under an
/// active dump; the deck then keeps counting, and its outputs are read back shifted by this.
pub fn deformation_start(cfg: &RunConfig) -> u64 {
    match cfg.break_during_equilibration {
        true => cfg.equilibrate_steps,
        false => 0,
    }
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
    if let Some(settings) = &cfg.aqs {
        return render_aqs(cfg, settings, network, origin);
    }
    let template = if cfg.break_stretch.is_some() {
        FRACTURE_TEMPLATE
    } else {
        UNBREAKABLE_TEMPLATE
    };
    let types = BondTypes::of(cfg, network)?;
    if cfg.break_stretch.is_some() && types.types.len() > DECK_MAX_BOND_TYPES {
        return Err(DeckError::TooManyBondTypes {
            types: types.types.len(),
            max: DECK_MAX_BOND_TYPES,
            hint: if cfg.rest_length == crate::scene::RestLength::Initial {
                " (--rest-length initial gives each bond length its own type)"
            } else {
                ""
            },
        });
    }
    let mut header = String::new();
    let _ = writeln!(header, "#");
    let _ = writeln!(
        header,
        "# Scene (reduced LJ units; l0 = m = 1, T* = kT / (mu l0^2)):"
    );
    let _ = writeln!(header, "{}", network_line(cfg, network, origin));
    let _ = writeln!(header, "#   T* = {}  ->  kT = {}", cfg.tstar, num(cfg.kt()));
    let spring = match cfg.bond_coeff {
        None => "bond_coeff K = mu/2".to_string(),
        Some(k) => format!("bond_coeff K = {}, not mu/2", num(k)),
    };
    let _ = writeln!(
        header,
        "#   mu = {} ({spring}), damp = {} tau (friction m/damp), dt = {} tau",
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
    if needs_coeffs(cfg, &types) || cfg.mass != crate::units::MASS {
        let _ = writeln!(
            header,
            "#   the data file's physics: {} bond type{} (bond_coeff lines below; rupture beyond \
             each type's r0 + lambda), node mass m = {}",
            types.types.len(),
            if types.types.len() == 1 { "" } else { "s" },
            num(cfg.mass)
        );
    }
    let _ = writeln!(
        header,
        "#   equilibration {} steps{}, trace every {} steps ({} tau), noise seed {}",
        cfg.equilibrate_steps,
        if cfg.break_during_equilibration {
            " with rupture on"
        } else {
            ""
        },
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
    let (numbering, reset) = match deformation_start(cfg) {
        0 => (
            "step 0 is its start".to_string(),
            "reset_timestep  0".to_string(),
        ),
        start => (
            format!("its steps go on from the equilibration's, step {start} is its start"),
            "# (no reset_timestep: LAMMPS refuses it while the bond dump is active)".to_string(),
        ),
    };
    let mut fields = common_fields(cfg)?;
    fields.extend([
        ("header", header),
        ("thermo_screen", screen_every.to_string()),
        ("equilibrate", equilibrate),
        ("deformation_numbering", numbering),
        ("reset_timestep", reset),
        ("erate", num(cfg.strain_rate)),
        ("deform_steps", cfg.deform_steps.to_string()),
        ("thermo", cfg.thermo.to_string()),
    ]);
    fields.extend(bond_type_fields(cfg, &types));
    Ok(deck_with_input(
        cfg,
        network,
        &types,
        origin,
        fill(template, &fields),
    ))
}

/// The deck of `cfg` on `network` (whose run types are `types`) with the script `input`: the
/// data file and the scene as the deck states them.
fn deck_with_input(
    cfg: &RunConfig,
    network: &Network,
    types: &BondTypes,
    origin: &NetworkOrigin,
    input: String,
) -> Deck {
    let title = origin.title(cfg);
    let coeffs: Vec<Harmonic> = match needs_coeffs(cfg, types) {
        true => types
            .types
            .iter()
            .map(|t| Harmonic {
                k: t.spring.k,
                r0: t.spring.rest_length,
            })
            .collect(),
        false => Vec::new(),
    };
    let layout = DataLayout {
        bond_kind: &types.kind,
        bond_types: types.types.len(),
        mass: cfg.mass,
        coeffs: &coeffs,
    };
    Deck {
        data: write_data_with(network, &title, &layout),
        input,
        scene: deck_scene(cfg, types),
    }
}

/// Whether the bonds are not all the scene's spring: the deck's data file then states each bond
/// type's spring (`Bond Coeffs`), as its script does.
fn needs_coeffs(cfg: &RunConfig, types: &BondTypes) -> bool {
    !(types.is_uniform() && types.types[0].spring == cfg.spring())
}

/// [`Deck::scene`]: `cfg` with `[break_stretch_by_type]` keyed by the deck's bond types and the
/// rest lengths those types' r0 (each rupture length r0 + lambda is then the same double).
fn deck_scene(cfg: &RunConfig, types: &BondTypes) -> RunConfig {
    if !needs_coeffs(cfg, types) {
        return cfg.clone();
    }
    let mut scene = cfg.clone();
    scene.rest_length = crate::scene::RestLength::Coeffs;
    scene.break_stretch_by_type = types
        .types
        .iter()
        .enumerate()
        .filter_map(|(t, ty)| {
            let lambda = cfg.break_stretch_of(*ty.file_types.first()?)?;
            (Some(lambda) != cfg.break_stretch).then_some((t as u64 + 1, lambda))
        })
        .collect();
    scene
}

/// The deck's lines for its bond types: `bond_coeff` per type, the ghost cutoff that
/// bond/break needs under MPI, one `fix bond/break` per type and the broken count they sum to.
fn bond_type_fields(cfg: &RunConfig, types: &BondTypes) -> Vec<(&'static str, String)> {
    let plain = !needs_coeffs(cfg, types);
    let coeffs = if plain {
        format!(
            "bond_coeff      1 {} {}   # K = {}: LAMMPS's harmonic energy is K (r - r0)^2",
            num(types.types[0].spring.k),
            num(types.types[0].spring.rest_length),
            if cfg.bond_coeff.is_some() {
                "bond_coeff"
            } else {
                "mu/2"
            }
        )
    } else {
        let mut s = String::from(
            "# E = K (r - r0)^2 per bond type (type, K, r0); from the data file's types:",
        );
        for (t, ty) in types.types.iter().enumerate() {
            let from: Vec<String> = ty.file_types.iter().map(u64::to_string).collect();
            let _ = write!(
                s,
                "\nbond_coeff      {} {} {}   # {}",
                t + 1,
                num(ty.spring.k),
                num(ty.spring.rest_length),
                from.join(" ")
            );
        }
        s
    };
    // Second neighbours across a node are at most two bonds at their rupture length.
    let longest = types
        .types
        .iter()
        .map(|t| t.break_length.unwrap_or(t.spring.rest_length))
        .fold(0.0, f64::max);
    let second = 2.0 * longest;
    let comm_cutoff = if second <= 2.06 { 2.5 } else { second + 0.5 };
    let (fixes, broken) = match types.break_lengths() {
        Some(lengths) if lengths.len() == 1 => (
            format!(
                "fix             5 all bond/break {} 1 {}",
                cfg.break_every,
                num(lengths[0])
            ),
            "f_5[2]".to_string(),
        ),
        Some(lengths) => {
            let fixes: Vec<String> = lengths
                .iter()
                .enumerate()
                .map(|(t, &l)| {
                    format!(
                        "fix             5_{} all bond/break {} {} {}",
                        t + 1,
                        cfg.break_every,
                        t + 1,
                        num(l)
                    )
                })
                .collect();
            let sum: Vec<String> = (1..=lengths.len()).map(|t| format!("f_5_{t}[2]")).collect();
            (fixes.join("\n"), sum.join("+"))
        }
        None => (String::new(), "0".to_string()),
    };
    // The bond dump records what breaks: from the first run on when bonds break in both.
    let bond_dump = format!(
        "compute         bl all property/local batom1 batom2\n\
         dump            bl all local {} ${{bondfile}} c_bl[1] c_bl[2]\n\
         dump_modify     bl format float %.0f",
        cfg.break_every
    );
    let (equilibration_breaking, equilibration_fixes, fixes, bond_dump) =
        match cfg.break_during_equilibration {
            false => (
                " (nothing breaks)".to_string(),
                String::new(),
                fixes,
                bond_dump,
            ),
            true => (
                ": bonds break from its first step on (break_during_equilibration)".to_string(),
                format!("{fixes}\n{bond_dump}\n"),
                "# (bond/break and the bond dump are defined before the equilibration)".to_string(),
                String::new(),
            ),
        };
    let (prelude, style) = match plain {
        true => (String::new(), "bond_style      harmonic".to_string()),
        false => (
            "bond_style      harmonic   # before read_data: the data file holds Bond Coeffs\n"
                .to_string(),
            "# (bond_style harmonic is set before read_data)".to_string(),
        ),
    };
    vec![
        ("data_prelude", prelude),
        ("bond_style", style),
        ("bond_coeffs", coeffs),
        (
            "comm_cutoff",
            num(comm_cutoff).trim_end_matches(".0").to_string(),
        ),
        ("second_neighbours", format!("{:.2}", second.max(2.06))),
        ("equilibration_breaking", equilibration_breaking),
        ("equilibration_fixes", equilibration_fixes),
        ("break_fixes", fixes),
        ("bond_dump", bond_dump),
        ("broken_count", broken),
    ]
}

/// The deck header's line that says which network it runs.
fn network_line(cfg: &RunConfig, network: &Network, origin: &NetworkOrigin) -> String {
    format!(
        "#   network: {} nodes, {} bonds ({})",
        network.n_nodes(),
        network.bonds.len(),
        origin.describe(cfg)
    )
}

/// Input template of the athermal quasi-static protocol on an unbreakable network: per strain
/// step a `change_box ... remap` and a FIRE `minimize` to the scene's force tolerance, as
/// [`crate::protocol::aqs`] does natively.
pub const AQS_TEMPLATE: &str = include_str!("../../lammps_inputs/aqs.in");

/// The AQS deck of `cfg` on `network`; with rupture there is none ([`DeckError::QuasistaticRupture`]).
fn render_aqs(
    cfg: &RunConfig,
    settings: &Quasistatic,
    network: &Network,
    origin: &NetworkOrigin,
) -> Result<Deck, DeckError> {
    if cfg.break_stretch.is_some() {
        return Err(DeckError::QuasistaticRupture);
    }
    let types = BondTypes::of(cfg, network)?;
    let fire = Fire::new(0, cfg.mass, types.stiffest(), settings.force_tolerance);
    let steps = settings.steps(cfg.max_strain);
    // Bonds grow at most about as the box does: the ghost cutoff covers the longest rest length
    // at the last strain with room to spare.
    let longest = types
        .types
        .iter()
        .map(|t| t.spring.rest_length)
        .fold(0.0, f64::max);
    let comm_cutoff = ((1.0 + cfg.max_strain) * longest + 1.0).max(2.5);
    let mut header = String::from("#\n# Scene (reduced LJ units; l0 = m = 1):\n");
    let _ = writeln!(header, "{}", network_line(cfg, network, origin));
    let _ = writeln!(
        header,
        "#   mu = {} (the stress unit), T* = 0, unbreakable springs",
        cfg.mu
    );
    let _ = writeln!(
        header,
        "#   {steps} strain steps of {} along y (x fixed) to strain {}, FIRE to a largest force \
         of {}",
        settings.strain_step,
        cfg.max_strain,
        num(settings.force_tolerance)
    );
    let _ = write!(
        header,
        "#   written by springnet {}",
        env!("CARGO_PKG_VERSION")
    );
    let mut fields = vec![
        ("header", header),
        ("fire_dt", num(fire.first_step())),
        ("ftol", num(settings.force_tolerance)),
        (
            "max_iterations",
            crate::protocol::fire::MAX_ITERATIONS.to_string(),
        ),
        ("comm_cutoff", num(comm_cutoff)),
        ("steps", steps.to_string()),
        ("strain_step", num(settings.strain_step)),
    ];
    fields.extend(bond_type_fields(cfg, &types));
    let input = fill(AQS_TEMPLATE, &fields);
    Ok(deck_with_input(cfg, network, &types, origin, input))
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
