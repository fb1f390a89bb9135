//! Writing results: all-or-nothing file writes (temporary file, then rename), JSON and CSV.

use std::io::Write;
use std::path::Path;

use crate::exit::Exit;

/// One output a command will write: a path (or `-` for stdout) and its full contents.
#[derive(Debug, Clone)]
pub struct Output {
    /// Where.
    pub path: String,
    /// What.
    pub contents: String,
}

/// Writes every output all-or-nothing. Phase 1 writes each file's contents to a temporary
/// file beside it; if any of these fails, every temporary file is removed and nothing has
/// changed. Phase 2 renames them over their targets, and only then is stdout (`-`) written, so
/// a failed file write never follows printed JSON. Devices and pipes (`/dev/null`, a FIFO) are
/// written in place in phase 2: renaming over them would replace them with a regular file.
pub fn write_all(outputs: &[Output]) -> Result<(), Exit> {
    let mut staged: Vec<(std::path::PathBuf, &Output)> = Vec::new();
    let unstage = |staged: &[(std::path::PathBuf, &Output)]| {
        for (tmp, _) in staged {
            let _ = std::fs::remove_file(tmp);
        }
    };
    for o in outputs.iter().filter(|o| o.path != "-") {
        let target = Path::new(&o.path);
        if std::fs::metadata(target).is_ok_and(|m| !m.is_file() && !m.is_dir()) {
            continue;
        }
        let dir = target
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or_else(|| Path::new("."));
        let name = target
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "out".into());
        let tmp = dir.join(format!(".{name}.tmp-{}", std::process::id()));
        if let Err(e) = std::fs::write(&tmp, o.contents.as_bytes()) {
            let _ = std::fs::remove_file(&tmp);
            unstage(&staged);
            return Err(Exit::failed(format!("{}: {e}", o.path)));
        }
        staged.push((tmp, o));
    }
    for o in outputs.iter().filter(|o| o.path != "-") {
        let target = Path::new(&o.path);
        if std::fs::metadata(target).is_ok_and(|m| !m.is_file() && !m.is_dir()) {
            std::fs::write(target, o.contents.as_bytes())
                .map_err(|e| Exit::failed(format!("{}: {e}", o.path)))?;
        }
    }
    for (k, (tmp, o)) in staged.iter().enumerate() {
        if let Err(e) = std::fs::rename(tmp, &o.path) {
            unstage(&staged[k..]);
            return Err(Exit::failed(format!("{}: {e}", o.path)));
        }
    }
    for o in outputs.iter().filter(|o| o.path == "-") {
        let mut out = std::io::stdout().lock();
        out.write_all(o.contents.as_bytes())
            .and_then(|()| out.flush())
            .map_err(|e| Exit::failed(format!("stdout: {e}")))?;
    }
    Ok(())
}

/// Pretty JSON with a trailing newline.
pub fn json<T: serde::Serialize>(v: &T) -> Result<String, Exit> {
    serde_json::to_string_pretty(v)
        .map(|mut s| {
            s.push('\n');
            s
        })
        .map_err(|e| Exit::failed(format!("could not serialise the result: {e}")))
}

/// A CSV table from a header and rows of numbers (shortest round-trip formatting).
pub fn csv(header: &[&str], rows: impl Iterator<Item = Vec<f64>>) -> String {
    let mut s = header.join(",");
    s.push('\n');
    for r in rows {
        let line: Vec<String> = r.iter().map(|v| format!("{v}")).collect();
        s.push_str(&line.join(","));
        s.push('\n');
    }
    s
}
