//! Names that become directory names: a scenario's `name` (`out/NAME`) and a sweep's
//! (`out/sweeps/NAME`). They must be plain file names, so that the default output directory
//! is a child of its parent and nothing is ever written beside or above it.

use std::path::{Component, Path, PathBuf};

/// The longest name, in bytes: the usual file-name limit (`NAME_MAX`) of Linux and macOS
/// file systems.
pub const MAX_NAME_BYTES: usize = 255;

/// What `allowed` says for a name in messages.
pub const PLAIN_NAME: &str =
    "a plain file name: not empty, not `.` or `..`, without `/`, `\\` or control characters, at most 255 bytes";

/// Why `name` cannot be a plain file name, or `None` if it can.
pub fn name_fault(name: &str) -> Option<&'static str> {
    if name.trim().is_empty() {
        return Some("it is empty");
    }
    if name == "." || name == ".." {
        return Some("it names a directory itself, not a file in it");
    }
    if name.contains(['/', '\\']) {
        return Some("it contains a path separator");
    }
    if name.chars().any(char::is_control) {
        return Some("it contains a control character");
    }
    if name.len() > MAX_NAME_BYTES {
        return Some("it is longer than 255 bytes");
    }
    // The resolved path, not the string: `parent/name` must be exactly one normal component
    // below `parent`.
    let mut components = Path::new(name).components();
    match (components.next(), components.next()) {
        (Some(Component::Normal(c)), None) if c == name => None,
        _ => Some("it does not resolve to a single file name"),
    }
}

/// `parent/name`, the default output directory of `name`, checked to resolve to a child of
/// `parent`; the error says why not.
pub fn out_dir_under(parent: &Path, name: &str) -> Result<PathBuf, String> {
    let fault = |why: &str| {
        format!(
            "the name {name:?} cannot name the default output directory {}: {why}; \
             allowed: {PLAIN_NAME} (or give --out)",
            parent.join(name).display()
        )
    };
    if let Some(why) = name_fault(name) {
        return Err(fault(why));
    }
    let dir = parent.join(name);
    if dir.parent() != Some(parent) || dir.file_name() != Some(name.as_ref()) {
        return Err(fault(
            "it does not resolve to a directory inside the parent",
        ));
    }
    Ok(dir)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_plain_names_pass() {
        for ok in ["t", "fig05 trapezoid", "a.b", "-x", "é", "..a", "a.."] {
            assert_eq!(name_fault(ok), None, "{ok}");
            assert_eq!(
                out_dir_under(Path::new("out"), ok).unwrap(),
                Path::new("out").join(ok)
            );
        }
        let long = "x".repeat(256);
        for bad in [
            "", " ", ".", "..", "../x", "a/b", "a\\b", "/abs", "a\nb", "a\0b", &long,
        ] {
            assert!(name_fault(bad).is_some(), "{bad:?}");
            assert!(out_dir_under(Path::new("out"), bad).is_err(), "{bad:?}");
        }
    }
}
