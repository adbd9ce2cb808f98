//! Checkpoints in safetensors: the weights in PyTorch's layout (`layers.{l}.weight` is
//! `[n_out, n_in]`, `layers.{l}.bias` is `[n_out]`, f32) and, in the header's metadata, what
//! a loader needs to use them on a game: `format`, `kind` (`dvn`, `dqn`, `fnet`), `shape` (the
//! [`MlpShape`] as JSON), `env` (the [`EnvConfig`] as JSON), `obs_lo` / `obs_hi` (the
//! observation bounds the inputs were min-max scaled with), `hyperparameters` (JSON), and any
//! extra entries (`threshold` of a fail-state network, `which` of a DVN checkpoint).
//!
//! In Python: `safetensors.torch.load_file(path)` gives the tensors and
//! `safetensors.safe_open(path, "pt").metadata()` the metadata.

#![deny(clippy::unwrap_used, clippy::expect_used)]

use super::Features;
use crate::io::{f32_safetensors_bytes, write_atomic};
use crate::nn::{Mlp, MlpShape};
use pong_env::{EnvConfig, Game};
use safetensors::tensor::{Dtype, SafeTensors};
use std::collections::BTreeMap;
use std::path::Path;

/// The `format` entry of every checkpoint this version writes.
pub const FORMAT: &str = "pongsearch-mlp/1";

/// The largest checkpoint file read, bytes.
pub const MAX_BYTES: u64 = 1 << 30;

/// Widest layer (input, hidden or output) a checkpoint may have.
pub const MAX_WIDTH: usize = 4096;

/// Most hidden layers a checkpoint may have.
pub const MAX_DEPTH: usize = 8;

/// The tensor `name` of `tensors`, checked to be f32 of shape `want`.
fn f32_tensor<'a>(
    tensors: &'a SafeTensors<'a>,
    name: &str,
    want: &[usize],
) -> Result<safetensors::tensor::TensorView<'a>, String> {
    let t = tensors.tensor(name).map_err(|e| format!("{name}: {e}"))?;
    if t.dtype() != Dtype::F32 || t.shape() != want {
        return Err(format!(
            "{name}: expected f32 {want:?}, found {:?} {:?}",
            t.dtype(),
            t.shape()
        ));
    }
    Ok(t)
}

/// Refuses shapes no trainer makes: an empty or oversized layer, too many layers.
fn check_shape(shape: &MlpShape) -> Result<(), String> {
    let widths = shape.widths();
    if widths.contains(&0) {
        return Err("empty layer in shape".into());
    }
    if let Some(w) = widths.iter().find(|&&w| w > MAX_WIDTH) {
        return Err(format!("a layer of {w} units, more than {MAX_WIDTH}"));
    }
    if shape.hidden.len() > MAX_DEPTH {
        return Err(format!(
            "{} hidden layers, more than {MAX_DEPTH}",
            shape.hidden.len()
        ));
    }
    Ok(())
}

/// What a checkpoint's net is: the metadata entry `kind`, by the trainer that made it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CheckpointKind {
    /// A Deep Value Network `V(s)` (thesis algorithm 4, or the general recipe).
    Dvn,
    /// A Deep Q-Network `Q(s, ·)`, one output per joint action (thesis algorithm 1).
    Dqn,
    /// A fail-state network `F(s)`, sigmoid output (thesis algorithm 5).
    Fnet,
}

impl CheckpointKind {
    /// Every kind.
    pub const ALL: [CheckpointKind; 3] = [Self::Dvn, Self::Dqn, Self::Fnet];

    /// The name in files: `dvn`, `dqn`, `fnet`.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Dvn => "dvn",
            Self::Dqn => "dqn",
            Self::Fnet => "fnet",
        }
    }

    /// The kind named `name` in a file.
    pub fn parse(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.as_str() == name)
    }
}

impl std::fmt::Display for CheckpointKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// A net with everything needed to use it on a game.
#[derive(Clone, Debug, PartialEq)]
pub struct Checkpoint {
    /// What the net is.
    pub kind: CheckpointKind,
    /// The weights.
    pub net: Mlp,
    /// The env it was trained on.
    pub env: EnvConfig,
    /// Lower observation bounds used to scale its inputs.
    pub obs_lo: Vec<f32>,
    /// Upper observation bounds used to scale its inputs.
    pub obs_hi: Vec<f32>,
    /// The training run's hyperparameters, as JSON.
    pub hyperparameters: String,
    /// Other metadata entries.
    pub extra: BTreeMap<String, String>,
}

/// Why a checkpoint could not be written, read or used.
#[derive(Debug, thiserror::Error)]
pub enum CheckpointError {
    /// Reading or writing the file failed.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
    /// The file is not a pongsearch checkpoint, or is damaged.
    #[error("{path}: not a valid pongsearch checkpoint: {reason}")]
    Format {
        /// The file.
        path: String,
        /// What is wrong.
        reason: String,
    },
    /// The checkpoint does not fit the game or the use it was loaded for.
    #[error("{path}: {reason}")]
    Mismatch {
        /// The file.
        path: String,
        /// What does not fit.
        reason: String,
    },
}

impl Checkpoint {
    /// A checkpoint of `net` trained on `game`.
    pub fn new(kind: CheckpointKind, net: Mlp, game: &Game, hyperparameters: String) -> Self {
        let (obs_lo, obs_hi) = game.obs_bounds();
        Checkpoint {
            kind,
            net,
            env: game.config().clone(),
            obs_lo,
            obs_hi,
            hyperparameters,
            extra: BTreeMap::new(),
        }
    }

    /// A checkpoint of `net`, reading `features` of `game`: their bounds and name go with it,
    /// and for general features the recipe's discount per time unit `gamma_unit`.
    pub fn with_features(
        kind: CheckpointKind,
        net: Mlp,
        game: &Game,
        features: Features,
        hyperparameters: String,
    ) -> Self {
        let (obs_lo, obs_hi) = features.bounds(game);
        let mut c = Checkpoint {
            obs_lo,
            obs_hi,
            ..Self::new(kind, net, game, hyperparameters)
        };
        if features != Features::Obs {
            c.extra.insert("features".into(), features.name());
        }
        c
    }

    /// The discount per frame this net's values are in, on `game`: from the general recipe's
    /// discount per time unit (metadata `gamma_unit`) or its fixed one per frame
    /// (`gamma_frame`), or `None` (the thesis's per-frame discount then applies).
    pub fn gamma_for(&self, game: &Game) -> Option<f32> {
        // A loaded checkpoint's entries have been checked (see `check_extra`).
        let frame = self.extra.get("gamma_frame");
        if let (Some(g), Ok(Some(_))) = (frame, discount(&self.extra, "gamma_frame")) {
            return g.parse::<f32>().ok();
        }
        let unit = discount(&self.extra, "gamma_unit").ok()??;
        Some(super::general::gamma_per_frame(game.config(), unit))
    }

    /// The safetensors bytes (the same bytes for the same checkpoint).
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut data: Vec<(String, Vec<usize>, Vec<u8>)> = Vec::new();
        for l in 0..self.net.n_layers() {
            let (n_out, n_in) = self.net.layer_dims(l);
            let w = crate::io::f32_bytes(&self.net.weight_out_in(l));
            let b = crate::io::f32_bytes(self.net.bias(l));
            data.push((format!("layers.{l}.weight"), vec![n_out, n_in], w));
            data.push((format!("layers.{l}.bias"), vec![n_out], b));
        }
        let mut meta = self.extra.clone();
        let json = |v: &dyn erased::Json| v.to_json();
        meta.insert("format".into(), FORMAT.into());
        meta.insert("kind".into(), self.kind.as_str().into());
        meta.insert("shape".into(), json(self.net.shape()));
        meta.insert("env".into(), json(&self.env));
        meta.insert("obs_lo".into(), json(&self.obs_lo));
        meta.insert("obs_hi".into(), json(&self.obs_hi));
        meta.insert("hyperparameters".into(), self.hyperparameters.clone());
        f32_safetensors_bytes(&data, &meta)
    }

    /// Writes the checkpoint atomically (a temporary file, then a rename).
    pub fn save(&self, path: &Path) -> Result<(), CheckpointError> {
        write_atomic(path, &self.to_bytes()).map_err(|source| CheckpointError::Io {
            path: path.display().to_string(),
            source,
        })
    }

    /// Reads a checkpoint (at most [`MAX_BYTES`]).
    pub fn load(path: &Path) -> Result<Self, CheckpointError> {
        let p = path.display().to_string();
        let io = |source| CheckpointError::Io {
            path: p.clone(),
            source,
        };
        let size = std::fs::metadata(path).map_err(io)?.len();
        if size > MAX_BYTES {
            return Err(CheckpointError::Format {
                path: p,
                reason: format!("{size} bytes, more than a checkpoint can be ({MAX_BYTES})"),
            });
        }
        let bytes = std::fs::read(path).map_err(io)?;
        Self::from_bytes(&bytes).map_err(|reason| CheckpointError::Format { path: p, reason })
    }

    /// Parses safetensors bytes.
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, String> {
        let (_, header) = SafeTensors::read_metadata(bytes).map_err(|e| e.to_string())?;
        let meta = header
            .metadata()
            .clone()
            .ok_or("no metadata in the header")?;
        let get = |k: &str| meta.get(k).cloned().ok_or(format!("metadata lacks `{k}`"));
        let format = get("format")?;
        if format != FORMAT {
            return Err(format!("format `{format}`, expected `{FORMAT}`"));
        }
        let shape: MlpShape =
            serde_json::from_str(&get("shape")?).map_err(|e| format!("shape: {e}"))?;
        let env: EnvConfig = serde_json::from_str(&get("env")?).map_err(|e| format!("env: {e}"))?;
        env.validate().map_err(|e| format!("env: {e}"))?;
        let obs_lo: Vec<f32> =
            serde_json::from_str(&get("obs_lo")?).map_err(|e| format!("obs_lo: {e}"))?;
        let obs_hi: Vec<f32> =
            serde_json::from_str(&get("obs_hi")?).map_err(|e| format!("obs_hi: {e}"))?;
        if obs_lo.len() != shape.input || obs_hi.len() != shape.input {
            return Err("observation bounds do not match the input width".into());
        }
        if obs_lo.iter().chain(&obs_hi).any(|v| !v.is_finite()) {
            return Err("observation bounds contain NaN or infinity".into());
        }
        check_shape(&shape)?;
        let tensors = SafeTensors::deserialize(bytes).map_err(|e| e.to_string())?;
        // Every tensor the shape implies is there with its size before anything is allocated
        // for the net, so that a header lying about the shape cannot make us allocate more
        // than the file holds.
        let widths = shape.widths();
        for (l, w) in widths.windows(2).enumerate() {
            let (n_in, n_out) = (w[0], w[1]);
            for (name, want) in [
                (format!("layers.{l}.weight"), vec![n_out, n_in]),
                (format!("layers.{l}.bias"), vec![n_out]),
            ] {
                f32_tensor(&tensors, &name, &want)?;
            }
        }
        let mut net = Mlp::new(shape, 0);
        for l in 0..net.n_layers() {
            let (n_out, n_in) = net.layer_dims(l);
            let read = |name: String, want: Vec<usize>| -> Result<Vec<f32>, String> {
                Ok(f32_tensor(&tensors, &name, &want)?
                    .data()
                    .chunks_exact(4)
                    .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
                    .collect())
            };
            let w = read(format!("layers.{l}.weight"), vec![n_out, n_in])?;
            let b = read(format!("layers.{l}.bias"), vec![n_out])?;
            net.set_layer(l, &w, &b);
        }
        if net.params().iter().any(|v| !v.is_finite()) {
            return Err("weights contain NaN or infinity".into());
        }
        let known = [
            "format",
            "kind",
            "shape",
            "env",
            "obs_lo",
            "obs_hi",
            "hyperparameters",
        ];
        let extra = meta
            .iter()
            .filter(|(k, _)| !known.contains(&k.as_str()))
            .map(|(k, v)| (k.clone(), v.clone()))
            .collect();
        check_extra(&extra)?;
        let kind = get("kind")?;
        let kind = CheckpointKind::parse(&kind)
            .ok_or(format!("metadata `kind` is `{kind}`, not dvn, dqn or fnet"))?;
        Ok(Checkpoint {
            kind,
            net,
            env,
            obs_lo,
            obs_hi,
            hyperparameters: get("hyperparameters")?,
            extra,
        })
    }

    /// What the net reads (metadata `features`; the observation when absent).
    pub fn features(&self) -> Features {
        self.extra
            .get("features")
            .and_then(|f| Features::parse(f))
            .unwrap_or_default()
    }

    /// Checks that this checkpoint is a `kind` net with `outputs` outputs whose input is
    /// `game`'s observation (or the features it was trained on); `path` names the file in the
    /// error.
    pub fn check_fits(
        &self,
        path: &str,
        game: &Game,
        kind: CheckpointKind,
        outputs: usize,
    ) -> Result<(), CheckpointError> {
        let mismatch = |reason: String| CheckpointError::Mismatch {
            path: path.to_string(),
            reason,
        };
        if self.kind != kind {
            return Err(mismatch(format!(
                "is a `{}` checkpoint, this agent needs a `{kind}` one",
                self.kind
            )));
        }
        if let Some(f) = self.extra.get("features") {
            if Features::parse(f).is_none() {
                return Err(mismatch(format!("has unknown features `{f}`")));
            }
        }
        let here = game.config();
        if let Some(slots) = self.features().slots() {
            // General inputs are in units of the box: any box will do, but not more balls or
            // rackets than the net has slots for.
            if !slots.fit(here) {
                return Err(mismatch(format!(
                    "does not fit the env: the net reads at most {} ball(s) and {} racket(s), \
                     this env has {} and {}",
                    slots.balls, slots.rackets, here.balls, here.rackets
                )));
            }
        } else if (self.env.width, self.env.height) != (here.width, here.height) {
            return Err(mismatch(format!(
                "does not fit the env: it was trained on a {}×{} box, this env is {}×{} (its \
                 scaled inputs would mean other positions)",
                self.env.width, self.env.height, here.width, here.height
            )));
        }
        let inputs = self.features().len(game);
        if self.net.shape().input != inputs {
            return Err(mismatch(format!(
                "does not fit the env: the net takes {} inputs ({} ball(s), {} racket(s) in its \
                 env), it needs {} here",
                self.net.shape().input,
                self.env.balls,
                self.env.rackets,
                inputs
            )));
        }
        if self.net.shape().output != outputs {
            return Err(mismatch(format!(
                "does not fit the env: the net has {} outputs, this agent needs {outputs}",
                self.net.shape().output
            )));
        }
        Ok(())
    }
}

/// The discount in the metadata entry `key` (`gamma_unit`, `gamma_frame`), if there is one:
/// a number in (0, 1], else an error naming the entry.
pub(super) fn discount(extra: &BTreeMap<String, String>, key: &str) -> Result<Option<f64>, String> {
    let Some(text) = extra.get(key) else {
        return Ok(None);
    };
    match text.parse::<f64>() {
        Ok(g) if g > 0.0 && g <= 1.0 => Ok(Some(g)),
        _ => Err(format!(
            "metadata `{key}` is `{text}`, not a discount in (0, 1]"
        )),
    }
}

/// Checks the extra metadata entries this program reads, so that a malformed one is an error
/// naming it rather than a silent default: `features`, the discounts, `threshold`, and the
/// counts and scores of `which` weights a run saved.
fn check_extra(extra: &BTreeMap<String, String>) -> Result<(), String> {
    for key in ["gamma_unit", "gamma_frame"] {
        discount(extra, key)?;
    }
    let bad = |key: &str, text: &str, what: &str| {
        Err(format!("metadata `{key}` is `{text}`, not {what}"))
    };
    for (key, text) in extra {
        match key.as_str() {
            "features" if Features::parse(text).is_none() => {
                return bad(key, text, "obs, landing, general-bBrM or plan-bBrM")
            }
            "threshold" if !text.parse::<f32>().is_ok_and(|t| (0.0..=1.0).contains(&t)) => {
                return bad(key, text, "a number in [0, 1]")
            }
            "episode" | "frames" if text.parse::<u64>().is_err() => {
                return bad(key, text, "a count")
            }
            "validation_hits" if !text.parse::<f64>().is_ok_and(f64::is_finite) => {
                return bad(key, text, "a number")
            }
            _ => {}
        }
    }
    Ok(())
}

/// Serialising metadata values to JSON strings.
mod erased {
    pub trait Json {
        fn to_json(&self) -> String;
    }
    impl<T: serde::Serialize> Json for T {
        fn to_json(&self) -> String {
            // Plain data (numbers, strings, vectors of them) always serialises.
            serde_json::to_string(self).unwrap_or_default()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn checkpoint() -> Checkpoint {
        let game = Game::new(EnvConfig::small()).unwrap();
        let shape = MlpShape::thesis_value(5);
        let mut c = Checkpoint::new(
            CheckpointKind::Dvn,
            Mlp::new(shape, 4),
            &game,
            "{\"lr\":0.001}".into(),
        );
        c.extra.insert("which".into(), "best".into());
        c
    }

    #[test]
    fn round_trips_through_bytes() {
        let c = checkpoint();
        assert_eq!(Checkpoint::from_bytes(&c.to_bytes()).unwrap(), c);
    }

    /// Equal checkpoints are equal files (their hashes name them in `reproduce`), whatever the
    /// order their metadata was built in.
    #[test]
    fn equal_checkpoints_are_equal_bytes() {
        let mut a = checkpoint();
        let mut b = checkpoint();
        for k in ["z", "a", "m", "q", "c"] {
            a.extra.insert(k.into(), k.into());
        }
        for k in ["c", "q", "m", "a", "z"] {
            b.extra.insert(k.into(), k.into());
        }
        let bytes: Vec<Vec<u8>> = (0..8).map(|_| a.to_bytes()).collect();
        assert!(bytes.iter().all(|x| *x == bytes[0]));
        assert_eq!(a.to_bytes(), b.to_bytes());
    }

    #[test]
    fn rejects_damaged_and_foreign_files() {
        let bytes = checkpoint().to_bytes();
        assert!(Checkpoint::from_bytes(&bytes[..bytes.len() - 8]).is_err());
        assert!(Checkpoint::from_bytes(b"not a checkpoint").is_err());
        let other = safetensors::serialize(
            Vec::<(String, safetensors::tensor::TensorView<'_>)>::new(),
            None,
        )
        .unwrap();
        assert!(Checkpoint::from_bytes(&other)
            .unwrap_err()
            .contains("metadata"));
    }

    #[test]
    fn check_fits_names_the_mismatch() {
        let refused = |c: &Checkpoint, path: &str, game: &Game, kind: CheckpointKind| {
            c.check_fits(path, game, kind, 1).unwrap_err().to_string()
        };
        let c = checkpoint();
        let large = Game::new(EnvConfig::large()).unwrap();
        let e = refused(&c, "m", &large, CheckpointKind::Dvn);
        assert!(e.contains("380×180") && e.contains("1000×800"), "{e}");
        let double = Game::new(EnvConfig {
            width: 380.0,
            ..EnvConfig::double()
        })
        .unwrap();
        let small = Game::new(EnvConfig::small()).unwrap();
        let e = refused(&c, "m.safetensors", &double, CheckpointKind::Dvn);
        assert!(e.contains("5 inputs") && e.contains("needs 6"), "{e}");
        assert!(refused(&c, "m", &small, CheckpointKind::Fnet).contains("fnet"));
        c.check_fits("m", &small, CheckpointKind::Dvn, 1).unwrap();
        // A net trained on landing features takes 5 + 2 inputs on `small`.
        let mut f = c.clone();
        f.extra.insert("features".into(), "landing".into());
        let e = refused(&f, "f", &small, CheckpointKind::Dvn);
        assert!(e.contains("5 inputs") && e.contains("needs 7"), "{e}");
        f.extra.insert("features".into(), "pixels".into());
        let e = refused(&f, "f", &small, CheckpointKind::Dvn);
        assert!(e.contains("unknown features `pixels`"), "{e}");
    }

    #[test]
    fn kinds_are_their_names_in_files() {
        for kind in CheckpointKind::ALL {
            assert_eq!(CheckpointKind::parse(kind.as_str()), Some(kind));
            let json = serde_json::to_string(&kind).unwrap();
            assert_eq!(json, format!("\"{kind}\""));
        }
        let mut c = checkpoint();
        c.kind = CheckpointKind::Fnet;
        let back = Checkpoint::from_bytes(&c.to_bytes()).unwrap();
        assert_eq!(back.kind, CheckpointKind::Fnet);
        let e = relabelled(&c, "kind", "policy").unwrap_err();
        assert!(e.contains("`kind`") && e.contains("policy"), "{e}");
    }

    /// `c`'s bytes with metadata entry `key` set to `value`, parsed back.
    fn relabelled(c: &Checkpoint, key: &str, value: &str) -> Result<Checkpoint, String> {
        let bytes = c.to_bytes();
        let n = u64::from_le_bytes(bytes[..8].try_into().unwrap()) as usize;
        let mut header: serde_json::Value = serde_json::from_slice(&bytes[8..8 + n]).unwrap();
        header["__metadata__"][key] = value.into();
        let mut head = serde_json::to_vec(&header).unwrap();
        while !head.len().is_multiple_of(8) {
            head.push(b' ');
        }
        let mut out = (head.len() as u64).to_le_bytes().to_vec();
        out.extend(head);
        out.extend(&bytes[8 + n..]);
        Checkpoint::from_bytes(&out)
    }

    #[test]
    fn a_malformed_metadata_entry_is_an_error_naming_it() {
        let c = checkpoint();
        for (key, value) in [
            ("gamma_unit", "0.95x"),
            ("gamma_unit", "1.5"),
            ("gamma_frame", "0"),
            ("threshold", "NaN"),
            ("features", "pixels"),
            ("episode", "-1"),
            ("frames", "many"),
            ("validation_hits", "inf"),
        ] {
            let e = relabelled(&c, key, value).unwrap_err();
            assert!(
                e.contains(&format!("`{key}`")) && e.contains(value),
                "{key}={value}: {e}"
            );
        }
        let good = relabelled(&c, "gamma_unit", "0.9").unwrap();
        let game = Game::new(EnvConfig::small()).unwrap();
        let g = good.gamma_for(&game).unwrap();
        assert!(g > 0.9 && g < 1.0, "{g}");
        assert_eq!(c.gamma_for(&game), None);
        // Through a file, the error names the file too.
        let dir = std::env::temp_dir().join(format!("pong-ckpt-meta-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("bad.safetensors");
        let mut bad = c.clone();
        bad.extra.insert("gamma_unit".into(), "fast".into());
        bad.save(&path).unwrap();
        let e = Checkpoint::load(&path).unwrap_err().to_string();
        assert!(
            e.contains("bad.safetensors") && e.contains("`gamma_unit`"),
            "{e}"
        );
        let _ = std::fs::remove_dir_all(&dir);
    }
}
