//! Reading inputs: a file or stdin (`-`) to bytes, at most the document limit, then a
//! `tether-api` document or config; library errors become exits with the input's name in front.

use std::io::Read;

use tether_api::limits::MAX_DOCUMENT_BYTES;
use tether_api::{ApiError, Config, Document};

use crate::exit::Exit;

/// Reads at most [`MAX_DOCUMENT_BYTES`] + 1 bytes of `r`: one byte more than a document may
/// hold tells a too-large input (`/dev/zero`, an endless pipe) from one at the limit without
/// holding more than the limit in memory.
fn read_bounded(r: impl Read, name: &str) -> Result<Vec<u8>, Exit> {
    let mut bytes = Vec::new();
    // The limit is a few MiB: the widening to u64 is exact.
    let cap = MAX_DOCUMENT_BYTES as u64 + 1;
    r.take(cap)
        .read_to_end(&mut bytes)
        .map_err(|e| Exit::input(format!("{name}: {e}")))?;
    if bytes.len() > MAX_DOCUMENT_BYTES {
        return Err(Exit::input(format!(
            "{name}: the input is larger than the limit of {MAX_DOCUMENT_BYTES} bytes for one \
             document (a config is a few kilobytes; see docs/limits.md)"
        )));
    }
    Ok(bytes)
}

/// Reads a file (or stdin for `-`) to bytes, refusing more than [`MAX_DOCUMENT_BYTES`].
pub fn read_source(path: &str) -> Result<Vec<u8>, Exit> {
    if path == "-" {
        read_bounded(std::io::stdin().lock(), "stdin")
    } else {
        let file = std::fs::File::open(path).map_err(|e| Exit::input(format!("{path}: {e}")))?;
        read_bounded(file, path)
    }
}

/// The name a source is shown by in messages and results.
pub fn name_of(path: &str) -> String {
    if path == "-" {
        "stdin".to_string()
    } else {
        path.to_string()
    }
}

/// An exit for a library error about input `name`: invalid input exits 2 with one line per
/// offending field (`name: path: message`), a run cancelled by a signal 130, a failed run 1.
pub fn api_exit(name: &str, e: ApiError) -> Exit {
    if matches!(e, ApiError::Cancelled) {
        return Exit {
            code: crate::exit::INTERRUPTED,
            message: format!("{name}: interrupted"),
        };
    }
    if !e.is_invalid() {
        return Exit::failed(format!("{name}: {e}"));
    }
    let lines: Vec<String> = e
        .issues()
        .iter()
        .map(|i| {
            if i.path.is_root() {
                format!("{name}: {}", i.message)
            } else {
                format!("{name}: {}: {}", i.path, i.message)
            }
        })
        .collect();
    if lines.is_empty() {
        Exit::input(format!("{name}: {e}"))
    } else {
        Exit::input(lines.join("\n"))
    }
}

/// A document (config or `solve` result) from a path, with its name.
pub fn load_document(path: &str) -> Result<(String, Document), Exit> {
    let name = name_of(path);
    let bytes = read_source(path)?;
    let doc = Document::from_bytes(&bytes).map_err(|e| api_exit(&name, e))?;
    Ok((name, doc))
}

/// A config from a path (`None`: the built-in default), with its name.
pub fn load_config(path: Option<&str>) -> Result<(String, Config), Exit> {
    match path {
        None => Ok(("default".into(), Config::default())),
        Some(p) => {
            let name = name_of(p);
            let bytes = read_source(p)?;
            let cfg = Config::from_bytes(&bytes).map_err(|e| api_exit(&name, e))?;
            Ok((name, cfg))
        }
    }
}
