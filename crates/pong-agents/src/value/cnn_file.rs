//! A convolutional net ([`Cnn`]) as a safetensors file that PyTorch loads as it is: the tensor
//! names are those of `torch.nn.Sequential(Conv2d, ReLU, …, Flatten, Linear, ReLU, …, Linear)`'s
//! `state_dict` (`"0.weight"` `[out, in, k, k]`, `"0.bias"`, …, a dense layer's weight
//! `[out, in]`), so `seq.load_state_dict(safetensors.torch.load_file(path))` fills the
//! Sequential that `pongsearch.torch_io.cnn_to_torch` builds from the metadata: `format`
//! (`pongsearch-cnn/1`), `shape` (the [`CnnShape`] as JSON) and any extra entries.

#![deny(clippy::unwrap_used, clippy::expect_used)]

use super::CheckpointError;
use crate::io::{f32_bytes, f32_safetensors_bytes, write_atomic};
use crate::nn::{Cnn, CnnShape};
use safetensors::tensor::{Dtype, SafeTensors};
use std::collections::BTreeMap;
use std::path::Path;

/// The `format` entry of a CNN file.
pub const CNN_FORMAT: &str = "pongsearch-cnn/1";

/// The most parameters a CNN file may hold (checked from the shape before anything is made).
pub const MAX_CNN_PARAMS: usize = 1 << 26;

/// The `Sequential` index of each parameter tensor of `shape`'s net, in [`Cnn::tensors`]
/// order: convolution `l` is module `2l` (ReLU after it), the flatten comes next, dense layer
/// `j` is module `2·convs + 1 + 2j`.
fn names(shape: &CnnShape) -> Vec<String> {
    let nc = shape.convs.len();
    let nd = shape.hidden.len() + 1;
    let modules = (0..nc)
        .map(|l| 2 * l)
        .chain((0..nd).map(|j| 2 * nc + 1 + 2 * j));
    modules
        .flat_map(|m| [format!("{m}.weight"), format!("{m}.bias")])
        .collect()
}

/// The file's bytes: the net's tensors under their `Sequential` names, the shape and `extra`
/// in the metadata.
pub fn cnn_bytes(net: &Cnn, extra: &BTreeMap<String, String>) -> Vec<u8> {
    let data: Vec<(String, Vec<usize>, Vec<u8>)> = names(net.shape())
        .into_iter()
        .zip(net.tensors())
        .map(|(name, (shape, values))| (name, shape, f32_bytes(values)))
        .collect();
    let mut meta = extra.clone();
    meta.insert("format".into(), CNN_FORMAT.into());
    meta.insert(
        "shape".into(),
        serde_json::to_string(net.shape()).unwrap_or_default(),
    );
    f32_safetensors_bytes(&data, &meta)
}

/// Writes the net atomically.
pub fn save_cnn(
    net: &Cnn,
    extra: &BTreeMap<String, String>,
    path: &Path,
) -> Result<(), CheckpointError> {
    write_atomic(path, &cnn_bytes(net, extra)).map_err(|source| CheckpointError::Io {
        path: path.display().to_string(),
        source,
    })
}

/// Reads a net and its metadata back from a file's bytes.
pub fn cnn_from_bytes(bytes: &[u8]) -> Result<(Cnn, BTreeMap<String, String>), String> {
    let (_, header) = SafeTensors::read_metadata(bytes).map_err(|e| e.to_string())?;
    let meta: BTreeMap<String, String> = header
        .metadata()
        .clone()
        .ok_or("no metadata in the header")?
        .into_iter()
        .collect();
    let get = |k: &str| meta.get(k).cloned().ok_or(format!("metadata lacks `{k}`"));
    let format = get("format")?;
    if format != CNN_FORMAT {
        return Err(format!("format `{format}`, expected `{CNN_FORMAT}`"));
    }
    let shape: CnnShape =
        serde_json::from_str(&get("shape")?).map_err(|e| format!("shape: {e}"))?;
    let maps = shape.maps().map_err(|e| format!("shape: {e}"))?;
    // The parameter count from the shape, with every product checked, before anything is made.
    let mut count = 0usize;
    let mut add = |a: usize, b: usize| -> Result<(), String> {
        count = a
            .checked_mul(b)
            .and_then(|w| w.checked_add(a))
            .and_then(|t| count.checked_add(t))
            .filter(|&c| c <= MAX_CNN_PARAMS)
            .ok_or(format!("more than {MAX_CNN_PARAMS} parameters"))?;
        Ok(())
    };
    for (l, c) in shape.convs.iter().enumerate() {
        add(
            c.out,
            maps[l][0].saturating_mul(c.kernel).saturating_mul(c.kernel),
        )?;
    }
    let last = maps[maps.len() - 1];
    let mut widths = vec![last[0].saturating_mul(last[1]).saturating_mul(last[2])];
    widths.extend(&shape.hidden);
    widths.push(shape.output);
    for w in widths.windows(2) {
        add(w[1], w[0])?;
    }
    let tensors = SafeTensors::deserialize(bytes).map_err(|e| e.to_string())?;
    let mut net = Cnn::new(shape, 0).map_err(|e| e.to_string())?;
    let mut params = Vec::with_capacity(net.params().len());
    for (name, (want, _)) in names(net.shape()).iter().zip(net.tensors()) {
        let t = tensors.tensor(name).map_err(|e| format!("{name}: {e}"))?;
        if t.dtype() != Dtype::F32 || t.shape() != want.as_slice() {
            return Err(format!(
                "{name}: expected f32 {want:?}, found {:?} {:?}",
                t.dtype(),
                t.shape()
            ));
        }
        params.extend(
            t.data()
                .chunks_exact(4)
                .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]])),
        );
    }
    if params.iter().any(|v| !v.is_finite()) {
        return Err("a parameter is NaN or infinite".into());
    }
    if !net.set_params(&params) {
        return Err("tensor sizes do not add up to the shape's".into());
    }
    Ok((net, meta))
}

/// Reads a net and its metadata from `path` (at most [`super::checkpoint::MAX_BYTES`]).
pub fn load_cnn(path: &Path) -> Result<(Cnn, BTreeMap<String, String>), CheckpointError> {
    let p = path.display().to_string();
    let io = |source| CheckpointError::Io {
        path: p.clone(),
        source,
    };
    let size = std::fs::metadata(path).map_err(io)?.len();
    if size > super::checkpoint::MAX_BYTES {
        return Err(CheckpointError::Format {
            path: p,
            reason: format!("{size} bytes, more than a checkpoint can be"),
        });
    }
    let bytes = std::fs::read(path).map_err(io)?;
    cnn_from_bytes(&bytes).map_err(|reason| CheckpointError::Format { path: p, reason })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nn::{ConvLayer, Output};

    fn net() -> Cnn {
        Cnn::new(
            CnnShape {
                input: [2, 12, 14],
                convs: vec![
                    ConvLayer {
                        out: 3,
                        kernel: 4,
                        stride: 2,
                    },
                    ConvLayer {
                        out: 4,
                        kernel: 2,
                        stride: 1,
                    },
                ],
                hidden: vec![6],
                output: 1,
                out: Output::Linear,
            },
            7,
        )
        .unwrap()
    }

    #[test]
    fn round_trips_with_sequential_names() {
        let n = net();
        let extra = BTreeMap::from([("kind".to_string(), "dvn".to_string())]);
        let bytes = cnn_bytes(&n, &extra);
        let (back, meta) = cnn_from_bytes(&bytes).unwrap();
        assert_eq!(back, n);
        assert_eq!(meta["kind"], "dvn");
        let st = SafeTensors::deserialize(&bytes).unwrap();
        let mut keys: Vec<String> = st.names().into_iter().map(String::from).collect();
        keys.sort();
        assert_eq!(
            keys,
            [
                "0.bias", "0.weight", "2.bias", "2.weight", "5.bias", "5.weight", "7.bias",
                "7.weight"
            ]
        );
        assert_eq!(st.tensor("5.weight").unwrap().shape(), [6, 4 * 4 * 5]);
        assert_eq!(cnn_bytes(&back, &extra), bytes, "the same bytes every time");
    }

    #[test]
    fn damaged_files_say_what_is_wrong() {
        let bytes = cnn_bytes(&net(), &BTreeMap::new());
        for cut in [0, 7, 20, bytes.len() / 2, bytes.len() - 1] {
            assert!(cnn_from_bytes(&bytes[..cut]).is_err(), "cut at {cut}");
        }
        // A header whose shape lies about the tensors (same length, so still a valid file).
        let (from, to) = (br#"\"output\":1,"#, br#"\"output\":9,"#);
        let at = bytes.windows(from.len()).position(|w| w == from).unwrap();
        let mut lying = bytes.clone();
        lying[at..at + to.len()].copy_from_slice(to);
        let err = cnn_from_bytes(&lying).unwrap_err();
        assert!(err.contains("expected f32 [9, 6]"), "{err}");
        let game = pong_env::Game::new(pong_env::EnvConfig::small()).unwrap();
        let mlp = crate::value::Checkpoint::new(
            crate::value::CheckpointKind::Dvn,
            crate::nn::Mlp::new(crate::nn::MlpShape::new(5, &[4], 1, Output::Linear), 0),
            &game,
            String::from("{}"),
        );
        assert!(cnn_from_bytes(&mlp.to_bytes())
            .unwrap_err()
            .contains("format"));
    }
}

/// A CNN file's net and metadata, as loaded.
#[derive(Clone, Debug)]
pub struct CnnFile {
    /// The net.
    pub net: Cnn,
    /// Its metadata (`format` and `shape` included).
    pub meta: BTreeMap<String, String>,
}

impl CnnFile {
    /// Reads `path` ([`load_cnn`]).
    pub fn load(path: &Path) -> Result<Self, CheckpointError> {
        let (net, meta) = load_cnn(path)?;
        Ok(CnnFile { net, meta })
    }

    /// Whether the file at `path` says it is a CNN file (its header's `format`), without
    /// reading its tensors; false for anything unreadable.
    pub fn is_one(path: &Path) -> bool {
        let Ok(mut f) = std::fs::File::open(path) else {
            return false;
        };
        use std::io::Read;
        let mut len = [0u8; 8];
        if f.read_exact(&mut len).is_err() {
            return false;
        }
        let n = u64::from_le_bytes(len);
        if n > 1 << 24 {
            return false;
        }
        let mut header = vec![0u8; n as usize];
        if f.read_exact(&mut header).is_err() {
            return false;
        }
        let Ok(v) = serde_json::from_slice::<serde_json::Value>(&header) else {
            return false;
        };
        v.pointer("/__metadata__/format").and_then(|f| f.as_str()) == Some(CNN_FORMAT)
    }
}
