//! Hostile input to the real binary: malformed LAMMPS data files (the corpus in `tests/hostile/`,
//! plus a 100 MB file made here), malformed scene files, bad flag values and lattices too large to
//! fit. Every case must exit 2 with a message naming the file and line (or the flag), never
//! panic, and write nothing: the --out folder is not created.

mod support;

use std::path::{Path, PathBuf};

/// A quick scene around any network file.
const QUICK: &[&str] = &[
    "--erate",
    "0.01",
    "--max-strain",
    "0.01",
    "--equilibrate",
    "0.1",
    "--quiet",
];

fn corpus(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/hostile")
        .join(name)
}

/// Runs `springnet run ARGS --out DIR` and returns the problems (empty when the case behaves).
fn check(case: &str, args: &[String], fragment: &str, out_root: &Path) -> Vec<String> {
    let out = out_root.join(format!("out-{case}"));
    let o = support::command()
        .arg("run")
        .args(args)
        .arg("--out")
        .arg(&out)
        .output()
        .expect("springnet runs");
    let stderr = String::from_utf8_lossy(&o.stderr);
    let mut problems = Vec::new();
    if o.status.code() != Some(2) {
        problems.push(format!("exit {:?}, expected 2", o.status.code()));
    }
    if !stderr.contains(fragment) {
        problems.push(format!("expected '{fragment}' in the message"));
    }
    if stderr.contains("panicked") {
        problems.push("panicked".into());
    }
    if out.exists() {
        problems.push(format!("created {}", out.display()));
    }
    if problems.is_empty() {
        return problems;
    }
    vec![format!(
        "{case}: {}; stderr: {}",
        problems.join(", "),
        stderr.trim()
    )]
}

fn assert_all(failures: Vec<String>) {
    assert!(
        failures.is_empty(),
        "{} case(s) misbehave:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

/// Each corpus file and the fragment its error must contain (file:line where a line is at fault).
const DATA_CASES: &[(&str, &str)] = &[
    ("empty", "empty.data:1: empty file"),
    ("blank", "blank.data:1: empty file"),
    (
        "truncated_section",
        "the header says 3 atoms, the Atoms section has 2",
    ),
    (
        "truncated_mid_line",
        "truncated_mid_line.data:15: an Atoms line (atom_style bond) has 6 or 9 fields",
    ),
    (
        "too_many_atoms",
        "too_many_atoms.data:16: more lines than the 2",
    ),
    ("too_few_bonds", "the header says 3 bonds, the file has 2"),
    (
        "no_atoms_section",
        "no_atoms_section.data:16: no Atoms section",
    ),
    (
        "no_atom_count",
        "no_atom_count.data:11: the header has no 'N atoms' line",
    ),
    (
        "no_y_bounds",
        "no_y_bounds.data:11: the header has no 'ylo yhi' line",
    ),
    (
        "non_numeric_x",
        "non_numeric_x.data:15: 'two' is not a number (x)",
    ),
    (
        "non_numeric_count",
        "non_numeric_count.data:3: 'three' is not a whole number of atoms",
    ),
    (
        "negative_count",
        "negative_count.data:3: '-3' is not a whole number of atoms",
    ),
    (
        "bond_to_unknown_atom",
        "bond_to_unknown_atom.data:21: bond 2 names atom 9",
    ),
    (
        "bond_to_itself",
        "bond_to_itself.data:21: bond from atom 2 to itself",
    ),
    (
        "duplicate_atom_id",
        "duplicate_atom_id.data:15: atom id 1 appears twice",
    ),
    (
        "duplicate_bond_id",
        "duplicate_bond_id.data:21: bond id 1 appears twice",
    ),
    (
        "pair_bonded_twice",
        "pair_bonded_twice.data:21: bond 2 joins atoms 2 and 1, which bond 1 joins already",
    ),
    (
        "atom_outside_box",
        "atom_outside_box.data:16: atom 3 at y = 100 lies more than a box length outside",
    ),
    (
        "huge_coordinate",
        "huge_coordinate.data:15: x = 1e300 is not a usable finite value",
    ),
    (
        "nan_coordinate",
        "nan_coordinate.data:15: x = nan is not a usable finite value",
    ),
    (
        "huge_count",
        "huge_count.data:3: '99999999999999999999999' is not a whole number of atoms",
    ),
    (
        "count_beyond_limit",
        "count_beyond_limit.data:3: 1099511627776 atoms is more than this tool supports",
    ),
    (
        "huge_atom_id",
        "huge_atom_id.data:15: '18446744073709551615' is not a valid atom id",
    ),
    ("nonzero_z", "nonzero_z.data:14: z = 0.5: the network is 2D"),
    (
        "bonds_line_short",
        "bonds_line_short.data:20: a Bonds line has 4 fields",
    ),
    (
        "second_bond_type",
        "second_bond_type.data:20: bond type '2'",
    ),
    (
        "bond_longer_than_half_box",
        "bond_longer_than_half_box.data:21: bond 2 (1-3) is longer than half the box",
    ),
    (
        "triclinic",
        "triclinic.data:11: tilted (triclinic) boxes are not supported",
    ),
    ("inverted_box", "inverted_box.data:8: box bounds 4 0"),
    (
        "angles_section",
        "angles_section.data:23: unsupported section 'Angles'",
    ),
    (
        "second_atoms_section",
        "second_atoms_section.data:23: a second Atoms section",
    ),
    (
        "masses_differ",
        "masses_differ.data:15: atom type 2 has mass 2, atom type 1 mass 1",
    ),
    (
        "mass_not_positive",
        "mass_not_positive.data:14: mass -1: must be finite and > 0",
    ),
    (
        "unknown_header",
        "unknown_header.data:5: unknown header line '1 atom kinds'",
    ),
    (
        "atom_style_full",
        "atom_style_full.data:12: Atoms section of style 'full'",
    ),
    (
        "binary_garbage",
        "binary_garbage.data:1: not a text file (invalid UTF-8)",
    ),
    ("nul_bytes", "nul_bytes.data:16: binary data (NUL byte)"),
    ("latin1", "latin1.data:1: not a text file (invalid UTF-8)"),
];

#[test]
fn the_valid_corpus_base_runs() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("valid");
    let o = support::command()
        .args(["run", "--network"])
        .arg(corpus("valid.data"))
        .args(QUICK)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn every_corpus_file_is_listed() {
    let listed: std::collections::BTreeSet<String> = DATA_CASES
        .iter()
        .map(|(n, _)| format!("{n}.data"))
        .chain(["valid.data".to_string()])
        .collect();
    let present: std::collections::BTreeSet<String> = std::fs::read_dir(corpus(""))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(
        listed, present,
        "tests/hostile/ and DATA_CASES must list the same files"
    );
}

#[test]
fn malformed_data_files_exit_2_naming_file_and_line() {
    let tmp = tempfile::tempdir().unwrap();
    let mut failures = Vec::new();
    for (name, fragment) in DATA_CASES {
        let mut args = vec![
            "--network".to_string(),
            corpus(&format!("{name}.data")).display().to_string(),
        ];
        args.extend(QUICK.iter().map(|s| s.to_string()));
        failures.extend(check(name, &args, fragment, tmp.path()));
    }
    assert_all(failures);
}

#[test]
fn a_100_mb_data_file_is_refused_with_its_line() {
    use std::io::Write;
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("huge.data");
    let base = std::fs::read_to_string(corpus("valid.data")).unwrap();
    let header: String = base.lines().take(13).map(|l| format!("{l}\n")).collect();
    let mut f = std::io::BufWriter::new(std::fs::File::create(&path).unwrap());
    f.write_all(header.as_bytes()).unwrap();
    let mut k = 0u64;
    let mut written = header.len() as u64;
    while written < 100 << 20 {
        let line = format!("{} 1 1 {}.25 1.5 0.0\n", k + 1, k % 3);
        f.write_all(line.as_bytes()).unwrap();
        written += line.len() as u64;
        k += 1;
    }
    drop(f);
    let mut args = vec!["--network".to_string(), path.display().to_string()];
    args.extend(QUICK.iter().map(|s| s.to_string()));
    // The header promises 3 atoms; line 17 is the fourth.
    assert_all(check(
        "100 MB",
        &args,
        "huge.data:17: more lines than the 3",
        tmp.path(),
    ));
}

#[test]
fn unreadable_network_paths_exit_2() {
    let tmp = tempfile::tempdir().unwrap();
    let mut failures = Vec::new();
    for (case, path, fragment) in [
        (
            "missing file",
            tmp.path().join("nope.data"),
            "nope.data: cannot read the data file",
        ),
        ("directory", tmp.path().to_path_buf(), "is a directory"),
    ] {
        let mut args = vec!["--network".to_string(), path.display().to_string()];
        args.extend(QUICK.iter().map(|s| s.to_string()));
        failures.extend(check(case, &args, fragment, tmp.path()));
    }
    assert_all(failures);
}

#[test]
fn malformed_scene_files_exit_2_naming_file_and_line() {
    let tmp = tempfile::tempdir().unwrap();
    let cases: &[(&str, &[u8], &str)] = &[
        ("syntax", b"size = 16\np = \n", "syntax.toml:2:"),
        (
            "unknown_key",
            b"size = 16\nbogus = 3\n",
            "unknown_key.toml:2: unknown field `bogus`",
        ),
        ("wrong_type", b"size = \"big\"\n", "wrong_type.toml:1:"),
        ("negative_size", b"size = -16\n", "negative_size.toml:1:"),
        (
            "bad_noise",
            b"noise = \"loud\"\n",
            "bad_noise.toml:1: unknown variant `loud`",
        ),
        (
            "binary",
            b"\xff\xfe\x00size",
            "binary.toml:0: cannot read the scene file",
        ),
        (
            "bad_value",
            b"size = 7\n",
            "--size 7: the periodic triangular lattice needs an even L",
        ),
        (
            "huge_number",
            b"max_strain = 1e400\n",
            "huge_number.toml:1:",
        ),
    ];
    let mut failures = Vec::new();
    for (name, text, fragment) in cases {
        let path = tmp.path().join(format!("{name}.toml"));
        std::fs::write(&path, text).unwrap();
        let args = vec![
            "--scene".to_string(),
            path.display().to_string(),
            "--quiet".into(),
        ];
        failures.extend(check(name, &args, fragment, tmp.path()));
    }
    let missing = vec![
        "--scene".to_string(),
        tmp.path().join("absent.toml").display().to_string(),
    ];
    failures.extend(check(
        "missing scene",
        &missing,
        "absent.toml:0: cannot read the scene file",
        tmp.path(),
    ));
    assert_all(failures);
}

#[test]
fn bad_flag_values_exit_2_naming_the_flag() {
    let tmp = tempfile::tempdir().unwrap();
    let cases: &[(&[&str], &str)] = &[
        (&["--size", "7"], "--size 7"),
        (&["--size", "abc"], "'--size <L>'"),
        (&["--size", "-4"], "'--size <L>'"),
        (&["--p", "1.5"], "--p 1.5"),
        (&["--p", "nan"], "--p NaN"),
        (&["--tstar", "-1e-4"], "--tstar -0.0001"),
        (&["--tstar", "inf"], "--tstar inf"),
        (&["--dt", "0"], "--dt 0"),
        (&["--dt", "0.05"], "--dt 0.05: above the stability limit"),
        (&["--erate", "-0.001"], "--erate -0.001"),
        (&["--max-strain", "1e400"], "--max-strain inf"),
        (&["--equilibrate", "-5"], "--equilibrate -5"),
        (&["--thermo", "0"], "--thermo 0"),
        (&["--break-every", "0"], "--break-every 0"),
        (&["--noise-seed", "0"], "--noise-seed 0"),
        (&["--noise", "loud"], "'--noise <NOISE>'"),
        (&["--threads", "0"], "--threads 0"),
        (&["--mu", "-1000"], "--mu -1000"),
        (&["--damp", "0"], "--damp 0"),
        (&["--lambda", "0"], "--lambda 0"),
        (&["--checkpoint-every", "-1"], "--checkpoint-every -1"),
        (&["--seed", "-1"], "'--seed <N>'"),
        (
            &["--break-during-equilibration", "--unbreakable"],
            "--break-during-equilibration true: a scene without rupture",
        ),
        (
            &["--break-during-equilibration", "--equilibrate", "0.15"],
            "--equilibrate 0.15 (150 steps; rupture checks every 100",
        ),
    ];
    let mut failures = Vec::new();
    for (k, (flags, fragment)) in cases.iter().enumerate() {
        let mut args: Vec<String> = flags.iter().map(|s| s.to_string()).collect();
        if !flags.contains(&"--size") {
            args.extend(["--size".to_string(), "16".to_string()]);
        }
        args.push("--quiet".into());
        failures.extend(check(
            &format!("flag case {k} {flags:?}"),
            &args,
            fragment,
            tmp.path(),
        ));
    }
    assert_all(failures);
}

#[test]
fn a_lattice_that_cannot_fit_exits_2_with_the_estimate_and_writes_nothing_in_every_command() {
    let tmp = tempfile::tempdir().unwrap();
    // 1e12 nodes (beyond the 32-bit node index) and 3.6e9 nodes (hundreds of GB): both refused
    // before anything is allocated.
    for size in ["1000000", "60000"] {
        for command in ["run", "deck", "lammps"] {
            let out = tmp.path().join(format!("{command}-{size}"));
            let o = support::command()
                .args([command, "--size", size, "--quiet", "--out"])
                .arg(&out)
                .output()
                .expect("springnet runs");
            let stderr = String::from_utf8_lossy(&o.stderr);
            assert_eq!(
                o.status.code(),
                Some(2),
                "{command} --size {size}: {stderr}"
            );
            assert!(
                stderr.contains("GB of memory") && stderr.contains(&format!("--size {size}")),
                "{command} --size {size}: {stderr}"
            );
            assert!(
                !stderr.contains("panicked") && !out.exists(),
                "{command} --size {size}: {stderr}"
            );
        }
    }
}

#[test]
fn an_out_folder_that_cannot_be_made_exits_2_naming_it_and_its_cause_once() {
    let tmp = tempfile::tempdir().unwrap();
    let blocker = tmp.path().join("a_file");
    std::fs::write(&blocker, "not a folder").unwrap();
    let out = blocker.join("out");
    let scene = ["--size", "8", "--max-strain", "0.01", "--equilibrate", "0"];
    let commands: [(&str, &[&str]); 6] = [
        ("deck", &["--size", "8"]),
        ("run", &scene),
        ("sweep", &scene),
        ("crosscheck", &scene),
        ("accuracy", &scene),
        (
            "modulus",
            &[
                "--size",
                "8",
                "--p",
                "0.9",
                "--tstar",
                "1e-4",
                "--average",
                "0.1",
            ],
        ),
    ];
    let mut failures = Vec::new();
    for (command, args) in commands {
        let o = support::command()
            .arg(command)
            .args(args)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&o.stderr);
        if o.status.code() != Some(2)
            || !stderr.contains(&*blocker.to_string_lossy())
            || stderr.matches("Not a directory").count() != 1
            || stderr.contains("panicked")
        {
            failures.push(format!(
                "{command}: exit {:?}: {}",
                o.status.code(),
                stderr.trim()
            ));
        }
    }
    assert!(std::fs::read_to_string(&blocker).unwrap() == "not a folder");
    assert_all(failures);
}
