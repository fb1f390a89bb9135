//! Writing results all-or-nothing: every output is computed first, each file is staged in a
//! temporary file beside its target and renamed over it only when all are staged; a failure
//! or a signal (SIGINT, SIGTERM) removes the staged files, so a failed command leaves no new
//! file. JSON and CSV formatting.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use tempfile::TempPath;

use crate::exit::Exit;

/// One output a command will write: a path (or `-` for stdout) and its full contents.
#[derive(Debug, Clone)]
pub struct Output {
    /// Where.
    pub path: String,
    /// What.
    pub contents: String,
}

/// Staged temporary files, removed by the signal handler if the process is interrupted.
static STAGED: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// Installs the SIGINT/SIGTERM handler that removes staged files and exits 130.
pub fn install_signal_cleanup() {
    let _ = ctrlc::set_handler(|| {
        if let Ok(staged) = STAGED.lock() {
            for p in staged.iter() {
                let _ = std::fs::remove_file(p);
            }
        }
        std::process::exit(130);
    });
}

fn register(p: &Path, on: bool) {
    if let Ok(mut staged) = STAGED.lock() {
        if on {
            staged.push(p.to_path_buf());
        } else {
            staged.retain(|x| x != p);
        }
    }
}

fn is_device(p: &Path) -> bool {
    std::fs::metadata(p).is_ok_and(|m| !m.is_file() && !m.is_dir())
}

/// The identity of an output target, for spotting two flags naming one file.
/// A file that does not exist yet is named by its canonical directory and its file name, so
/// `./r.json` and `d/../r.json` are one file.
fn identity(p: &str) -> PathBuf {
    if let Ok(c) = std::fs::canonicalize(p) {
        return c;
    }
    let path = Path::new(p);
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or_else(|| Path::new("."));
    match (std::fs::canonicalize(dir), path.file_name()) {
        (Ok(d), Some(name)) => d.join(name),
        _ => std::path::absolute(p).unwrap_or_else(|_| PathBuf::from(p)),
    }
}

/// Checks the output paths a command was given before any work: none names a directory and
/// no two name the same file (invalid input, exit 2). `flags` pairs each flag with its path.
pub fn check_targets(flags: &[(&str, Option<&str>)]) -> Result<(), Exit> {
    let mut seen: Vec<(&str, PathBuf)> = Vec::new();
    for (flag, path) in flags {
        let Some(path) = path.filter(|p| *p != "-") else {
            continue;
        };
        if Path::new(path).is_dir() {
            return Err(Exit::input(format!("{flag} {path}: is a directory")));
        }
        let id = identity(path);
        if let Some((other, _)) = seen.iter().find(|(_, p)| *p == id) {
            return Err(Exit::input(format!(
                "{flag} {path}: names the same file as {other}; give each output its own file"
            )));
        }
        seen.push((flag, id));
    }
    Ok(())
}

/// Writes every output all-or-nothing (see the module docs). Devices and pipes (`/dev/null`, a
/// FIFO) are written in place before the renames: renaming over them would replace them with
/// a regular file. Stdout (`-`) is written last, so a failed file write never follows printed
/// JSON.
pub fn write_all(outputs: &[Output]) -> Result<(), Exit> {
    let mut staged: Vec<(TempPath, &Output)> = Vec::new();
    let unstage = |staged: Vec<(TempPath, &Output)>| {
        for (tmp, _) in staged {
            register(&tmp, false);
            let _ = tmp.close();
        }
    };
    for o in outputs.iter().filter(|o| o.path != "-") {
        let target = Path::new(&o.path);
        if is_device(target) {
            continue;
        }
        let dir = target
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or_else(|| Path::new("."));
        let staged_one = tempfile::Builder::new()
            .prefix(".tether-opt-")
            .suffix(".tmp")
            .tempfile_in(dir)
            .and_then(|mut f| {
                register(f.path(), true);
                let r = f.write_all(o.contents.as_bytes()).and_then(|()| f.flush());
                let path = f.into_temp_path();
                match r {
                    Ok(()) => Ok(path),
                    Err(e) => {
                        register(&path, false);
                        let _ = path.close();
                        Err(e)
                    }
                }
            });
        match staged_one {
            Ok(tmp) => staged.push((tmp, o)),
            Err(e) => {
                unstage(staged);
                return Err(Exit::failed(format!("{}: {e}", o.path)));
            }
        }
    }
    for o in outputs.iter().filter(|o| o.path != "-") {
        if is_device(Path::new(&o.path)) {
            if let Err(e) = std::fs::write(&o.path, o.contents.as_bytes()) {
                unstage(staged);
                return Err(Exit::failed(format!("{}: {e}", o.path)));
            }
        }
    }
    let mut staged = staged.into_iter();
    while let Some((tmp, o)) = staged.next() {
        // Unregistered only once renamed: a signal before the rename still removes it (a
        // removal after the rename finds nothing under the staged name).
        let staged_name = tmp.to_path_buf();
        let renamed = tmp.persist(&o.path);
        register(&staged_name, false);
        if let Err(e) = renamed {
            let _ = e.path.close();
            unstage(staged.collect());
            return Err(Exit::failed(format!("{}: {}", o.path, e.error)));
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
