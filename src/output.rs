//! Writing results all-or-nothing: every output is computed first, each file is staged in a
//! temporary file beside its target and renamed over it only when all are staged; a failure
//! or a signal (SIGINT, SIGTERM) removes the staged files, so a failed command leaves no new
//! file. A written file has the mode a plain `File::create` gives it. JSON and CSV formatting.

use std::fs::Permissions;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Mutex, MutexGuard, PoisonError};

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

/// Staged temporary files, removed by the signal handler if the process is interrupted. The
/// lock is held while a file is created and registered, and through the renames, so a signal
/// never falls between a file's creation and its registration, nor half-way through the renames.
static STAGED: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// Set by SIGINT/SIGTERM; long computations see it through their observer.
static CANCELLED: AtomicBool = AtomicBool::new(false);

/// The list of staged files (a panic elsewhere never keeps the handler from cleaning up).
fn staged() -> MutexGuard<'static, Vec<PathBuf>> {
    STAGED.lock().unwrap_or_else(PoisonError::into_inner)
}

/// Whether SIGINT or SIGTERM arrived.
pub fn cancelled() -> bool {
    CANCELLED.load(Ordering::SeqCst)
}

/// Installs the SIGINT/SIGTERM handler: it flags the cancellation, removes the staged files and
/// exits 130 at once, whatever the main thread is computing or writing.
pub fn install_signal_cleanup() {
    let _ = ctrlc::set_handler(|| {
        let staged = staged();
        for p in staged.iter() {
            let _ = std::fs::remove_file(p);
        }
        // Flagged only once the files are gone: a computation that stops on the flag and
        // exits first leaves nothing behind either.
        CANCELLED.store(true, Ordering::SeqCst);
        // The lock stays held: nothing more is staged or renamed before the process ends.
        std::process::exit(i32::from(crate::exit::INTERRUPTED));
    });
}

/// The mode a plain `File::create` gives `target`: an existing file's own permissions, else
/// 0666 less the umask (applied by the kernel when the staged file is created).
#[cfg(unix)]
fn permissions_for(target: &Path) -> (Permissions, bool) {
    use std::os::unix::fs::PermissionsExt;
    match std::fs::metadata(target) {
        Ok(m) if m.is_file() => (m.permissions(), true),
        _ => (Permissions::from_mode(0o666), false),
    }
}

/// Creates and registers a staged file beside `target` with the contents of `o`.
fn stage(o: &Output) -> std::io::Result<TempPath> {
    let target = Path::new(&o.path);
    let dir = target
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or_else(|| Path::new("."));
    let mut builder = tempfile::Builder::new();
    builder.prefix(".tether-opt-").suffix(".tmp");
    #[cfg(unix)]
    let (mode, existing) = permissions_for(target);
    #[cfg(unix)]
    builder.permissions(mode.clone());
    let (mut file, path) = {
        let mut list = staged();
        let f = builder.tempfile_in(dir)?;
        list.push(f.path().to_path_buf());
        f.into_parts()
    };
    let mut written = file
        .write_all(o.contents.as_bytes())
        .and_then(|()| file.flush());
    // An existing target keeps its mode exactly (the umask applied at creation is undone).
    #[cfg(unix)]
    if existing && written.is_ok() {
        written = file.set_permissions(mode);
    }
    drop(file);
    match written {
        Ok(()) => Ok(path),
        Err(e) => {
            discard(path);
            Err(e)
        }
    }
}

/// Removes a staged file and its registration.
fn discard(tmp: TempPath) {
    let mut list = staged();
    list.retain(|x| x.as_path() != &*tmp);
    let _ = tmp.close();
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
    let mut ready: Vec<(TempPath, &Output)> = Vec::new();
    let unstage = |ready: Vec<(TempPath, &Output)>| {
        for (tmp, _) in ready {
            discard(tmp);
        }
    };
    for o in outputs.iter().filter(|o| o.path != "-") {
        if is_device(Path::new(&o.path)) {
            continue;
        }
        match stage(o) {
            Ok(tmp) => ready.push((tmp, o)),
            Err(e) => {
                unstage(ready);
                return Err(Exit::failed(format!("{}: {e}", o.path)));
            }
        }
    }
    for o in outputs.iter().filter(|o| o.path != "-") {
        if is_device(Path::new(&o.path)) {
            if let Err(e) = std::fs::write(&o.path, o.contents.as_bytes()) {
                unstage(ready);
                return Err(Exit::failed(format!("{}: {e}", o.path)));
            }
        }
    }
    rename_all(ready)?;
    for o in outputs.iter().filter(|o| o.path == "-") {
        let mut out = std::io::stdout().lock();
        out.write_all(o.contents.as_bytes())
            .and_then(|()| out.flush())
            .map_err(|e| Exit::failed(format!("stdout: {e}")))?;
    }
    Ok(())
}

/// Renames every staged file over its target, holding the staging lock throughout: a signal
/// is acted on before the first rename (no file written) or after the last.
fn rename_all(ready: Vec<(TempPath, &Output)>) -> Result<(), Exit> {
    let mut list = staged();
    let mut ready = ready.into_iter();
    while let Some((tmp, o)) = ready.next() {
        let staged_name = tmp.to_path_buf();
        let renamed = tmp.persist(&o.path);
        list.retain(|x| *x != staged_name);
        if let Err(e) = renamed {
            let _ = e.path.close();
            for (rest, _) in ready {
                list.retain(|x| x.as_path() != &*rest);
                let _ = rest.close();
            }
            return Err(Exit::failed(format!("{}: {}", o.path, e.error)));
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
