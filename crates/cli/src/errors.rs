//! The one place where errors become what a user reads: every library error is mapped to
//! a message that names the file (and the key and line where the library knows them), and
//! every failure ends as one line on stderr, `omaco: error: <message>`, with exit code 2.

use std::io;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Error, anyhow};
use omaco_model::planfile::PlanFileError;
use omaco_model::scenario::file::ScenarioError;

/// Exit code of bad input (and of every other failure).
pub const BAD_INPUT: u8 = 2;
/// Exit code of `verify` when the plan breaks a constraint or a claim does not hold.
pub const CHECK_FAILED: u8 = 1;

/// `eprintln!` that never panics: stderr may be closed or full (`2> /dev/full`), and a
/// message that cannot be shown must not turn the exit code into an abort.
macro_rules! say {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr(), $($t)*);
    }};
}
#[allow(unused_imports)] // the Python package compiles this module and writes no lines itself
pub(crate) use say;

/// Prints `e` as one line and gives the exit code of bad input.
pub fn report(e: &Error) -> ExitCode {
    say!("omaco: error: {}", one_line(&format!("{e:#}")));
    ExitCode::from(BAD_INPUT)
}

/// Joins the lines of a message, dropping the source snippets some parsers add.
pub(crate) fn one_line(s: &str) -> String {
    let parts: Vec<&str> = s
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty())
        // Snippet lines of the TOML parser: ` |`, `3 | key = 1`, `  ^^^`.
        .filter(|l| !(l.starts_with('|') || l.starts_with('^') || is_snippet_line(l)))
        .collect();
    parts.join(" ")
}

fn is_snippet_line(l: &str) -> bool {
    match l.split_once(" |") {
        Some((n, _)) => !n.is_empty() && n.chars().all(|c| c.is_ascii_digit()),
        None => false,
    }
}

/// Clap's own errors: help and version go to stdout with exit 0; a usage error becomes
/// one line with exit 2.
pub fn clap_exit(e: clap::Error) -> ExitCode {
    use clap::error::ErrorKind::*;
    match e.kind() {
        DisplayHelp | DisplayVersion => {
            let _ = e.print();
            ExitCode::SUCCESS
        }
        MissingSubcommand | DisplayHelpOnMissingArgumentOrSubcommand => {
            say!(
                "omaco: error: a subcommand is required (solve, verify, evaluate, compare, \
                 plot, export, import-graph, view, size); see omaco --help"
            );
            ExitCode::from(BAD_INPUT)
        }
        _ => {
            // Clap's message: "error: ...", maybe detail lines and tips, then "Usage:".
            let text = e.render().to_string();
            let lines: Vec<&str> = text
                .lines()
                .map(str::trim)
                .take_while(|l| !l.starts_with("Usage:") && !l.starts_with("For more"))
                .filter(|l| !l.is_empty())
                .collect();
            let mut joined = String::new();
            for l in lines {
                if !joined.is_empty() {
                    joined.push_str(if joined.ends_with(':') { " " } else { "; " });
                }
                joined.push_str(l);
            }
            let message = joined.strip_prefix("error: ").unwrap_or(&joined);
            let message = if message.is_empty() {
                "bad command line"
            } else {
                message
            };
            say!("omaco: error: {message} (see --help)");
            ExitCode::from(BAD_INPUT)
        }
    }
}

/// A panic is a bug; still one line, no backtrace.
pub fn install_panic_hook() {
    std::panic::set_hook(Box::new(|info| {
        let what = info
            .payload()
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| info.payload().downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "panic".into());
        let at = info
            .location()
            .map(|l| format!(" at {}:{}", l.file(), l.line()))
            .unwrap_or_default();
        say!("omaco: error: internal error{at}: {what} (please report this bug)");
    }));
}

/// Why a file could not be read, with what it should have been.
fn read_failure(path: &str, e: &io::Error, what: &str) -> Error {
    match e.kind() {
        io::ErrorKind::NotFound => anyhow!("{path}: no such file (expected a {what})"),
        io::ErrorKind::IsADirectory => anyhow!("{path}: is a directory, expected a {what}"),
        io::ErrorKind::PermissionDenied => anyhow!("{path}: permission denied"),
        io::ErrorKind::InvalidData => anyhow!("{path}: not a text file (expected a {what})"),
        // A FIFO, a device, a socket (never read: it could block or never end).
        io::ErrorKind::InvalidInput => anyhow!("{path}: {e} (expected a {what})"),
        io::ErrorKind::FileTooLarge => anyhow!("{path}: {e} for a {what}"),
        _ => anyhow!("{path}: cannot read the {what}: {e}"),
    }
}

/// A file that must be read and is a folder, or is missing, gets its message before any
/// library sees it (the same wording as [`read_failure`]).
pub fn expect_file(path: &Path, what: &str) -> Result<(), Error> {
    match std::fs::metadata(path) {
        Ok(m) if m.is_dir() => Err(anyhow!(
            "{}: is a directory, expected a {what}",
            path.display()
        )),
        Ok(_) => Ok(()),
        Err(e) => Err(read_failure(&path.display().to_string(), &e, what)),
    }
}

/// A scenario file (or imported map) that was refused.
pub fn scenario(e: ScenarioError) -> Error {
    match &e {
        ScenarioError::Io { path, source } => read_failure(path, source, "scenario file"),
        _ => anyhow!("{e}"),
    }
}

/// A map of `import-graph` that could not be read or made a scenario. The scenario keys
/// that its flags set are named by flag.
pub fn map(e: ScenarioError) -> Error {
    if let ScenarioError::Io { path, source } = &e {
        return read_failure(path, source, "patrolling_sim map");
    }
    let text = e.to_string();
    if let Some(at) = e.location() {
        let flag = match at.key.as_str() {
            "fleet.uavs" => Some("--uavs"),
            "horizon.steps" => Some("--steps"),
            "periods" => Some("--period"),
            "world.segment_length" => Some("--scale"),
            _ => None,
        };
        let prefix = at.to_string();
        if let (Some(flag), Some(rest)) = (flag, text.strip_prefix(&prefix)) {
            return anyhow!("{}: {flag}: {rest}", at.file);
        }
    }
    anyhow!("{text}")
}

/// A plan file that could not be read or used.
pub fn plan_file(e: PlanFileError) -> Error {
    match &e {
        PlanFileError::Io { path, source } => read_failure(path, source, "plan file"),
        PlanFileError::Json {
            path,
            line,
            column,
            message,
        } => {
            // serde_json ends its message with "at line L column C"; the prefix says it.
            let message = match message.rfind(" at line ") {
                Some(i) => &message[..i],
                None => message,
            };
            anyhow!("{path}:{line}:{column}: not a valid plan file: {message}")
        }
        _ => anyhow!("{e}"),
    }
}

/// The discretisation of a scenario failed.
pub fn model(e: omaco_model::Error, file: &str) -> Error {
    match e {
        omaco_model::Error::Scenario(s) => scenario(s),
        omaco_model::Error::PlanFile(p) => plan_file(p),
        other => anyhow!("{file}: {other}"),
    }
}

/// Where the planner name came from, for the message of an unknown one.
#[derive(Debug, Clone, Copy)]
pub enum PlannerSource<'a> {
    Flag(&'static str),
    /// A located key, `file:12: solver.name`.
    At(&'a str),
}

/// A planner that could not be made or could not run.
pub fn solver(e: omaco_solver::Error, from: PlannerSource<'_>) -> Error {
    match (&e, from) {
        (omaco_solver::Error::UnknownPlanner { .. }, PlannerSource::Flag(flag)) => {
            anyhow!("{flag}: {e}")
        }
        (omaco_solver::Error::UnknownPlanner { .. }, PlannerSource::At(at)) => {
            anyhow!("{at}: {e}")
        }
        _ => anyhow!("{e}"),
    }
}

/// A figure could not be drawn or written.
pub fn figure(e: omaco_repro::figures::FigureError) -> Error {
    anyhow!("plot: {e}")
}

/// A file or folder could not be written.
pub fn write(path: &Path, e: &io::Error) -> Error {
    let p = path.display();
    let folder = folder_of(path);
    match e.kind() {
        io::ErrorKind::NotFound if !folder.is_dir() => match missing_folder(&folder) {
            Some(why) => anyhow!("cannot write {p}: {why}"),
            None => anyhow!(
                "cannot write {p}: folder {} does not exist",
                folder.display()
            ),
        },
        // The folder is there but refuses new names: /proc and other virtual file systems.
        io::ErrorKind::NotFound => anyhow!(
            "cannot write {p}: folder {} does not accept new files (a virtual file system?)",
            folder.display()
        ),
        io::ErrorKind::NotADirectory => match missing_folder(&folder) {
            Some(why) => anyhow!("cannot write {p}: {why}"),
            None => anyhow!("cannot write {p}: a part of the path is a file, not a folder"),
        },
        io::ErrorKind::PermissionDenied => anyhow!("cannot write {p}: permission denied"),
        io::ErrorKind::ReadOnlyFilesystem => {
            anyhow!(
                "cannot write {p}: {} is on a read-only file system",
                folder.display()
            )
        }
        io::ErrorKind::IsADirectory => anyhow!("cannot write {p}: it is a directory"),
        io::ErrorKind::InvalidInput => anyhow!("cannot write {p}: {e}"),
        _ => anyhow!("cannot write {p}: {e}"),
    }
}

/// The folder a file `path` would be created in (`.` for a bare name).
fn folder_of(path: &Path) -> PathBuf {
    path.parent()
        .filter(|d| !d.as_os_str().is_empty())
        .map(Path::to_path_buf)
        .unwrap_or_else(|| PathBuf::from("."))
}

/// Why `folder` cannot hold files: the first part of it that is a file, or the first that
/// is missing. `None` if it is a folder.
fn missing_folder(folder: &Path) -> Option<String> {
    let mut so_far = PathBuf::new();
    for part in folder.components() {
        so_far.push(part);
        match std::fs::metadata(&so_far) {
            Ok(m) if m.is_dir() => continue,
            Ok(m) => {
                return Some(format!(
                    "{} is {}, not a folder",
                    so_far.display(),
                    omaco_graph::input::kind_of(&m)
                ));
            }
            Err(_) => return Some(format!("folder {} does not exist", so_far.display())),
        }
    }
    None
}

/// Checks, before any work, that `path` can be a file to write: not a folder, not a
/// special file (a FIFO, a device, `/dev/stdout`), and in a folder that exists and takes
/// new files (a probe file is created and removed, so that a read-only mount fails now
/// rather than after the search). Registers the folder for the removal of temporary files
/// on SIGINT/SIGTERM.
pub fn writable_file(path: &Path, flag: &str) -> Result<(), Error> {
    if path.is_dir() {
        return Err(anyhow!(
            "{flag} {}: is a directory; give a file name",
            path.display()
        ));
    }
    // `newdir/` has the file name `newdir` to Path, but no file can be created there.
    if path.file_name().is_none() || path.as_os_str().to_string_lossy().ends_with('/') {
        return Err(anyhow!(
            "{flag} {}: names a folder, not a file; give a file name",
            path.display()
        ));
    }
    let folder = folder_of(path);
    if let Some(why) = missing_folder(&folder) {
        return Err(anyhow!("{flag} {}: {why}", path.display()));
    }
    if let Err(e) = omaco_model::planfile::check_output(path) {
        return Err(anyhow!("{flag} {}: {e}", path.display()));
    }
    writable_folder(&folder).map_err(|why| anyhow!("{flag} {}: {why}", path.display()))?;
    crate::cleanup::watch(&folder);
    Ok(())
}

/// Refuses an output that is one of the command's input files (the same file by device
/// and inode: a hard link or another spelling of the path counts): writing it would
/// replace the input the command reads (`solve s.toml --out s.toml`).
pub fn not_an_input(out: &Path, flag: &str, inputs: &[(&Path, &str)]) -> Result<(), Error> {
    use std::os::unix::fs::MetadataExt;
    let Ok(o) = std::fs::metadata(out) else {
        return Ok(()); // a new name cannot be an input
    };
    for (input, what) in inputs {
        if let Ok(i) = std::fs::metadata(input)
            && (i.dev(), i.ino()) == (o.dev(), o.ino())
        {
            return Err(anyhow!(
                "{flag} {}: is the input {what} {}; writing there would replace it, give \
                 another name",
                out.display(),
                input.display()
            ));
        }
    }
    Ok(())
}

/// Creates and removes a probe file in `folder` (with O_EXCL: nothing existing is
/// touched); says why not if it cannot.
pub fn writable_folder(folder: &Path) -> Result<(), String> {
    let probe = folder.join(format!(".omaco-probe-{}.tmp", std::process::id()));
    match std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&probe)
    {
        Ok(f) => {
            drop(f);
            let _ = std::fs::remove_file(&probe);
            Ok(())
        }
        Err(e) => {
            let f = folder.display();
            Err(match e.kind() {
                io::ErrorKind::ReadOnlyFilesystem => {
                    format!("folder {f} is on a read-only file system")
                }
                io::ErrorKind::PermissionDenied => {
                    format!("no file can be created in folder {f} (permission denied)")
                }
                io::ErrorKind::NotFound => {
                    format!("folder {f} does not accept new files (a virtual file system?)")
                }
                _ => format!("no file can be created in folder {f}: {e}"),
            })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_become_one_line() {
        let toml =
            "x.toml:3: world: unknown key `foo`\n  |\n3 | foo = 1\n  | ^^^\nexpected one of `a`";
        assert_eq!(
            one_line(toml),
            "x.toml:3: world: unknown key `foo` expected one of `a`"
        );
        assert_eq!(one_line("a\n\nb"), "a b");
    }
}
