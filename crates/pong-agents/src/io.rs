//! Bytes into files, shared by the crates above: files written atomically (a temporary file
//! beside the target, flushed to disk, renamed over the target, and the directory flushed too,
//! so that a reader never sees half a file and a crash loses nothing that was complete), the
//! safetensors layout of checkpoints, and a hash of bytes that stays the same everywhere.

use std::io::Write;
use std::path::Path;

/// Writes `bytes` to `path` atomically (creating the parent directory if needed). The file
/// gets the permissions a newly created file gets (0666 less the umask on Unix).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    std::fs::create_dir_all(dir)?;
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    let prefix = format!(".{name}.");
    let mut builder = tempfile::Builder::new();
    builder.prefix(&prefix).suffix(".tmp");
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        builder.permissions(std::fs::Permissions::from_mode(0o666));
    }
    // In the target's directory, so that the rename stays on one file system.
    let mut tmp = builder.tempfile_in(dir)?;
    tmp.write_all(bytes)?;
    tmp.as_file().sync_all()?;
    tmp.persist(path).map_err(|e| e.error)?;
    // The rename itself is durable once the directory is.
    if let Ok(d) = std::fs::File::open(dir) {
        let _ = d.sync_all();
    }
    Ok(())
}

/// FNV-1a, 64 bits: a hash of bytes that stays the same across Rust versions and machines.
pub fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// One tensor of a safetensors file: name, dtype (`F32`, `F64`, `U8`, `U64`), shape, raw
/// little-endian bytes.
pub(crate) struct Tensor<'a> {
    pub name: &'a str,
    pub dtype: &'static str,
    pub shape: Vec<usize>,
    pub bytes: &'a [u8],
}

/// The bytes of a safetensors file with these tensors and metadata, laid out the same way
/// every time (keys sorted, tensors in name order), so that equal contents give equal files.
pub(crate) fn safetensors_bytes(
    tensors: &mut [Tensor<'_>],
    metadata: &std::collections::BTreeMap<String, String>,
) -> Vec<u8> {
    use serde_json::{json, Map, Value};
    tensors.sort_by(|a, b| a.name.cmp(b.name));
    let mut header = Map::new();
    if !metadata.is_empty() {
        header.insert("__metadata__".into(), json!(metadata));
    }
    let mut offset = 0usize;
    for t in tensors.iter() {
        let end = offset + t.bytes.len();
        header.insert(
            t.name.to_string(),
            json!({"dtype": t.dtype, "shape": t.shape, "data_offsets": [offset, end]}),
        );
        offset = end;
    }
    let mut text = Value::Object(header).to_string().into_bytes();
    while !(text.len()).is_multiple_of(8) {
        text.push(b' ');
    }
    let mut out = Vec::with_capacity(8 + text.len() + offset);
    out.extend((text.len() as u64).to_le_bytes());
    out.extend(text);
    for t in tensors.iter() {
        out.extend_from_slice(t.bytes);
    }
    out
}

/// The bytes of a safetensors file of f32 tensors `(name, shape, little-endian bytes)` and
/// `metadata` ([`safetensors_bytes`]).
pub(crate) fn f32_safetensors_bytes(
    data: &[(String, Vec<usize>, Vec<u8>)],
    metadata: &std::collections::BTreeMap<String, String>,
) -> Vec<u8> {
    let mut tensors: Vec<Tensor<'_>> = data
        .iter()
        .map(|(name, shape, bytes)| Tensor {
            name,
            dtype: "F32",
            shape: shape.clone(),
            bytes,
        })
        .collect();
    safetensors_bytes(&mut tensors, metadata)
}

/// The little-endian bytes of `values`, as safetensors stores f32 tensors.
pub(crate) fn f32_bytes(values: &[f32]) -> Vec<u8> {
    values.iter().flat_map(|v| v.to_le_bytes()).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv1a_reference_values() {
        // The FNV-1a 64 test vectors (draft-eastlake-fnv): "" and "a".
        assert_eq!(fnv1a(b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a(b"a"), 0xaf63_dc4c_8601_ec8c);
    }

    #[test]
    fn atomic_writes_replace_whole_files_and_leave_nothing_behind() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("sub").join("a.txt");
        write_atomic(&path, b"one").unwrap();
        write_atomic(&path, b"two").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"two");
        let names: Vec<_> = std::fs::read_dir(dir.path().join("sub")).unwrap().collect();
        assert_eq!(names.len(), 1, "no temporary file is left behind");
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            let mode = std::fs::metadata(&path).unwrap().permissions().mode();
            let plain = dir.path().join("plain.txt");
            std::fs::write(&plain, b"x").unwrap();
            let want = std::fs::metadata(&plain).unwrap().permissions().mode();
            assert_eq!(
                mode, want,
                "the same permissions as a file made with File::create"
            );
        }
        // A target that is a directory fails, and the temporary file goes.
        assert!(write_atomic(&dir.path().join("sub"), b"x").is_err());
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 2);
    }
}
