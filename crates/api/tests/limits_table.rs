//! docs/limits.md's table of physical ranges is the parameter registry: same fields, same
//! order, same numbers and reasons.
#![allow(clippy::unwrap_used)]

use tether_sim::{Param, Section};

#[test]
fn the_limits_table_is_the_registry() {
    let doc = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs/limits.md"))
        .unwrap();
    let start = doc
        .find("## Physical ranges of the parameters")
        .expect("the ranges section");
    let rows: Vec<Vec<String>> = doc[start..]
        .lines()
        .skip_while(|l| !l.starts_with("| field"))
        .skip(2)
        .take_while(|l| l.starts_with('|'))
        .map(|l| {
            l.replace("\\|", "\u{1}")
                .split('|')
                .map(|c| c.trim().replace('\u{1}', "|"))
                .filter(|c| !c.is_empty())
                .collect()
        })
        .collect();
    assert_eq!(rows.len(), Param::ALL.len(), "{rows:?}");
    for (row, p) in rows.iter().zip(Param::ALL) {
        let section = match p.section() {
            Section::System => "system",
            Section::InitialState => "initial_state",
        };
        let r = p.range();
        assert_eq!(row[0], format!("`{section}.{}`", p.path()));
        assert_eq!(row[1].parse::<f64>().unwrap(), r.least, "{row:?}");
        assert_eq!(row[2].parse::<f64>().unwrap(), r.largest, "{row:?}");
        assert_eq!(row[3], r.why, "{row:?}");
    }
}
