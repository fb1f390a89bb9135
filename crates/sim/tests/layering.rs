//! The module layering of tether-sim (docs/ARCHITECTURE.md, "tether-sim layers"): reads
//! `src/*.rs`, collects each module's `crate::X` references outside comments, and checks that
//! the module graph is acyclic and that no module imports one of a higher layer.

use std::collections::BTreeMap;
use std::path::Path;

/// The layers, lowest first. A module may use modules of its own layer or below.
const LAYERS: &[(&str, &[&str])] = &[
    (
        "base maths",
        &[
            "path",
            "input",
            "number",
            "error",
            "chebyshev",
            "integrate",
            "events",
            "noise",
            "named",
        ],
    ),
    (
        "inputs",
        &[
            "params",
            "initial",
            "registry",
            "settings",
            "feedback_spec",
            "spec",
        ],
    ),
    (
        "laws",
        &[
            "series",
            "winch",
            "feedforward",
            "sensor",
            "feedback",
            "law",
        ],
    ),
    ("run results", &["result"]),
    (
        "models",
        &[
            "viscoelastic",
            "rigid",
            "driver",
            "loop_model",
            "closed_loop",
            "stability",
        ],
    ),
    ("simulate", &["simulate"]),
];

fn layer_of(module: &str) -> Option<usize> {
    LAYERS.iter().position(|(_, ms)| ms.contains(&module))
}

/// The code of `text` without `//` comments (doc comments included: their links are not
/// imports).
fn code_only(text: &str) -> String {
    text.lines()
        .map(|l| match l.find("//") {
            Some(i) => &l[..i],
            None => l,
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// The modules `code` names after `crate::`, including the `crate::{a, b::c}` form.
fn references(code: &str) -> Vec<String> {
    let mut out = Vec::new();
    let ident = |s: &str| -> String {
        s.chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect()
    };
    let mut rest = code;
    while let Some(i) = rest.find("crate::") {
        rest = &rest[i + "crate::".len()..];
        if let Some(group) = rest.strip_prefix('{') {
            let end = group.find('}').unwrap_or(group.len());
            for item in group[..end].split(',') {
                let name = ident(item.trim());
                if !name.is_empty() {
                    out.push(name);
                }
            }
        } else {
            out.push(ident(rest));
        }
    }
    out
}

/// Module name → the modules it references.
fn module_graph() -> BTreeMap<String, Vec<String>> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut graph = BTreeMap::new();
    for entry in std::fs::read_dir(&dir).expect("src/ is readable") {
        let path = entry.expect("a directory entry").path();
        if path.extension().and_then(|e| e.to_str()) != Some("rs") {
            continue;
        }
        let name = path
            .file_stem()
            .and_then(|s| s.to_str())
            .expect("a UTF-8 file name")
            .to_string();
        if name == "lib" {
            continue;
        }
        let text = std::fs::read_to_string(&path).expect("a readable source file");
        let mut refs = references(&code_only(&text));
        refs.retain(|r| *r != name);
        refs.sort();
        refs.dedup();
        graph.insert(name, refs);
    }
    graph
}

#[test]
fn reference_extraction_reads_both_forms() {
    let code = code_only(
        "use crate::error::{finite, Result};\nuse crate::{path, spec::LawSpec};\n\
         let x = crate::chebyshev::eval_t(); // crate::winch in a comment\n",
    );
    assert_eq!(
        references(&code),
        vec!["error", "path", "spec", "chebyshev"]
    );
}

#[test]
fn every_module_has_a_layer() {
    let graph = module_graph();
    // The graph is read from the real sources: the driver steps the viscoelastic model.
    assert!(graph["driver"].iter().any(|m| m == "viscoelastic"));
    assert!(graph.len() >= 18, "{} modules", graph.len());
    for name in graph.keys() {
        assert!(
            layer_of(name).is_some(),
            "module `{name}` is in no layer of tests/layering.rs"
        );
    }
}

#[test]
fn no_module_imports_a_higher_layer() {
    let mut bad = Vec::new();
    for (name, refs) in module_graph() {
        let Some(own) = layer_of(&name) else { continue };
        for r in refs {
            match layer_of(&r) {
                Some(l) if l > own => bad.push(format!(
                    "{name} ({}) -> {r} ({})",
                    LAYERS[own].0, LAYERS[l].0
                )),
                Some(_) => {}
                None => bad.push(format!("{name} -> {r} (no such module or no layer)")),
            }
        }
    }
    assert!(bad.is_empty(), "layering violations:\n{}", bad.join("\n"));
}

#[test]
fn the_module_graph_is_acyclic() {
    let graph = module_graph();
    // Depth-first search with three colours; a grey-to-grey edge closes a cycle.
    #[derive(Clone, Copy, PartialEq)]
    enum Mark {
        White,
        Grey,
        Black,
    }
    fn visit(
        n: &str,
        graph: &BTreeMap<String, Vec<String>>,
        mark: &mut BTreeMap<String, Mark>,
        stack: &mut Vec<String>,
    ) -> Option<Vec<String>> {
        mark.insert(n.to_string(), Mark::Grey);
        stack.push(n.to_string());
        for m in graph.get(n).into_iter().flatten() {
            match mark.get(m.as_str()).copied().unwrap_or(Mark::Black) {
                Mark::Grey => {
                    let start = stack.iter().position(|s| s == m).unwrap_or(0);
                    let mut cycle = stack[start..].to_vec();
                    cycle.push(m.clone());
                    return Some(cycle);
                }
                Mark::White => {
                    if let Some(c) = visit(m, graph, mark, stack) {
                        return Some(c);
                    }
                }
                Mark::Black => {}
            }
        }
        stack.pop();
        mark.insert(n.to_string(), Mark::Black);
        None
    }
    let mut mark: BTreeMap<String, Mark> = graph.keys().map(|k| (k.clone(), Mark::White)).collect();
    for n in graph.keys() {
        if mark[n.as_str()] == Mark::White {
            let mut stack = Vec::new();
            if let Some(cycle) = visit(n, &graph, &mut mark, &mut stack) {
                panic!("import cycle: {}", cycle.join(" -> "));
            }
        }
    }
}
