//! Reading an input file (a scenario, a map, a plan file) safely: regular files only, and
//! no more than a limit. `/dev/zero` would otherwise be read until memory runs out, and a
//! FIFO without a writer would block for ever, so the file is opened non-blocking and its
//! type checked on the open descriptor (no race with a swap of the path) before any read.

use std::fs::File;
use std::io::{self, Read};
use std::path::Path;

/// Scenario and map files larger than this are refused (a 300 × 300 grid map is ~10 MB).
pub const MAX_TEXT_BYTES: u64 = 64 * 1024 * 1024;

/// Reads `path` as UTF-8 text if it is a regular file of at most `limit` bytes.
///
/// Errors: `IsADirectory`; `InvalidInput` for a FIFO, device or socket (the message names
/// which); `FileTooLarge` over the limit; `InvalidData` for text that is not UTF-8; and
/// whatever opening the file gives (`NotFound`, `PermissionDenied`).
pub fn read_text(path: &Path, limit: u64) -> io::Result<String> {
    let file = match open_nonblocking(path) {
        Ok(f) => f,
        // A socket cannot be opened at all (ENXIO): say what it is, not why open failed.
        Err(e) => match std::fs::metadata(path) {
            Ok(meta) if !meta.is_file() && !meta.is_dir() => return Err(not_regular(&meta)),
            _ => return Err(e),
        },
    };
    let meta = file.metadata()?;
    if meta.is_dir() {
        return Err(io::Error::new(
            io::ErrorKind::IsADirectory,
            "is a directory",
        ));
    }
    if !meta.is_file() {
        return Err(not_regular(&meta));
    }
    if meta.len() > limit {
        return Err(too_large(limit));
    }
    // The length may grow while reading (or be 0 for /proc files): read at most limit + 1.
    let mut text = String::new();
    file.take(limit.saturating_add(1))
        .read_to_string(&mut text)?;
    if text.len() as u64 > limit {
        return Err(too_large(limit));
    }
    Ok(text)
}

fn not_regular(meta: &std::fs::Metadata) -> io::Error {
    io::Error::new(
        io::ErrorKind::InvalidInput,
        format!("is {}, not a regular file", kind_of(meta)),
    )
}

fn too_large(limit: u64) -> io::Error {
    io::Error::new(
        io::ErrorKind::FileTooLarge,
        format!("larger than the limit of {} MiB", limit / (1024 * 1024)),
    )
}

#[cfg(unix)]
fn open_nonblocking(path: &Path) -> io::Result<File> {
    use std::os::unix::fs::OpenOptionsExt;
    // O_NONBLOCK only matters for FIFOs (and devices): opening one without a writer would
    // block. Reads of regular files ignore it.
    std::fs::OpenOptions::new()
        .read(true)
        .custom_flags(libc::O_NONBLOCK)
        .open(path)
}

#[cfg(not(unix))]
fn open_nonblocking(path: &Path) -> io::Result<File> {
    File::open(path)
}

/// "a FIFO", "a character device", ... for messages.
pub fn kind_of(meta: &std::fs::Metadata) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        let t = meta.file_type();
        if t.is_fifo() {
            return "a FIFO (named pipe)";
        }
        if t.is_char_device() {
            return "a character device";
        }
        if t.is_block_device() {
            return "a block device";
        }
        if t.is_socket() {
            return "a socket";
        }
    }
    if meta.is_dir() {
        "a directory"
    } else if meta.is_symlink() {
        "a symbolic link"
    } else if meta.is_file() {
        "a regular file"
    } else {
        "a special file"
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn regular_files_are_read_and_limited() {
        let dir = std::env::temp_dir().join(format!("omaco-input-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("a.txt");
        std::fs::write(&p, "hello").unwrap();
        assert_eq!(read_text(&p, 5).unwrap(), "hello");
        let e = read_text(&p, 4).unwrap_err();
        assert_eq!(e.kind(), io::ErrorKind::FileTooLarge);
        let e = read_text(&dir, 100).unwrap_err();
        assert_eq!(e.kind(), io::ErrorKind::IsADirectory);
        std::fs::write(&p, [0xff, 0xfe]).unwrap();
        assert_eq!(
            read_text(&p, 5).unwrap_err().kind(),
            io::ErrorKind::InvalidData
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[cfg(unix)]
    #[test]
    fn devices_are_refused_without_reading() {
        let e = read_text(Path::new("/dev/zero"), MAX_TEXT_BYTES).unwrap_err();
        assert_eq!(e.kind(), io::ErrorKind::InvalidInput);
        assert!(e.to_string().contains("character device"), "{e}");
    }
}
