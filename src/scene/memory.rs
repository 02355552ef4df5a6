//! Whether a lattice fits this machine: the estimated memory of one run against what
//! /proc/meminfo says is still available, and the 32-bit node index.

use super::error::SceneError;

/// Estimated peak memory of one native run on an L x L lattice at bond probability p (bytes):
/// the node columns, the network it is built from, the bond list and the lattice kernel's slots,
/// with the run's scratch (measured: 124-141 B per node at p = 0.65 from L = 512, docs/performance.md)
/// and a margin for the output buffers.
pub fn estimated_run_bytes(size: usize, p: f64) -> f64 {
    let nodes = size as f64 * size as f64;
    let bonds = 3.0 * p * nodes;
    const PER_NODE: f64 = 160.0;
    const PER_BOND: f64 = 40.0;
    const FIXED: f64 = 64e6;
    nodes * PER_NODE + bonds * PER_BOND + FIXED
}

/// What this machine can still give a process (bytes): MemAvailable plus SwapFree of
/// /proc/meminfo; `None` where that cannot be read.
pub fn available_memory() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let field = |name: &str| {
        text.lines()
            .find(|l| l.starts_with(name))
            .and_then(|l| l.split_whitespace().nth(1))
            .and_then(|v| v.parse::<f64>().ok())
    };
    Some((field("MemAvailable:")? + field("SwapFree:").unwrap_or(0.0)) * 1024.0)
}

/// Refuses a lattice that cannot fit: more nodes than the 32-bit node index holds, or more
/// memory than `available` (bytes; `None`: not known, only the index limit applies).
pub fn check_lattice_fits(size: usize, p: f64, available: Option<f64>) -> Result<(), SceneError> {
    let nodes = size as u128 * size as u128;
    let needed = estimated_run_bytes(size, p);
    if nodes > u32::MAX as u128 {
        return Err(SceneError::Memory {
            size,
            nodes,
            needed,
            available: available.unwrap_or(f64::NAN),
        });
    }
    match available {
        Some(available) if needed > available => Err(SceneError::Memory {
            size,
            nodes,
            needed,
            available,
        }),
        _ => Ok(()),
    }
}
