//! The driver's check that a run is still physical, at every trace row: finite state, no bond
//! longer than half the box, no node jumping further than its physical reach between two
//! neighbour-list builds. A failed check is [`RunError::Unstable`].

use super::engine::Engine;
use super::outcome::RunError;
use crate::integrate::Integrator;
use crate::noise::{IsSilent, Noise};
use crate::scene::RunConfig;

/// What [`check_stable`] holds a run to: the integrator's stability limit on dt (for the
/// message) and the largest move between two neighbour-list builds ([`jump_limit`]).
#[derive(Clone, Copy)]
pub(crate) struct Limits {
    pub(crate) dt: f64,
    pub(crate) jump: f64,
}

/// The largest move of a node between two neighbour-list builds that the jump detector lets
/// pass (length): the furthest of one rest length and two physical reaches, each a speed
/// travelled straight for the builds' `delay` + 1 steps.
/// - Thermal motion (a hot, floppy network on a large step: T* = 1e-2 at dt = 0.02): 8 thermal
///   speeds sqrt(kT / m). Friction and springs keep a stable node well inside that; it is
///   passed with probability about exp(-32) per node and window.
/// - Rupture (a large lambda on a large step: lambda = 0.3 at dt = 0.02): a bond that snaps
///   frees its stored energy mu lambda^2 / 2, and a node whose six bonds all snap can take at
///   most six of them, a speed of sqrt(6 mu / m) lambda (9.5 l0 / tau for one bond at 0.3).
///   Such a node, freed at the end of an avalanche, flies; it is not unstable.
///
/// On the paper's scheme (dt = 0.001) and on the fast path at lambda = 0.03 and T* <= 1e-4 both
/// reaches are below one rest length.
///
/// `stiffest` is the largest spring constant 2 K of the network's bonds (the scene's mu on a
/// generated lattice) and `stretch` the largest rupture stretch lambda of its bond types (`None`
/// when nothing breaks).
pub(crate) fn jump_limit(cfg: &RunConfig, delay: u64, stiffest: f64, stretch: Option<f64>) -> f64 {
    let window = (delay + 1) as f64 * cfg.dt;
    let thermal_speed = (cfg.kt() / cfg.mass).sqrt();
    let rupture_speed = stretch.map_or(0.0, |lambda| (6.0 * stiffest / cfg.mass).sqrt() * lambda);
    (8.0 * thermal_speed * window)
        .max(rupture_speed * window)
        .max(crate::units::REST_LENGTH)
}

/// Whether the run is still physical after `step` (at `strain`), with `temperature` the
/// engine's kinetic temperature of that step (the trace row's, not computed again).
pub(crate) fn check_stable<N: Noise + IsSilent, I: Integrator>(
    engine: &Engine<N, I>,
    step: u64,
    strain: f64,
    temperature: f64,
    limits: Limits,
) -> Result<(), RunError> {
    let t = engine.tally;
    let half_box = 0.5 * engine.cell.len[0].min(engine.cell.len[1]);
    let max_length = t.max_length_sq.sqrt();
    let finite = t.energy.is_finite() && t.virial_yy.is_finite() && temperature.is_finite();
    let why = if !finite {
        "positions or velocities are no longer finite"
    } else if max_length > half_box {
        "a bond is longer than half the box"
    } else if engine
        .rebuild
        .largest_move_sq(&engine.nodes, &engine.threads)
        > limits.jump * limits.jump
    {
        // Stable dynamics move a node less than the skin (0.3) between list rebuilds (hot
        // ones: less than the thermal reach); an unstable map can stay bounded (springs
        // folding through each other) but jumps.
        "a node jumped further than one rest length (and its thermal and rupture reach) within a \
            few steps"
    } else {
        return Ok(());
    };
    Err(RunError::Unstable {
        step,
        strain,
        max_length,
        why,
        limit: limits.dt,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::Scene;

    #[test]
    fn the_jump_limit_is_one_rest_length_unless_thermal_motion_reaches_further() {
        let mut cfg = Scene::default_scene().validate().unwrap();
        let at = |cfg: &mut RunConfig, tstar: f64, dt: f64| {
            (cfg.tstar, cfg.dt) = (tstar, dt);
            jump_limit(cfg, 10, cfg.mu, cfg.break_stretch)
        };
        // The paper's scheme at any T* of the paper, the fast path up to T* = 1e-4: one l0.
        assert_eq!(at(&mut cfg, 1e-2, 0.001), 1.0);
        assert_eq!(at(&mut cfg, 1e-4, 0.02), 1.0);
        // The fast path at T* = 1e-2: kT = 10, 8 sqrt(10) x 11 x 0.02 = 5.57 l0.
        approx::assert_relative_eq!(
            at(&mut cfg, 1e-2, 0.02),
            8.0 * 10f64.sqrt() * 0.22,
            max_relative = 1e-12
        );
        // Rupture at lambda = 0.3 on the fast path, cold: sqrt(6000) x 0.3 x 0.22 = 5.11 l0;
        // at the default lambda = 0.03 it stays one l0, and an unbreakable scene has none.
        cfg.break_stretch = Some(0.3);
        approx::assert_relative_eq!(
            at(&mut cfg, 1e-8, 0.02),
            6000f64.sqrt() * 0.3 * 0.22,
            max_relative = 1e-12
        );
        assert_eq!(at(&mut cfg, 1e-8, 0.001), 1.0);
        cfg.break_stretch = Some(0.03);
        assert_eq!(at(&mut cfg, 1e-4, 0.02), 1.0);
        cfg.break_stretch = None;
        assert_eq!(at(&mut cfg, 1e-8, 0.02), 1.0);
    }
}
