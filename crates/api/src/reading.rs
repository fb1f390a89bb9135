//! Reading a request document: the typed reading of a config or a `solve` result, then, when
//! it fails, the generated JSON Schema's account of every other offending field, so that a
//! document with several bad fields reports them all. Above both the config types and the
//! schema (which is generated from them).

use serde_json::Value;
use tether_sim::{FieldPath, Segment};

use crate::config::{Config, Document, SolveResult};
use crate::error::{ApiError, Result};
use crate::parse;

impl Config {
    /// Reads a config from a parsed document, naming the path of a bad key or value.
    pub fn from_value(v: Value) -> Result<Self> {
        // The typed reading names the first fault in its own words; the schema then lists
        // every other one, so that a document with several bad fields reports them all. A
        // typed error at a place the schema does not have, other than an unknown key of a
        // known object (a section written as a list, read by position: `system[5]`), gives
        // way to the schema's own account.
        let whole = v.clone();
        Self::read(v).map_err(|e| {
            let issues = crate::schema::issues(&whole);
            let elsewhere = e.path().is_some_and(|p| {
                let segs = p.segments();
                let parent_known = segs.len() < 2 || {
                    let mut parent = FieldPath::root();
                    for s in &segs[..segs.len() - 1] {
                        parent = match s {
                            Segment::Key(k) => parent.key(k),
                            Segment::Index(i) => parent.index(*i),
                        };
                    }
                    crate::schema::has(&parent)
                };
                let by_position = matches!(segs.last(), Some(Segment::Index(_)));
                !crate::schema::has(p) && (by_position || !parent_known)
            });
            match ApiError::invalid_all(issues.clone()) {
                Some(schema_account) if elsewhere => schema_account,
                _ => e.with_issues(issues),
            }
        })
    }

    /// Parses and reads a config from its bytes (strictly: see [`parse::document`]).
    pub fn from_bytes(bytes: &[u8]) -> Result<Self> {
        Self::from_value(parse::document(bytes)?)
    }
}

impl Document {
    /// Reads a document from its parsed JSON: a result when it has a top-level `status`.
    pub fn from_value(v: Value) -> Result<Self> {
        if v.get("status").is_some() {
            Ok(Self::Result(Box::new(SolveResult::from_value(v)?)))
        } else {
            Ok(Self::Config(Box::new(Config::from_value(v)?)))
        }
    }

    /// Parses and reads a document from its bytes.
    pub fn from_bytes(bytes: &[u8]) -> Result<Self> {
        Self::from_value(parse::document(bytes)?)
    }
}
