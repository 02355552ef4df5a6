//! The library's structure, read from its source (no build of anything): every module imports
//! only the modules below it in the order that src/lib.rs states, and no two files import each
//! other, directly or through others. A parent module's re-exports of its own children (`pub
//! use child::Item` in a mod.rs) are its face, not a dependency; `#[cfg(test)]` code and
//! comments are left out.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The library's top-level modules, lowest first: each may use only those before it.
const LAYERS: [&str; 17] = [
    "units",
    "cell",
    "simd",
    "parallel",
    "noise",
    "network",
    "forces",
    "observe",
    "integrate",
    "scene",
    "protocol",
    "rundir",
    "lammps",
    "compare",
    "study",
    "figures",
    "workflow",
];

fn src() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
}

/// Every library source file with its module path (`protocol::fracture`; a folder's mod.rs is
/// the folder's module). The binary (main.rs, cli/) is not the library.
fn library_files() -> Vec<(PathBuf, Vec<String>)> {
    fn walk(dir: &Path, files: &mut Vec<PathBuf>) {
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                walk(&path, files);
            } else if path.extension().is_some_and(|e| e == "rs") {
                files.push(path);
            }
        }
    }
    let mut files = Vec::new();
    walk(&src(), &mut files);
    files.sort();
    files
        .into_iter()
        .filter_map(|path| {
            let rel = path.strip_prefix(src()).unwrap().with_extension("");
            let mut parts: Vec<String> = rel
                .iter()
                .map(|p| p.to_string_lossy().into_owned())
                .collect();
            if parts[0] == "main" || parts[0] == "cli" {
                return None;
            }
            if parts.last().is_some_and(|p| p == "mod" || p == "lib") {
                parts.pop();
            }
            Some((path, parts))
        })
        .collect()
}

/// The code of a file without its comments and its `#[cfg(test)]` part.
fn code(path: &Path) -> String {
    let text = std::fs::read_to_string(path).unwrap();
    let text = match text.find("#[cfg(test)]") {
        Some(k) => &text[..k],
        None => &text[..],
    };
    text.lines()
        .map(|l| match l.find("//") {
            Some(k) if !l[..k].contains('"') => &l[..k],
            _ => l,
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// The paths a file names: `crate::a::b`, `super::c`, `self::d` and the leaves of use trees
/// (`use crate::a::{b, c::d}` names `crate::a::b` and `crate::a::c::d`).
fn named_paths(code: &str) -> Vec<Vec<String>> {
    let chars: Vec<char> = code.chars().collect();
    let mut paths = Vec::new();
    let mut k = 0;
    while k < chars.len() {
        let starts = ["crate::", "super::", "self::"].iter().any(|p| {
            let p: Vec<char> = p.chars().collect();
            chars[k..].starts_with(&p) && (k == 0 || !is_ident(chars[k - 1]))
        });
        if starts {
            let (tree, end) = parse_tree(&chars, k);
            paths.extend(tree);
            k = end;
        } else {
            k += 1;
        }
    }
    paths
}

fn is_ident(c: char) -> bool {
    c.is_alphanumeric() || c == '_'
}

/// A path or use tree starting at `k`: its leaf paths and where it ends.
fn parse_tree(chars: &[char], mut k: usize) -> (Vec<Vec<String>>, usize) {
    let mut prefix = Vec::new();
    loop {
        let start = k;
        while k < chars.len() && is_ident(chars[k]) {
            k += 1;
        }
        if k > start {
            prefix.push(chars[start..k].iter().collect::<String>());
        }
        if chars[k..].starts_with(&[':', ':']) {
            k += 2;
            if chars.get(k) == Some(&'{') {
                k += 1;
                let mut leaves = Vec::new();
                loop {
                    while chars.get(k).is_some_and(|c| c.is_whitespace() || *c == ',') {
                        k += 1;
                    }
                    if chars.get(k) == Some(&'}') || k >= chars.len() {
                        return (leaves, k + 1);
                    }
                    let (sub, end) = parse_tree(chars, k);
                    for s in sub {
                        leaves.push(prefix.iter().cloned().chain(s).collect());
                    }
                    if end == k {
                        k += 1;
                    } else {
                        k = end;
                    }
                    // `as name` and generics end a leaf; skip to the next separator.
                    while chars
                        .get(k)
                        .is_some_and(|c| *c != ',' && *c != '}' && *c != '{')
                    {
                        k += 1;
                    }
                }
            }
            continue;
        }
        return (vec![prefix], k);
    }
}

/// The file a path names, as its module path: the longest prefix that is a module (resolving
/// `crate`, `super` and `self` from `module`).
fn resolve(
    module: &[String],
    path: &[String],
    modules: &BTreeSet<Vec<String>>,
) -> Option<Vec<String>> {
    let mut absolute: Vec<String> = Vec::new();
    let mut rest = path;
    match path.first().map(String::as_str) {
        Some("crate") => rest = &path[1..],
        Some("self") => {
            absolute = module.to_vec();
            rest = &path[1..];
        }
        Some("super") => {
            absolute = module.to_vec();
            while rest.first().is_some_and(|p| p == "super") {
                absolute.pop();
                rest = &rest[1..];
            }
        }
        _ => return None,
    }
    absolute.extend(rest.iter().cloned());
    (0..=absolute.len())
        .rev()
        .map(|n| absolute[..n].to_vec())
        .find(|m| modules.contains(m))
}

/// Each library file's module and the modules (files) it imports.
fn import_graph() -> BTreeMap<Vec<String>, BTreeSet<Vec<String>>> {
    let files = library_files();
    let modules: BTreeSet<Vec<String>> = files.iter().map(|(_, m)| m.clone()).collect();
    let mut graph = BTreeMap::new();
    for (path, module) in &files {
        let mut edges = BTreeSet::new();
        for named in named_paths(&code(path)) {
            let Some(target) = resolve(module, &named, &modules) else {
                continue;
            };
            // Itself, and a parent's face: the re-exports of its own children.
            if target == *module || target.starts_with(module) {
                continue;
            }
            edges.insert(target);
        }
        graph.insert(module.clone(), edges);
    }
    graph
}

#[test]
fn the_parser_reads_paths_and_use_trees() {
    let paths = named_paths(
        "use crate::a::{b, c::{d, e as f}};\nuse super::g::H;\nlet x = self::i::j(crate::k);",
    );
    let as_text: Vec<String> = paths.iter().map(|p| p.join("::")).collect();
    for want in [
        "crate::a::b",
        "crate::a::c::d",
        "crate::a::c::e",
        "super::g::H",
        "self::i::j",
        "crate::k",
    ] {
        assert!(
            as_text.contains(&want.to_string()),
            "{want} not in {as_text:?}"
        );
    }
}

#[test]
fn every_module_imports_only_the_layers_below_it() {
    let layer = |module: &[String]| {
        LAYERS
            .iter()
            .position(|l| module.first().is_some_and(|m| m == l))
    };
    let mut wrong = Vec::new();
    for (module, edges) in import_graph() {
        if module.is_empty() {
            continue; // lib.rs declares the modules
        }
        let own =
            layer(&module).unwrap_or_else(|| panic!("{} is not in LAYERS", module.join("::")));
        for target in edges {
            let theirs =
                layer(&target).unwrap_or_else(|| panic!("{} is not in LAYERS", target.join("::")));
            if theirs > own {
                wrong.push(format!("{} -> {}", module.join("::"), target.join("::")));
            }
        }
    }
    assert!(
        wrong.is_empty(),
        "imports that point up the layers: {wrong:#?}"
    );
}

#[test]
fn lib_rs_states_the_layers_in_this_order() {
    let lib = std::fs::read_to_string(src().join("lib.rs")).unwrap();
    let docs: String = lib
        .lines()
        .filter(|l| l.starts_with("//!"))
        .collect::<Vec<_>>()
        .join("\n");
    let mut named = Vec::new();
    for piece in docs.split("[`").skip(1) {
        let name = piece.split('`').next().unwrap();
        if LAYERS.contains(&name) && !named.contains(&name) {
            named.push(name);
        }
    }
    assert_eq!(
        named, LAYERS,
        "src/lib.rs's list of layers and this test's differ"
    );
}

#[test]
fn no_two_files_import_each_other_directly_or_through_others() {
    let graph = import_graph();
    // Depth-first search for a back edge; a cycle is reported with its files.
    fn visit(
        node: &Vec<String>,
        graph: &BTreeMap<Vec<String>, BTreeSet<Vec<String>>>,
        state: &mut BTreeMap<Vec<String>, u8>,
        stack: &mut Vec<Vec<String>>,
        cycles: &mut Vec<String>,
    ) {
        state.insert(node.clone(), 1);
        stack.push(node.clone());
        for next in graph.get(node).into_iter().flatten() {
            match state.get(next).copied().unwrap_or(0) {
                0 => visit(next, graph, state, stack, cycles),
                1 => {
                    let from = stack.iter().position(|n| n == next).unwrap();
                    let names: Vec<String> = stack[from..].iter().map(|n| n.join("::")).collect();
                    cycles.push(format!("{} -> {}", names.join(" -> "), next.join("::")));
                }
                _ => {}
            }
        }
        stack.pop();
        state.insert(node.clone(), 2);
    }
    let (mut state, mut cycles) = (BTreeMap::new(), Vec::new());
    for node in graph.keys() {
        if state.get(node).copied().unwrap_or(0) == 0 {
            visit(node, &graph, &mut state, &mut Vec::new(), &mut cycles);
        }
    }
    assert!(cycles.is_empty(), "import circles: {cycles:#?}");
}
