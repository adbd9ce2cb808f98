//! Files written atomically: a temporary file beside the target, flushed to disk, renamed over
//! the target, and the directory flushed too, so that a reader never sees half a file and a
//! crash loses nothing that was complete.

use std::io::Write;
use std::path::Path;

/// Writes `bytes` to `path` atomically (creating the parent directory if needed).
pub(crate) fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    std::fs::create_dir_all(dir)?;
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    let tmp = dir.join(format!(".{name}.tmp-{}", std::process::id()));
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)?;
        // The rename itself is durable once the directory is.
        if let Ok(d) = std::fs::File::open(dir) {
            let _ = d.sync_all();
        }
        Ok(())
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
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
