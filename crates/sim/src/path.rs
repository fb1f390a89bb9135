//! Field paths: where in an input document a bad value sits (`scenarios[3].tug_position_m`).
//!
//! Every error of the workspace names its field with a [`FieldPath`] relative to the input of
//! the function that reported it. A caller that nested that input inside a larger document
//! extends the path at the front ([`FieldPath::within`]), so no library knows the names of the
//! sections a front end wraps it in.

use std::fmt;

/// One step of a path: an object key or a list index.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum Segment {
    /// An object key.
    Key(String),
    /// A list index.
    Index(usize),
}

/// A path into a JSON document, displayed as `a.b[3].c` (empty: the document itself).
#[derive(Debug, Clone, Default, PartialEq, Eq, Hash)]
pub struct FieldPath(Vec<Segment>);

impl FieldPath {
    /// The empty path (the whole input).
    pub fn root() -> Self {
        Self::default()
    }

    /// Parses a dotted path with optional indices (`law.coefficients[0]`).
    pub fn parse(text: &str) -> Self {
        let mut segs = Vec::new();
        for part in text.split('.').filter(|p| !p.is_empty()) {
            let mut rest = part;
            if let Some(open) = rest.find('[') {
                let (key, idx) = rest.split_at(open);
                if !key.is_empty() {
                    segs.push(Segment::Key(key.to_string()));
                }
                rest = idx;
                while let Some(stripped) = rest.strip_prefix('[') {
                    let Some(close) = stripped.find(']') else {
                        segs.push(Segment::Key(rest.to_string()));
                        rest = "";
                        break;
                    };
                    match stripped[..close].parse::<usize>() {
                        Ok(i) => segs.push(Segment::Index(i)),
                        Err(_) => segs.push(Segment::Key(stripped[..close].to_string())),
                    }
                    rest = &stripped[close + 1..];
                }
                if !rest.is_empty() {
                    segs.push(Segment::Key(rest.to_string()));
                }
            } else {
                segs.push(Segment::Key(rest.to_string()));
            }
        }
        Self(segs)
    }

    /// This path with `key` appended (`a` → `a.key`).
    #[must_use]
    pub fn key(mut self, key: &str) -> Self {
        self.0.push(Segment::Key(key.to_string()));
        self
    }

    /// This path with `[index]` appended (`a` → `a[index]`).
    #[must_use]
    pub fn index(mut self, index: usize) -> Self {
        self.0.push(Segment::Index(index));
        self
    }

    /// `prefix` followed by this path: the same field seen from a document that holds this
    /// path's input at `prefix` (`tug_mass_kg` within `system` → `system.tug_mass_kg`).
    #[must_use]
    pub fn within(self, prefix: impl Into<FieldPath>) -> Self {
        let mut p = prefix.into().0;
        p.extend(self.0);
        Self(p)
    }

    /// The segments, outermost first.
    pub fn segments(&self) -> &[Segment] {
        &self.0
    }

    /// Whether this is the root path.
    pub fn is_root(&self) -> bool {
        self.0.is_empty()
    }

    /// Whether this path starts with `prefix`.
    pub fn starts_with(&self, prefix: &FieldPath) -> bool {
        self.0.starts_with(&prefix.0)
    }
}

impl fmt::Display for FieldPath {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (k, s) in self.0.iter().enumerate() {
            match s {
                Segment::Key(key) if k == 0 => f.write_str(key)?,
                Segment::Key(key) => write!(f, ".{key}")?,
                Segment::Index(i) => write!(f, "[{i}]")?,
            }
        }
        Ok(())
    }
}

impl From<&str> for FieldPath {
    fn from(s: &str) -> Self {
        Self::parse(s)
    }
}

impl From<String> for FieldPath {
    fn from(s: String) -> Self {
        Self::parse(&s)
    }
}

impl From<&String> for FieldPath {
    fn from(s: &String) -> Self {
        Self::parse(s)
    }
}

impl PartialEq<str> for FieldPath {
    fn eq(&self, other: &str) -> bool {
        *self == FieldPath::parse(other)
    }
}

impl PartialEq<&str> for FieldPath {
    fn eq(&self, other: &&str) -> bool {
        *self == FieldPath::parse(other)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_and_prints_round_trip() {
        for s in [
            "",
            "a",
            "a.b",
            "a[3]",
            "scenarios[3].tug_position_m",
            "a[1][2].b",
        ] {
            assert_eq!(FieldPath::parse(s).to_string(), s);
        }
    }

    #[test]
    fn within_prefixes() {
        let p = FieldPath::parse("tug_position_m").within(FieldPath::parse("scenarios").index(3));
        assert_eq!(p.to_string(), "scenarios[3].tug_position_m");
        let p = p.within("optimise");
        assert_eq!(p.to_string(), "optimise.scenarios[3].tug_position_m");
        assert!(p.starts_with(&FieldPath::parse("optimise.scenarios")));
    }
}
