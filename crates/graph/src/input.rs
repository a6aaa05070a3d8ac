//! Reading an input file (a scenario, a map, a plan file) safely: regular files only, and
//! no more than a limit. `/dev/zero` would otherwise be read until memory runs out, and a
//! FIFO without a writer would block for ever, so the file is opened non-blocking and its
//! type checked on the open descriptor (no race with a swap of the path) before any read.

use std::fs::File;
use std::io::{self, Read, Seek, SeekFrom};
use std::path::Path;

/// Scenario and map files larger than this are refused (a 300 × 300 grid map is ~10 MB).
pub const MAX_TEXT_BYTES: u64 = 64 * 1024 * 1024;

/// Reads `path` as UTF-8 text if it is a regular file of at most `limit` bytes.
///
/// Errors: `IsADirectory`; `InvalidInput` for a FIFO, device or socket (the message names
/// which); `FileTooLarge` over the limit; `InvalidData` for text that is not UTF-8; and
/// whatever opening the file gives (`NotFound`, `PermissionDenied`).
pub fn read_text(path: &Path, limit: u64) -> io::Result<String> {
    let mut text = String::new();
    open_limited(path, limit)?.read_to_string(&mut text)?;
    Ok(text)
}

/// A regular file read through a limit: reading past `limit` bytes fails with
/// `FileTooLarge`, whatever the length was when it was opened (it may grow while read, or
/// be 0 for /proc files). For readers that parse as they read instead of holding the text.
#[derive(Debug)]
pub struct Limited {
    file: File,
    size: u64,
    limit: u64,
    read: u64,
}

/// Opens `path` for reading at most `limit` bytes, with the checks and errors of
/// [`read_text`] but for UTF-8, which is the parser's to check.
pub fn open_limited(path: &Path, limit: u64) -> io::Result<Limited> {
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
    Ok(Limited {
        size: meta.len(),
        file,
        limit,
        read: 0,
    })
}

impl Limited {
    /// The same file from its first byte, with the whole limit again (a second pass).
    pub fn again(&self) -> io::Result<Limited> {
        let mut file = self.file.try_clone()?;
        file.seek(SeekFrom::Start(0))?;
        Ok(Limited {
            file,
            size: self.size,
            limit: self.limit,
            read: 0,
        })
    }

    /// The file's length when it was opened (0 for /proc files, whatever they hold).
    pub fn size(&self) -> u64 {
        self.size
    }
}

impl Read for Limited {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        // One byte past the limit is read to tell a file of exactly `limit` bytes from a
        // longer one.
        let room = (self.limit + 1 - self.read).min(buf.len() as u64) as usize;
        let n = self.file.read(&mut buf[..room])?;
        self.read += n as u64;
        if self.read > self.limit {
            return Err(too_large(self.limit));
        }
        Ok(n)
    }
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
        format!("larger than the limit of {}", size_text(limit)),
    )
}

/// `64 MiB`, `1 GiB`, or `1000 bytes` where the size is no whole number of either.
pub fn size_text(bytes: u64) -> String {
    const MIB: u64 = 1024 * 1024;
    match bytes {
        0 => "0 bytes".to_string(),
        b if b % (1024 * MIB) == 0 => format!("{} GiB", b / (1024 * MIB)),
        b if b % MIB == 0 => format!("{} MiB", b / MIB),
        b => format!("{b} bytes"),
    }
}

/// Bytes in binary units, rounded for a message: `512 MiB`, `2.7 GiB`, `3.1e6 TiB`.
pub fn size_approx(b: f64) -> String {
    const UNITS: [&str; 5] = ["B", "KiB", "MiB", "GiB", "TiB"];
    let mut v = b;
    let mut u = 0;
    while v >= 1024.0 && u + 1 < UNITS.len() {
        v /= 1024.0;
        u += 1;
    }
    if v >= 1e4 {
        format!("{v:.1e} {}", UNITS[u])
    } else if v >= 10.0 || u == 0 {
        format!("{v:.0} {}", UNITS[u])
    } else {
        format!("{v:.1} {}", UNITS[u])
    }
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
        // A limited read stops one byte past the limit.
        std::fs::write(&p, "0123456789").unwrap();
        let mut all = Vec::new();
        let file = open_limited(&p, 10).unwrap();
        file.again().unwrap().read_to_end(&mut all).unwrap();
        assert_eq!(all, b"0123456789");
        // Opened under a limit it fits, then grown past it: refused while reading.
        let mut f = open_limited(&p, 11).unwrap();
        std::fs::write(&p, "0123456789ab").unwrap();
        let e = f.read_to_end(&mut Vec::new()).unwrap_err();
        assert_eq!(e.kind(), io::ErrorKind::FileTooLarge);
        assert_eq!(e.to_string(), "larger than the limit of 11 bytes");
        // A second pass starts again from the first byte, with the whole limit.
        let mut f = open_limited(&p, 12).unwrap();
        let mut first = [0u8; 4];
        f.read_exact(&mut first).unwrap();
        let mut again = Vec::new();
        f.again().unwrap().read_to_end(&mut again).unwrap();
        assert_eq!(again, b"0123456789ab");
        let e = open_limited(&p, 11).unwrap_err();
        assert_eq!(e.kind(), io::ErrorKind::FileTooLarge);
        assert_eq!(size_text(64 * 1024 * 1024), "64 MiB");
        assert_eq!(size_text(2 << 30), "2 GiB");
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
