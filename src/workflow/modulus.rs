//! The linear protocol's point as `springnet modulus` sets it up: the scene and network held to
//! the protocol (the scene's own spring and mass, at least one network, something to average).

use super::run::Prepared;
use crate::network::Network;
use crate::protocol::modulus::{check_scene_physics, ModulusProtocol, ModulusTimes};
use crate::scene::RunConfig;

/// A modulus point's scene, protocol and network, checked.
pub struct ModulusSpec {
    /// The scene, its equilibration that of the protocol.
    pub base: RunConfig,
    /// The protocol in steps.
    pub protocol: ModulusProtocol,
    /// The data file's network, when the point is one network read from a file.
    pub network_file: Option<Network>,
}

/// Holds `prepared` (an unbreakable scene and its network) to the linear protocol of `times`
/// over `seeds` networks (one for a data file), sampled every `sample_every` steps when given
/// (else every `times.sample_interval_tau`). Errors are bad input and name the flag.
pub fn modulus_spec(
    prepared: Prepared,
    times: &ModulusTimes,
    sample_every: Option<u64>,
    seeds: u64,
) -> anyhow::Result<ModulusSpec> {
    let Prepared {
        cfg: mut base,
        network,
        file,
        ..
    } = prepared;
    check_scene_physics(&base, &network)?;
    if seeds == 0 || (file.is_some() && seeds > 1) {
        anyhow::bail!(
            "--seeds {seeds}: give at least 1, and only 1 with --network (a data file is one \
             network)"
        );
    }
    times.check()?;
    let mut protocol = times.protocol(base.dt);
    if let Some(n) = sample_every {
        protocol.sample_every = n.max(1);
    }
    if protocol.average_steps < protocol.sample_every {
        anyhow::bail!(
            "--average {} tau is shorter than one sample interval ({} steps of dt = {}): nothing \
             would be averaged; give a longer --average or a shorter --sample-interval",
            times.average_tau,
            protocol.sample_every,
            base.dt
        );
    }
    base.equilibrate_steps = protocol.equilibrate_steps;
    Ok(ModulusSpec {
        base,
        protocol,
        network_file: file.is_some().then_some(network),
    })
}
