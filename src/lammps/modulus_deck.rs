//! The LAMMPS deck of the linear-modulus protocol (`lammps_inputs/modulus.in`) on a pruned
//! network: the same two held strains as [`crate::protocol::modulus`], with LAMMPS averaging the
//! stress (`fix ave/time`) and the unwrapped positions (`fix ave/atom`).

use super::data::write_data;
use super::deck::{common_fields, fill, num, Deck, DeckError};
use crate::network::Network;
use crate::protocol::modulus::ModulusProtocol;
use crate::scene::RunConfig;

/// Input template of the modulus protocol.
pub const MODULUS_TEMPLATE: &str = include_str!("../../lammps_inputs/modulus.in");

/// The deck of the modulus protocol for `cfg` on the already pruned network `pruned`.
pub fn render_modulus(
    cfg: &RunConfig,
    pruned: &Network,
    protocol: &ModulusProtocol,
) -> Result<Deck, DeckError> {
    let header = format!(
        "#\n# Scene: pruned network of {} nodes and {} bonds (L = {}, p = {}, seed {}); T* = {} \
            -> kT = {};\n#   mu = {}, damp = {} tau, dt = {} tau; {} + {} steps at each strain, \
            noise seed {}\n#   written by springnet {}",
        pruned.n_nodes(),
        pruned.bonds.len(),
        cfg.size,
        cfg.p,
        cfg.seed,
        cfg.tstar,
        num(cfg.kt()),
        cfg.mu,
        cfg.damp,
        cfg.dt,
        protocol.equilibrate_steps,
        protocol.average_steps,
        cfg.noise_seed,
        env!("CARGO_PKG_VERSION")
    );
    let every = protocol.sample_every.max(1);
    let samples = (protocol.average_steps / every).max(1);
    let mut fields = common_fields(cfg)?;
    fields.extend([
        ("header", header),
        (
            "thermo_screen",
            (protocol.average_steps / 20).max(1).to_string(),
        ),
        // `run 0` (no equilibration) is only the setup, as the native protocol does.
        ("equilibrate_steps", protocol.equilibrate_steps.to_string()),
        ("average_steps", (samples * every).to_string()),
        ("sample_every", every.to_string()),
        ("samples", samples.to_string()),
        ("scale", num(1.0 + protocol.strain)),
        ("strain", num(protocol.strain)),
        ("mu", num(cfg.mu)),
    ]);
    let input = fill(MODULUS_TEMPLATE, &fields);
    let title = format!(
        "springnet pruned network: L = {}, p = {}, seed {} (atom_style bond)",
        cfg.size, cfg.p, cfg.seed
    );
    Ok(Deck {
        data: write_data(pruned, &title),
        input,
        scene: cfg.clone(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::protocol::modulus::pruned_network;
    use crate::scene::Scene;

    #[test]
    fn every_field_is_filled_and_the_network_is_the_pruned_one() {
        let cfg = Scene {
            size: Some(8),
            p: Some(0.8),
            ..Scene::default()
        }
        .validate()
        .unwrap();
        let pruned = pruned_network(&Network::triangular(8, 0.8, 1).unwrap());
        let protocol = ModulusProtocol {
            equilibrate_steps: 100,
            average_steps: 1000,
            strain: 0.015,
            sample_every: 10,
        };
        let deck = render_modulus(&cfg, &pruned, &protocol).unwrap();
        assert!(!deck.input.contains("{{"), "{}", deck.input);
        assert!(deck
            .input
            .contains("change_box      all y scale 1.015 remap"));
        assert!(deck
            .input
            .contains("fix             s0 all ave/time 10 100 1000 c_pp[2]"));
        assert!(deck.data.contains(&format!("{} atoms", pruned.n_nodes())));
    }
}
