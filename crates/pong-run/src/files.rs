//! Files of a run: written atomically ([`pong_agents::io::write_atomic`]), read with errors
//! that name the file.

use crate::Error;
use std::path::Path;

/// Writes `bytes` to `path` atomically (creating the parent directory if needed); the error
/// names the file.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), Error> {
    pong_agents::io::write_atomic(path, bytes).map_err(|e| Error::io(path, e))
}

/// Writes `text` to `path` atomically.
pub fn write_text(path: &Path, text: &str) -> Result<(), Error> {
    write_atomic(path, text.as_bytes())
}

/// Reads a text file; the error names it.
pub fn read_text(path: &Path) -> Result<String, Error> {
    std::fs::read_to_string(path).map_err(|e| Error::io(path, e))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn replaces_whole_files_and_names_the_file_on_error() {
        let dir = std::env::temp_dir().join(format!("pong-run-files-{}", std::process::id()));
        let path = dir.join("sub").join("a.txt");
        write_text(&path, "one").unwrap();
        write_text(&path, "two").unwrap();
        assert_eq!(read_text(&path).unwrap(), "two");
        let names: Vec<_> = std::fs::read_dir(dir.join("sub")).unwrap().collect();
        assert_eq!(names.len(), 1, "no temporary file is left behind");
        let e = read_text(&dir.join("missing.txt")).unwrap_err().to_string();
        assert!(e.contains("missing.txt"), "{e}");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
