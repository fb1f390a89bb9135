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

/// Writes every output, each atomically: contents go to a temporary file in the same
/// directory which is then renamed over the target, so a failure never leaves a half-written
/// file. All contents are computed before this is called.
pub fn write_all(outputs: &[Output]) -> Result<(), Exit> {
    for o in outputs {
        if o.path == "-" {
            let mut out = std::io::stdout().lock();
            out.write_all(o.contents.as_bytes())
                .and_then(|()| out.flush())
                .map_err(|e| Exit::failed(format!("stdout: {e}")))?;
            continue;
        }
        let target = Path::new(&o.path);
        // A device or pipe (`/dev/null`, a FIFO) is written in place: renaming over it would
        // replace it with a regular file.
        if std::fs::metadata(target).is_ok_and(|m| !m.is_file() && !m.is_dir()) {
            std::fs::write(target, o.contents.as_bytes())
                .map_err(|e| Exit::failed(format!("{}: {e}", o.path)))?;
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
        let res = std::fs::write(&tmp, o.contents.as_bytes())
            .and_then(|()| std::fs::rename(&tmp, target));
        if let Err(e) = res {
            let _ = std::fs::remove_file(&tmp);
            return Err(Exit::failed(format!("{}: {e}", o.path)));
        }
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
