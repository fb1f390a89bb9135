//! Helpers shared by the end-to-end test files: checks on a command's output text.
#![allow(dead_code)]

/// The text outside string literals (JSON strings, or CSV with none): a number token of
/// JSON or CSV lives there, and words such as "infeasible" do not.
pub fn outside_strings(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut in_string = false;
    let mut escaped = false;
    for c in text.chars() {
        if in_string {
            match (escaped, c) {
                (true, _) => escaped = false,
                (false, '\\') => escaped = true,
                (false, '"') => in_string = false,
                _ => {}
            }
        } else if c == '"' {
            in_string = true;
            out.push(' ');
        } else {
            out.push(c);
        }
    }
    out
}

/// A success's output holds no non-finite number: JSON has none, so a `NaN` or `inf` token
/// (`-inf`, `Infinity`) outside a string would be one.
pub fn assert_finite_text(what: &str, text: &str) {
    let bare = outside_strings(text);
    for bad in ["NaN", "inf", "Infinity"] {
        assert!(!bare.contains(bad), "{what}: «{bad}» in a success's output");
    }
}
