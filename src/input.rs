//! Reading inputs: a file or stdin (`-`) to bytes, then a `tether-api` document or config;
//! library errors become exits with the input's name in front.

use tether_api::{ApiError, Config, Document};

use crate::exit::Exit;

/// Reads a file (or stdin for `-`) to bytes.
pub fn read_source(path: &str) -> Result<Vec<u8>, Exit> {
    if path == "-" {
        let mut s = Vec::new();
        std::io::Read::read_to_end(&mut std::io::stdin(), &mut s)
            .map_err(|e| Exit::input(format!("stdin: {e}")))?;
        Ok(s)
    } else {
        std::fs::read(path).map_err(|e| Exit::input(format!("{path}: {e}")))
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

/// An exit for a library error about input `name`: invalid input exits 2, a failed or
/// cancelled run 1.
pub fn api_exit(name: &str, e: ApiError) -> Exit {
    let message = format!("{name}: {e}");
    if e.is_invalid() {
        Exit::input(message)
    } else {
        Exit::failed(message)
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
