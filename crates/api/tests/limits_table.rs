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

/// The table of bounds on sizes and work states each bound with the number the code enforces:
/// the row of `field` shows `value` beside the constant's name.
#[test]
fn the_size_table_states_the_enforced_numbers() {
    let doc = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs/limits.md"))
        .unwrap();
    let row = |field: &str| -> String {
        doc.lines()
            .find(|l| l.starts_with(&format!("| {field} |")))
            .unwrap_or_else(|| panic!("no row for {field}"))
            .to_string()
    };
    use tether_api::limits;
    let cases = [
        (
            "`optimise.samples`",
            format!("8 ..= {} (`MAX_SAMPLES`)", tether_optim::MAX_SAMPLES),
        ),
        (
            "`optimise.samples` × `optimise.terms`",
            format!("≤ {} (`MAX_LP_SIZE`)", limits::MAX_LP_SIZE),
        ),
        (
            "`optimise.terms`",
            format!("≤ {} (`MAX_TERMS`)", tether_optim::MAX_TERMS),
        ),
        (
            "`pareto --points`",
            format!("2 ..= {} (`MAX_PARETO_POINTS`)", limits::MAX_PARETO_POINTS),
        ),
        (
            "`optimise.scenarios`",
            format!("1 ..= {} entries (`MAX_SCENARIOS`)", limits::MAX_SCENARIOS),
        ),
        (
            "the document",
            format!(
                "≤ {} MiB (`MAX_DOCUMENT_BYTES`)",
                limits::MAX_DOCUMENT_BYTES >> 20
            ),
        ),
    ];
    for (field, want) in cases {
        let r = row(field);
        assert!(r.contains(&want), "{field}: want {want:?} in {r}");
    }
}
