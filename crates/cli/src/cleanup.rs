//! Removing this process's temporary files when it is interrupted: on SIGHUP (a closed
//! terminal), SIGINT or SIGTERM a watcher thread deletes, in every folder registered with
//! [`watch`], the files this process may have left half-written (`.omaco-<pid>-N.tmp` of
//! `write_atomic`, the probe `.omaco-probe-<pid>.tmp`, the staging folder
//! `.omaco-stage.<pid>.tmp`), then exits with 128 + the signal (129, 130, 143) as a shell
//! expects. Files of other processes, and the finished outputs, are never touched: a rename
//! either happened (the new file is whole) or did not (the old one is intact).

use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// The folders outputs go to; the binary's only global state.
static FOLDERS: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// Starts the watcher thread. Without it the default action of the signals (die at once)
/// would leave the temporary files behind.
pub fn install() {
    use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
    let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGHUP, SIGINT, SIGTERM]) else {
        return;
    };
    let _ = std::thread::Builder::new()
        .name("omaco-signals".into())
        .spawn(move || {
            if let Some(signal) = signals.forever().next() {
                remove_temporaries();
                std::process::exit(128 + signal);
            }
        });
}

/// Registers `folder` as one that may receive this process's temporary files.
pub fn watch(folder: &Path) {
    let folder = if folder.as_os_str().is_empty() {
        PathBuf::from(".")
    } else {
        folder.to_path_buf()
    };
    if let Ok(mut list) = FOLDERS.lock()
        && !list.contains(&folder)
    {
        list.push(folder);
    }
}

/// Whether `name` is one of this process's temporary names.
fn is_ours(name: &str, pid: u32) -> bool {
    let temp = format!(".omaco-{pid}-");
    (name.starts_with(&temp) && name.ends_with(".tmp"))
        || name == format!(".omaco-probe-{pid}.tmp")
        || name == format!(".omaco-stage.{pid}.tmp")
}

fn remove_temporaries() {
    let pid = std::process::id();
    // A poisoned lock still holds the list.
    let folders = match FOLDERS.lock() {
        Ok(l) => l.clone(),
        Err(p) => p.into_inner().clone(),
    };
    for folder in folders {
        let Ok(entries) = std::fs::read_dir(&folder) else {
            continue;
        };
        for entry in entries.flatten() {
            let name = entry.file_name();
            if !name.to_str().is_some_and(|n| is_ours(n, pid)) {
                continue;
            }
            let path = entry.path();
            // A staging folder is a real folder; anything else (even a link) is unlinked.
            match entry.file_type() {
                Ok(t) if t.is_dir() => {
                    let _ = std::fs::remove_dir_all(&path);
                }
                _ => {
                    let _ = std::fs::remove_file(&path);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_this_process_names_are_ours() {
        assert!(is_ours(".omaco-42-0.tmp", 42));
        assert!(is_ours(".omaco-42-17.tmp", 42));
        assert!(is_ours(".omaco-probe-42.tmp", 42));
        assert!(is_ours(".omaco-stage.42.tmp", 42));
        assert!(!is_ours(".omaco-421-0.tmp", 42));
        assert!(!is_ours(".omaco-43-0.tmp", 42));
        assert!(!is_ours("plan.json", 42));
        assert!(!is_ours(".omaco-42-0.json", 42));
    }

    #[test]
    fn the_handler_removes_only_this_process_temporaries() {
        let dir = std::env::temp_dir().join(format!("omaco-cleanup-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let pid = std::process::id();
        let ours = [
            format!(".omaco-{pid}-0.tmp"),
            format!(".omaco-probe-{pid}.tmp"),
        ];
        for n in &ours {
            std::fs::write(dir.join(n), b"partial").unwrap();
        }
        let stage = dir.join(format!(".omaco-stage.{pid}.tmp"));
        std::fs::create_dir_all(&stage).unwrap();
        std::fs::write(stage.join("a.svg"), b"x").unwrap();
        let theirs = [format!(".omaco-{}-0.tmp", pid + 1), "plan.json".to_string()];
        for n in &theirs {
            std::fs::write(dir.join(n), b"keep").unwrap();
        }
        watch(&dir);
        remove_temporaries();
        let mut left: Vec<String> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        left.sort();
        let mut want = theirs.to_vec();
        want.sort();
        assert_eq!(left, want);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
