//! The workspace's layering (docs/ARCHITECTURE.md, "Layering"): which crate may depend on
//! which, and that no crate's modules import each other in a cycle. It reads the manifests and
//! the sources as text, so it checks the code as written, not a description of it.
//!
//! - Crates: `tether-sim` ← `tether-optim` ← `tether-api` ← the front ends (the figures, the
//!   service, the Python package, the binary). A crate's `[dependencies]` and the crate names its
//!   sources use must both be within its row of [`CRATES`].
//! - Modules: in every crate, the graph of `crate::…`, `super::…` and `self::…` references
//!   between modules (a file is a module; `a/mod.rs` is `a`) is acyclic. A module's references
//!   to its own submodules (declaring them, re-exporting their items) are containment, not
//!   dependency, and are not edges; a submodule using its parent is.
//! - Domain-free modules: the figure engine of `tether-plot` draws from plain data and names no
//!   tether crate at all ([`DOMAIN_FREE`]).

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Every workspace crate: (package name, folder, the workspace crates it may depend on).
const CRATES: &[(&str, &str, &[&str])] = &[
    ("tether-sim", "crates/sim", &[]),
    ("tether-optim", "crates/optim", &["tether-sim"]),
    ("tether-api", "crates/api", &["tether-sim", "tether-optim"]),
    ("tether-plot", "crates/plot", &["tether-api"]),
    ("tether-serve", "crates/serve", &["tether-api"]),
    ("tether-opt-py", "crates/py", &["tether-api", "tether-plot"]),
    (
        "tether-opt",
        ".",
        &["tether-api", "tether-plot", "tether-serve"],
    ),
];

/// Modules (by crate folder and module-path prefix) that must name no tether crate.
const DOMAIN_FREE: &[(&str, &str)] = &[("crates/plot", "engine")];

const TETHER_CRATES: &[&str] = &[
    "tether-sim",
    "tether-optim",
    "tether-api",
    "tether-plot",
    "tether-serve",
    "tether-opt-py",
    "tether-opt",
];

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The code of `text` without `//` comments (doc comments included: their links are not
/// imports) and without the contents of string literals on a line.
fn code_only(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for line in text.lines() {
        let mut in_str = false;
        let mut prev = ' ';
        let mut chars = line.chars().peekable();
        while let Some(c) = chars.next() {
            if in_str {
                if c == '"' && prev != '\\' {
                    in_str = false;
                    out.push('"');
                }
                prev = if c == '\\' && prev == '\\' { ' ' } else { c };
                continue;
            }
            if c == '/' && chars.peek() == Some(&'/') {
                break;
            }
            if c == '"' {
                in_str = true;
                out.push('"');
            } else {
                out.push(c);
            }
            prev = c;
        }
        out.push('\n');
    }
    out
}

/// The `[dependencies]` of a manifest that are workspace crates (dev- and build-dependencies
/// are not the crate's layering: tests may use anything).
fn manifest_deps(manifest: &str) -> BTreeSet<String> {
    let mut deps = BTreeSet::new();
    let mut in_deps = false;
    for line in manifest.lines() {
        let t = line.trim();
        if t.starts_with('[') {
            in_deps = t == "[dependencies]";
            continue;
        }
        if !in_deps {
            continue;
        }
        let name = t
            .split(['=', '.', ' '])
            .next()
            .unwrap_or("")
            .trim_matches('"');
        if TETHER_CRATES.contains(&name) {
            deps.insert(name.to_string());
        }
    }
    deps
}

/// A crate's modules: module path (`scenario::run`; the crate root is `""`) → its file.
fn modules(src: &Path) -> BTreeMap<String, PathBuf> {
    fn walk(dir: &Path, prefix: &[String], out: &mut BTreeMap<String, PathBuf>) {
        let mut entries: Vec<_> = std::fs::read_dir(dir)
            .expect("a readable source folder")
            .map(|e| e.expect("a directory entry").path())
            .collect();
        entries.sort();
        for path in entries {
            let name = path
                .file_name()
                .and_then(|s| s.to_str())
                .expect("a UTF-8 file name")
                .to_string();
            if path.is_dir() {
                let mut p = prefix.to_vec();
                p.push(name);
                walk(&path, &p, out);
            } else if let Some(stem) = name.strip_suffix(".rs") {
                // `a/mod.rs` is `a`; `lib.rs` or `main.rs` at the top is the crate root.
                let mut p = prefix.to_vec();
                let root_file = prefix.is_empty() && matches!(stem, "lib" | "main");
                if stem != "mod" && !root_file {
                    p.push(stem.to_string());
                }
                out.insert(p.join("::"), path);
            }
        }
    }
    let mut out = BTreeMap::new();
    walk(src, &[], &mut out);
    out
}

/// The identifier path that follows `start` in `code` (`a::b::{c, d}` gives `a::b` and the
/// group's items as further paths).
fn paths_after(code: &str, start: &str) -> Vec<Vec<String>> {
    let ident = |s: &str| -> String {
        s.chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect()
    };
    let mut out = Vec::new();
    let mut rest = code;
    while let Some(i) = rest.find(start) {
        let before = rest[..i].chars().last();
        rest = &rest[i + start.len()..];
        if before.is_some_and(|c| c.is_alphanumeric() || c == '_') {
            continue;
        }
        let mut segs = Vec::new();
        let mut cur = rest;
        loop {
            if let Some(group) = cur.strip_prefix('{') {
                let end = group.find('}').unwrap_or(group.len());
                for item in group[..end].split(',') {
                    let mut p = segs.clone();
                    for s in item.trim().split("::") {
                        let s = ident(s.trim());
                        if s.is_empty() {
                            break;
                        }
                        p.push(s);
                    }
                    out.push(p);
                }
                break;
            }
            let s = ident(cur);
            if s.is_empty() {
                out.push(segs);
                break;
            }
            cur = &cur[s.len()..];
            segs.push(s);
            match cur.strip_prefix("::") {
                Some(r) => cur = r,
                None => {
                    out.push(segs);
                    break;
                }
            }
        }
    }
    out
}

/// The longest module of `known` that `segs` (an absolute module path) starts with.
fn resolve(segs: &[String], known: &BTreeMap<String, PathBuf>) -> Option<String> {
    (1..=segs.len())
        .rev()
        .map(|n| segs[..n].join("::"))
        .find(|m| known.contains_key(m))
}

/// Module → the modules of the same crate it depends on (containment edges left out).
fn module_graph(src: &Path) -> BTreeMap<String, BTreeSet<String>> {
    let known = modules(src);
    let mut graph = BTreeMap::new();
    for (name, file) in &known {
        let code = code_only(&std::fs::read_to_string(file).expect("a readable source file"));
        let own: Vec<String> = if name.is_empty() {
            Vec::new()
        } else {
            name.split("::").map(str::to_string).collect()
        };
        // `self::` and `super::` are relative to the module a file is (`a/mod.rs` is `a`).
        let mut targets = Vec::new();
        for p in paths_after(&code, "crate::") {
            targets.push(p);
        }
        for p in paths_after(&code, "self::") {
            let mut abs = own.clone();
            abs.extend(p);
            targets.push(abs);
        }
        for p in paths_after(&code, "super::") {
            let mut abs = own.clone();
            abs.pop();
            let mut rest = p.as_slice();
            while rest.first().map(String::as_str) == Some("super") {
                abs.pop();
                rest = &rest[1..];
            }
            abs.extend(rest.iter().cloned());
            targets.push(abs);
        }
        let mut refs = BTreeSet::new();
        for t in targets {
            if let Some(m) = resolve(&t, &known) {
                let inside = m == *name || name.is_empty() || m.starts_with(&format!("{name}::"));
                if !inside {
                    refs.insert(m);
                }
            }
        }
        graph.insert(name.clone(), refs);
    }
    graph
}

/// The import cycles of `graph`: its strongly connected components of more than one module
/// (Tarjan's algorithm), each sorted, in module order.
fn cycles(graph: &BTreeMap<String, BTreeSet<String>>) -> Vec<Vec<String>> {
    struct Tarjan<'a> {
        graph: &'a BTreeMap<String, BTreeSet<String>>,
        index: BTreeMap<&'a str, usize>,
        low: BTreeMap<&'a str, usize>,
        stack: Vec<&'a str>,
        on_stack: BTreeSet<&'a str>,
        found: Vec<Vec<String>>,
    }
    impl<'a> Tarjan<'a> {
        fn visit(&mut self, n: &'a str) {
            let i = self.index.len();
            self.index.insert(n, i);
            self.low.insert(n, i);
            self.stack.push(n);
            self.on_stack.insert(n);
            for m in self.graph.get(n).into_iter().flatten() {
                let m = m.as_str();
                if !self.graph.contains_key(m) {
                    continue;
                }
                if !self.index.contains_key(m) {
                    self.visit(m);
                    let l = self.low[m].min(self.low[n]);
                    self.low.insert(n, l);
                } else if self.on_stack.contains(m) {
                    let l = self.index[m].min(self.low[n]);
                    self.low.insert(n, l);
                }
            }
            if self.low[n] == self.index[n] {
                let mut scc = Vec::new();
                while let Some(m) = self.stack.pop() {
                    self.on_stack.remove(m);
                    scc.push(m.to_string());
                    if m == n {
                        break;
                    }
                }
                if scc.len() > 1 {
                    scc.sort();
                    self.found.push(scc);
                }
            }
        }
    }
    let mut t = Tarjan {
        graph,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: Vec::new(),
        on_stack: BTreeSet::new(),
        found: Vec::new(),
    };
    for n in graph.keys() {
        if !t.index.contains_key(n.as_str()) {
            t.visit(n);
        }
    }
    t.found.sort();
    t.found
}

/// The workspace crates a source file's code names (`tether_api::…`, `use tether_sim …`).
fn crates_named(code: &str) -> BTreeSet<String> {
    TETHER_CRATES
        .iter()
        .filter(|c| {
            let ident = c.replace('-', "_");
            code.match_indices(&ident).any(|(i, _)| {
                let before = code[..i].chars().last();
                let after = code[i + ident.len()..].chars().next();
                !before.is_some_and(|c| c.is_alphanumeric() || c == '_')
                    && !after.is_some_and(|c| c.is_alphanumeric() || c == '_')
            })
        })
        .map(|c| c.to_string())
        .collect()
}

/// The crates of [`CRATES`] that exist in this checkout.
fn present() -> Vec<(&'static str, PathBuf, &'static [&'static str])> {
    CRATES
        .iter()
        .map(|(n, dir, allowed)| {
            let path = if *dir == "." {
                root()
            } else {
                root().join(dir)
            };
            (*n, path, *allowed)
        })
        .filter(|(_, dir, _)| dir.join("Cargo.toml").is_file())
        .collect()
}

#[test]
fn every_workspace_member_is_in_the_crate_table() {
    let manifest = std::fs::read_to_string(root().join("Cargo.toml")).expect("the root manifest");
    let members = manifest
        .lines()
        .find(|l| l.trim_start().starts_with("members"))
        .expect("a workspace members list");
    let listed: Vec<&str> = members
        .split('"')
        .skip(1)
        .step_by(2)
        .filter(|m| m.starts_with("crates/"))
        .collect();
    assert!(listed.len() >= 4, "members: {listed:?}");
    for m in listed {
        assert!(
            CRATES.iter().any(|(_, dir, _)| *dir == m),
            "workspace member {m} is in no row of tests/layering.rs"
        );
    }
}

#[test]
fn crates_depend_only_on_the_crates_below_them() {
    let mut bad = Vec::new();
    for (name, dir, allowed) in present() {
        let manifest = std::fs::read_to_string(dir.join("Cargo.toml")).expect("a manifest");
        for dep in manifest_deps(&manifest) {
            if !allowed.contains(&dep.as_str()) {
                bad.push(format!("{name} depends on {dep} (Cargo.toml)"));
            }
        }
        for file in modules(&dir.join("src")).values() {
            let code = code_only(&std::fs::read_to_string(file).expect("a source file"));
            for c in crates_named(&code) {
                if c != name && !allowed.contains(&c.as_str()) {
                    bad.push(format!("{} names {c}", file.display()));
                }
            }
        }
    }
    assert!(
        bad.is_empty(),
        "crate layering violations:\n{}",
        bad.join("\n")
    );
}

#[test]
fn no_crate_has_an_import_cycle() {
    let mut checked = 0;
    let mut bad = Vec::new();
    for (name, dir, _) in present() {
        let graph = module_graph(&dir.join("src"));
        checked += graph.len();
        for cycle in cycles(&graph) {
            bad.push(format!("{name}: {} import each other", cycle.join(", ")));
        }
    }
    // The graphs are read from the real sources.
    assert!(checked > 60, "{checked} modules read");
    assert!(bad.is_empty(), "import cycles:\n{}", bad.join("\n"));
}

#[test]
fn domain_free_modules_name_no_tether_crate() {
    let mut bad = Vec::new();
    for (dir, prefix) in DOMAIN_FREE {
        let src = root().join(dir).join("src");
        if !src.is_dir() {
            continue;
        }
        for (module, file) in modules(&src) {
            if module == *prefix || module.starts_with(&format!("{prefix}::")) {
                let code = code_only(&std::fs::read_to_string(&file).expect("a source file"));
                for c in crates_named(&code) {
                    bad.push(format!("{} names {c}", file.display()));
                }
            }
        }
    }
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}

// The checks' own parts, on small known inputs: a check that reads nothing passes anything.

#[test]
fn references_are_read_in_every_form() {
    let code = code_only(
        "use crate::error::{finite, Result};\nuse crate::{path, spec::LawSpec};\n\
         let x = crate::chebyshev::eval_t(); // crate::winch in a comment\n\
         let s = \"crate::inside_a_string\";\n",
    );
    let got = paths_after(&code, "crate::");
    assert_eq!(
        got,
        vec![
            vec!["error".to_string(), "finite".into()],
            vec!["error".to_string(), "Result".into()],
            vec!["path".to_string()],
            vec!["spec".to_string(), "LawSpec".into()],
            vec!["chebyshev".to_string(), "eval_t".into()],
        ]
    );
}

#[test]
fn a_sibling_cycle_is_found_and_containment_is_not_one() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let src = dir.path();
    std::fs::create_dir(src.join("scenario")).expect("mkdir");
    std::fs::write(src.join("lib.rs"), "mod scenario;\n").expect("write");
    std::fs::write(
        src.join("scenario/mod.rs"),
        "mod run;\nmod settings;\npub use run::evaluate;\npub use self::settings::Scenario;\n",
    )
    .expect("write");
    std::fs::write(
        src.join("scenario/settings.rs"),
        "use super::Outcome;\nfn f() { super::run::evaluate() }\n",
    )
    .expect("write");
    std::fs::write(
        src.join("scenario/run.rs"),
        "use super::settings::Scenario;\n",
    )
    .expect("write");
    let graph = module_graph(src);
    assert_eq!(
        graph["scenario::settings"],
        BTreeSet::from(["scenario".to_string(), "scenario::run".to_string()])
    );
    assert!(graph["scenario"].is_empty(), "{:?}", graph["scenario"]);
    assert_eq!(
        cycles(&graph),
        vec![vec![
            "scenario::run".to_string(),
            "scenario::settings".to_string()
        ]]
    );
    std::fs::write(src.join("scenario/run.rs"), "use super::Outcome;\n").expect("write");
    assert!(cycles(&module_graph(src)).is_empty());
}

#[test]
fn manifests_and_names_are_read() {
    let deps = manifest_deps(
        "[package]\nname = \"x\"\n[dependencies]\ntether-api.workspace = true\n\
         serde = \"1\"\ntether-sim = { path = \"../sim\" }\n[dev-dependencies]\n\
         tether-optim.workspace = true\n",
    );
    assert_eq!(
        deps,
        BTreeSet::from(["tether-api".to_string(), "tether-sim".to_string()])
    );
    assert_eq!(
        crates_named("use tether_api::solve; let my_tether_sim_x = 1;"),
        BTreeSet::from(["tether-api".to_string()])
    );
}
