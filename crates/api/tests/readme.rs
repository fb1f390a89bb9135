//! The README's "From Rust" example is this crate's doctest: the two are the same code.
#![allow(clippy::unwrap_used)]

/// The first ```rust block after `## From Rust` in the README.
fn readme_example() -> String {
    let readme = include_str!("../../../README.md");
    let section = &readme[readme.find("## From Rust").unwrap()..];
    let start = section.find("```rust\n").unwrap() + "```rust\n".len();
    let end = start + section[start..].find("```\n").unwrap();
    section[start..end].to_string()
}

/// The first ``` block of the crate documentation in src/lib.rs, its `//! ` prefixes removed.
fn crate_doc_example() -> String {
    let lib = include_str!("../src/lib.rs");
    let doc: Vec<&str> = lib
        .lines()
        .take_while(|l| l.starts_with("//!"))
        .map(|l| {
            l.strip_prefix("//! ")
                .unwrap_or(l.trim_start_matches("//!"))
        })
        .collect();
    let start = doc.iter().position(|l| *l == "```").unwrap() + 1;
    let end = start + doc[start..].iter().position(|l| *l == "```").unwrap();
    doc[start..end].iter().map(|l| format!("{l}\n")).collect()
}

#[test]
fn the_readme_example_is_the_crate_doctest() {
    let readme = readme_example();
    assert!(readme.contains("tether_api::"), "{readme}");
    assert_eq!(readme, crate_doc_example());
}
