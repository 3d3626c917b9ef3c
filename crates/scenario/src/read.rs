//! Reading an input file (a scenario or a sweep) before any parsing: regular files only, and
//! no more than [`MAX_INPUT_BYTES`].
//!
//! A FIFO with no writer would block the reader forever, a device such as `/dev/zero` never
//! ends, and a huge file costs the TOML parser seconds and gigabytes before its first error:
//! all three are refused here, with the reason, before a byte is parsed.

use std::fs::File;
use std::io::{self, Read};
use std::path::Path;

/// The largest scenario or sweep file read, in bytes (1 MiB): some 500 times the largest
/// file shipped in `scenarios/`, and small enough that parsing it takes well under a second.
pub const MAX_INPUT_BYTES: u64 = 1 << 20;

/// What a path names, for the message when it is not a regular file.
fn kind_of(meta: &std::fs::Metadata) -> &'static str {
    let t = meta.file_type();
    if t.is_dir() {
        return "a directory";
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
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
    "not a regular file"
}

fn not_regular(meta: &std::fs::Metadata) -> io::Error {
    io::Error::new(
        io::ErrorKind::InvalidInput,
        format!(
            "it is {}, not a regular file: input files are read only from regular files",
            kind_of(meta)
        ),
    )
}

fn too_large(size: u64) -> io::Error {
    io::Error::new(
        io::ErrorKind::InvalidData,
        format!(
            "it is {size} bytes, more than the limit of {MAX_INPUT_BYTES} bytes (1 MiB) for an input file"
        ),
    )
}

/// The bytes of the regular file at `path`, at most [`MAX_INPUT_BYTES`] of them.
///
/// The file type is checked before the file is opened (opening a FIFO with no writer blocks),
/// and again on the open handle; the read itself stops one byte past the limit, so a file
/// that grows while it is read is refused too.
pub fn read_input_file(path: &Path) -> io::Result<Vec<u8>> {
    let meta = std::fs::metadata(path)?;
    if !meta.is_file() {
        return Err(not_regular(&meta));
    }
    if meta.len() > MAX_INPUT_BYTES {
        return Err(too_large(meta.len()));
    }
    let file = File::open(path)?;
    let meta = file.metadata()?;
    if !meta.is_file() {
        return Err(not_regular(&meta));
    }
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    file.take(MAX_INPUT_BYTES + 1).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > MAX_INPUT_BYTES {
        return Err(too_large(bytes.len() as u64));
    }
    Ok(bytes)
}

/// Where the first invalid UTF-8 sequence of an input is.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Utf8Fault {
    /// Byte offset of the first byte that is not UTF-8.
    pub offset: usize,
    /// 1-based line of that byte.
    pub line: usize,
    /// 1-based column (in characters) of that byte.
    pub column: usize,
    /// The text with every invalid sequence replaced by U+FFFD (the same up to `offset`), for
    /// showing the line.
    pub lossy: String,
}

/// `bytes` as text, or where its first invalid UTF-8 sequence is.
pub fn utf8_text(bytes: &[u8]) -> Result<&str, Utf8Fault> {
    std::str::from_utf8(bytes).map_err(|e| {
        let offset = e.valid_up_to();
        let lossy = String::from_utf8_lossy(bytes).into_owned();
        let (line, column) = crate::diagnostic::line_column(&lossy, offset);
        Utf8Fault {
            offset,
            line,
            column,
            lossy,
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn utf8_fault_is_located_in_lines_and_characters() {
        let bytes = b"a = 1\nb = \"\xc3\xa9\xff\"\n";
        let f = utf8_text(bytes).unwrap_err();
        assert_eq!(f.offset, 13);
        assert_eq!((f.line, f.column), (2, 7));
        assert!(utf8_text(b"ok = 1\n").is_ok());
    }
}
