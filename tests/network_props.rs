//! Property tests of the library over random lattices and dilutions: the generator's invariants
//! (binomial bond count, degrees, rest lengths under the minimum image, positions in the box,
//! determinism) and the data-file writer/reader round trip; the reader never panics on mangled
//! input.

use proptest::prelude::*;
use springnet::lammps::data::{parse_data, write_data};
use springnet::network::Network;

fn lattice() -> impl Strategy<Value = (usize, f64, u64)> {
    (
        (2usize..=16).prop_map(|h| 2 * h),
        0.0f64..=1.0,
        any::<u64>(),
    )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn bond_count_is_within_six_binomial_deviations((size, p, seed) in lattice()) {
        let net = Network::triangular(size, p, seed).unwrap();
        let candidates = 3.0 * (size * size) as f64;
        let (mean, sd) = (candidates * p, (candidates * p * (1.0 - p)).sqrt());
        let count = net.bonds.len() as f64;
        prop_assert!((count - mean).abs() <= 6.0 * sd + 1e-9, "{count} bonds, expected {mean} +- {sd}");
        prop_assert!(count <= candidates);
    }

    #[test]
    fn degrees_are_at_most_six_and_sum_to_twice_the_bonds((size, p, seed) in lattice()) {
        let net = Network::triangular(size, p, seed).unwrap();
        let degrees = net.degrees();
        prop_assert!(degrees.iter().all(|&d| d <= 6));
        prop_assert_eq!(degrees.iter().map(|&d| d as usize).sum::<usize>(), 2 * net.bonds.len());
        if p == 1.0 {
            prop_assert!(degrees.iter().all(|&d| d == 6));
        }
    }

    #[test]
    fn every_bond_has_rest_length_one_under_the_minimum_image((size, p, seed) in lattice()) {
        let net = Network::triangular(size, p, seed).unwrap();
        for b in &net.bonds {
            let (i, j) = (b.i as usize, b.j as usize);
            prop_assert_ne!(i, j);
            let (dx, dy) = net.cell.displacement(net.x[i], net.y[i], net.x[j], net.y[j]);
            prop_assert!(((dx * dx + dy * dy).sqrt() - 1.0).abs() < 1e-12, "bond {} has length {}", b.id, (dx * dx + dy * dy).sqrt());
        }
    }

    #[test]
    fn nodes_lie_in_the_periodic_box_and_bonds_are_distinct((size, p, seed) in lattice()) {
        let net = Network::triangular(size, p, seed).unwrap();
        let c = &net.cell;
        prop_assert!(net.x.iter().all(|&x| x >= c.lo[0] && x < c.hi[0]));
        prop_assert!(net.y.iter().all(|&y| y >= c.lo[1] && y < c.hi[1]));
        let mut pairs: Vec<(u32, u32)> = net.bonds.iter().map(|b| (b.i.min(b.j), b.i.max(b.j))).collect();
        pairs.sort_unstable();
        let before = pairs.len();
        pairs.dedup();
        prop_assert_eq!(before, pairs.len(), "a pair of nodes is bonded twice");
        let mut ids: Vec<u64> = net.bonds.iter().map(|b| b.id).collect();
        ids.sort_unstable();
        ids.dedup();
        prop_assert_eq!(ids.len(), net.bonds.len(), "bond ids repeat");
    }

    #[test]
    fn the_same_seed_gives_the_same_network((size, p, seed) in lattice()) {
        let (a, b) = (Network::triangular(size, p, seed).unwrap(), Network::triangular(size, p, seed).unwrap());
        prop_assert_eq!(&a.bonds, &b.bonds);
        prop_assert_eq!(&a.x, &b.x);
        prop_assert_eq!(&a.y, &b.y);
    }

    #[test]
    fn data_files_round_trip_exactly((size, p, seed) in lattice(), v in proptest::collection::vec(-10.0f64..10.0, 2)) {
        let mut net = Network::triangular(size, p, seed).unwrap();
        // Velocities too, so the Velocities section is exercised.
        for k in 0..net.n_nodes() {
            net.vx[k] = v[0] * (k as f64).sin();
            net.vy[k] = v[1] / (1.0 + k as f64);
        }
        let back = parse_data(write_data(&net, "round trip").as_bytes(), "t.data").unwrap().network;
        prop_assert_eq!(&back.x, &net.x);
        prop_assert_eq!(&back.y, &net.y);
        prop_assert_eq!(&back.vx, &net.vx);
        prop_assert_eq!(&back.vy, &net.vy);
        prop_assert_eq!(&back.tags, &net.tags);
        prop_assert_eq!(&back.bonds, &net.bonds);
        prop_assert_eq!(&back.cell, &net.cell);
    }

    #[test]
    fn the_reader_never_panics_on_arbitrary_bytes(bytes in proptest::collection::vec(any::<u8>(), 0..2000)) {
        let _ = parse_data(&bytes, "arbitrary.data");
    }

    #[test]
    fn the_reader_never_panics_on_mangled_data_files(cuts in proptest::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 1..8)) {
        let net = Network::triangular(4, 0.7, 3).unwrap();
        let mut bytes = write_data(&net, "mangled").into_bytes();
        for (at, byte) in cuts {
            let k = at.index(bytes.len());
            match byte % 3 {
                0 => bytes[k] = b"0123456789 -.e\n#x"[byte as usize % 17],
                1 => { bytes.remove(k); }
                _ => bytes.insert(k, byte),
            }
        }
        if let Err(e) = parse_data(&bytes, "mangled.data") {
            prop_assert!(e.to_string().starts_with("mangled.data:"), "{e}");
        }
    }
}
