//! Reading the files a user names without hanging or exhausting memory: only
//! regular files are read (not `/dev/zero`, a FIFO, a directory or the
//! process's own output pipe), and never more than a stated limit.

use std::fmt;
use std::io::Read;
use std::path::{Path, PathBuf};

/// Largest model file read (bytes); the largest bundled model is ~10 kB.
pub const MODEL_FILE_LIMIT: u64 = 16 << 20;
/// Largest trajectory CSV read (bytes).
pub const CSV_FILE_LIMIT: u64 = 1 << 30;

/// Why a file was not read.
#[derive(Debug)]
pub enum ReadError {
    /// A directory where a file was expected.
    Directory(PathBuf),
    /// A device, FIFO or socket: reading it may never end.
    NotRegular(PathBuf),
    /// Larger than the limit.
    TooLarge {
        /// The file.
        path: PathBuf,
        /// The limit (bytes).
        limit: u64,
    },
    /// Opening or reading failed.
    Io {
        /// The file.
        path: PathBuf,
        /// The error of the operating system.
        source: std::io::Error,
    },
}

impl fmt::Display for ReadError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ReadError::Directory(p) => write!(f, "{} is a directory, not a file", p.display()),
            ReadError::NotRegular(p) => {
                write!(f, "{} is not a regular file (a device, pipe or socket); only regular files are read", p.display())
            }
            ReadError::TooLarge { path, limit } => {
                write!(f, "{} is larger than {} MiB; refusing to read it", path.display(), limit >> 20)
            }
            ReadError::Io { path, source } => write!(f, "cannot read {}: {source}", path.display()),
        }
    }
}

impl std::error::Error for ReadError {}

/// `path` is a regular file (following symbolic links).
pub fn is_regular_file(path: &Path) -> bool {
    std::fs::metadata(path).is_ok_and(|m| m.is_file())
}

/// The bytes of the regular file `path`, at most `limit` of them.
pub fn read_regular(path: &Path, limit: u64) -> Result<Vec<u8>, ReadError> {
    let io = |source| ReadError::Io { path: path.to_path_buf(), source };
    let meta = std::fs::metadata(path).map_err(io)?;
    if meta.is_dir() {
        return Err(ReadError::Directory(path.to_path_buf()));
    }
    if !meta.is_file() {
        return Err(ReadError::NotRegular(path.to_path_buf()));
    }
    let too_large = || ReadError::TooLarge { path: path.to_path_buf(), limit };
    if meta.len() > limit {
        return Err(too_large());
    }
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    // The file may grow between the check and the read.
    std::fs::File::open(path).and_then(|f| f.take(limit + 1).read_to_end(&mut bytes)).map_err(io)?;
    if bytes.len() as u64 > limit {
        return Err(too_large());
    }
    Ok(bytes)
}

/// [`read_regular`] as UTF-8 text.
pub fn read_regular_text(path: &Path, limit: u64) -> Result<String, ReadError> {
    let bytes = read_regular(path, limit)?;
    String::from_utf8(bytes).map_err(|e| ReadError::Io {
        path: path.to_path_buf(),
        source: std::io::Error::new(std::io::ErrorKind::InvalidData, format!("not UTF-8 text ({e})")),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_bounded_regular_files_are_read() {
        let dir = std::env::temp_dir().join(format!("eomgen-files-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("a.txt");
        std::fs::write(&file, "12345").unwrap();
        assert_eq!(read_regular(&file, 5).unwrap(), b"12345");
        assert!(matches!(read_regular(&file, 4), Err(ReadError::TooLarge { .. })));
        assert!(matches!(read_regular(&dir, 100), Err(ReadError::Directory(_))));
        if Path::new("/dev/zero").exists() {
            assert!(matches!(read_regular(Path::new("/dev/zero"), 100), Err(ReadError::NotRegular(_))));
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
