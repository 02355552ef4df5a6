//! The LAMMPS data-file reader on arbitrary bytes: it must never panic, every error must name the
//! file (and line), and whatever it accepts must survive the writer and the reader again
//! unchanged. Seed corpus: `tests/hostile/*.data` (copy them into `fuzz/corpus/data_file/`).
#![no_main]

use libfuzzer_sys::fuzz_target;
use springnet::lammps::data::{parse_data, write_data};

fuzz_target!(|bytes: &[u8]| {
    match parse_data(bytes, "fuzz.data") {
        Err(e) => assert!(e.to_string().starts_with("fuzz.data:"), "{e}"),
        Ok(net) => {
            let again = parse_data(write_data(&net, "again").as_bytes(), "again.data")
                .unwrap_or_else(|e| panic!("an accepted network does not read back: {e}"));
            assert_eq!(again.x, net.x);
            assert_eq!(again.y, net.y);
            assert_eq!(again.vx, net.vx);
            assert_eq!(again.vy, net.vy);
            assert_eq!(again.tags, net.tags);
            assert_eq!(again.bonds, net.bonds);
            assert_eq!(again.cell, net.cell);
        }
    }
});
