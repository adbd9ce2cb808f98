//! A trainer's whole state between two episodes — weights, optimiser, replay memory, every
//! random generator, the episode counter and the log — as one safetensors file, so that a run
//! stopped anywhere resumes into exactly the run that was not stopped.
//!
//! The big arrays are tensors (little-endian, raw): the online, target and best weights, Adam's
//! moments, the replay rows and states. Everything small is one JSON document in the header's
//! metadata (`pongsearch-train-state`): the trainer kind and its config, the env, the episode,
//! the generators' states, Adam's step, the log's counters, metrics and evaluations, the
//! acting policy's own state. A 100 000-row replay memory on `small` is 100 000 × 13 f32 =
//! 5.2 MB; with the full states of model-based targets, 100 000 × 22 f64 = 17.6 MB more.

#![deny(clippy::unwrap_used, clippy::expect_used)]

use crate::io::{safetensors_bytes, Tensor};
use pong_env::{Ball, State, MAX_BALLS, MAX_RACKETS};
use safetensors::tensor::{Dtype, SafeTensors};
use serde_json::{Map, Value};
use std::collections::BTreeMap;

/// The `format` entry of every training state this version writes.
pub const STATE_FORMAT: &str = "pongsearch-train-state/1";

/// The largest training state file read, bytes.
pub const MAX_STATE_BYTES: u64 = 8 << 30;

/// Why a training state could not be read or used.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct StateError(pub String);

impl StateError {
    fn new(text: impl Into<String>) -> Self {
        StateError(text.into())
    }
}

/// [`TrainState`]'s getter of each kind of array: `name: T = Variant` reads an
/// `Array::Variant` of `T` values.
macro_rules! typed_getters {
    ($($(#[$doc:meta])* $name:ident: $t:ty = $variant:ident;)*) => {$(
        $(#[$doc])*
        pub fn $name(&self, key: &str, len: usize) -> Result<&[$t], StateError> {
            self.typed(key, len, stringify!($t), |a| match a {
                Array::$variant(v) => Some(v),
                _ => None,
            })
        }
    )*};
}

/// One array of a training state.
#[derive(Clone, Debug, PartialEq)]
pub enum Array {
    /// f32 values.
    F32(Vec<f32>),
    /// f64 values.
    F64(Vec<f64>),
    /// Bytes (flags).
    U8(Vec<u8>),
    /// u64 values (frame counters).
    U64(Vec<u64>),
}

impl Array {
    fn len(&self) -> usize {
        match self {
            Array::F32(v) => v.len(),
            Array::F64(v) => v.len(),
            Array::U8(v) => v.len(),
            Array::U64(v) => v.len(),
        }
    }

    fn dtype_name(&self) -> &'static str {
        match self {
            Array::F32(_) => "F32",
            Array::F64(_) => "F64",
            Array::U8(_) => "U8",
            Array::U64(_) => "U64",
        }
    }

    fn bytes(&self) -> Vec<u8> {
        match self {
            Array::F32(v) => crate::io::f32_bytes(v),
            Array::F64(v) => v.iter().flat_map(|x| x.to_le_bytes()).collect(),
            Array::U8(v) => v.clone(),
            Array::U64(v) => v.iter().flat_map(|x| x.to_le_bytes()).collect(),
        }
    }

    fn from_bytes(dtype: Dtype, data: &[u8]) -> Result<Self, StateError> {
        fn chunks<const N: usize, T>(data: &[u8], f: fn([u8; N]) -> T) -> Vec<T> {
            data.chunks_exact(N)
                .map(|c| {
                    let mut b = [0u8; N];
                    b.copy_from_slice(c);
                    f(b)
                })
                .collect()
        }
        Ok(match dtype {
            Dtype::F32 => Array::F32(chunks(data, f32::from_le_bytes)),
            Dtype::F64 => Array::F64(chunks(data, f64::from_le_bytes)),
            Dtype::U8 => Array::U8(data.to_vec()),
            Dtype::U64 => Array::U64(chunks(data, u64::from_le_bytes)),
            other => return Err(StateError::new(format!("unexpected dtype {other:?}"))),
        })
    }
}

/// Values of one game state as f64: the balls (x, y, vx, vy each), the rackets, hits, steps.
pub const STATE_WIDTH: usize = 4 * MAX_BALLS + MAX_RACKETS + 2;

/// `states` as `[n, STATE_WIDTH]` f64 (hits and steps are exact below 2^53).
pub fn states_to_f64(states: &[State]) -> Vec<f64> {
    let mut out = Vec::with_capacity(states.len() * STATE_WIDTH);
    for s in states {
        for b in &s.balls {
            out.extend([b.x, b.y, b.vx, b.vy]);
        }
        out.extend(s.rackets);
        out.extend([s.hits as f64, s.steps as f64]);
    }
    out
}

/// The inverse of [`states_to_f64`].
pub fn states_from_f64(values: &[f64]) -> Result<Vec<State>, StateError> {
    if !values.len().is_multiple_of(STATE_WIDTH) {
        return Err(StateError::new(
            "game states: length is not a whole number of states",
        ));
    }
    Ok(values
        .chunks_exact(STATE_WIDTH)
        .map(|v| {
            let mut s = State::default();
            for (b, ball) in s.balls.iter_mut().enumerate() {
                let x = &v[4 * b..4 * b + 4];
                *ball = Ball::new(x[0], x[1], x[2], x[3]);
            }
            let r = 4 * MAX_BALLS;
            s.rackets.copy_from_slice(&v[r..r + MAX_RACKETS]);
            s.hits = v[r + MAX_RACKETS] as u64;
            s.steps = v[r + MAX_RACKETS + 1] as u64;
            s
        })
        .collect())
}

/// Puts `states` under `key` ([`states_to_f64`]) and, if any of them has wind (docs/game.md
/// §1.8), their winds under `key.wind` (`[n, 2]`): a windless game's train state is as it
/// always was.
pub fn put_states(st: &mut TrainState, key: &str, states: &[State]) {
    st.put_array(key, Array::F64(states_to_f64(states)));
    if states.iter().any(|s| s.wind != [0.0; 2]) {
        let winds = states.iter().flat_map(|s| s.wind).collect();
        st.put_array(&format!("{key}.wind"), Array::F64(winds));
    }
}

/// The `n` states [`put_states`] put under `key`.
pub fn get_states(st: &TrainState, key: &str, n: usize) -> Result<Vec<State>, StateError> {
    let mut states = states_from_f64(st.f64s(key, n * STATE_WIDTH)?)?;
    let wind_key = format!("{key}.wind");
    if st.arrays.contains_key(&wind_key) {
        let winds = st.f64s(&wind_key, 2 * n)?;
        for (s, w) in states.iter_mut().zip(winds.chunks_exact(2)) {
            s.wind = [w[0], w[1]];
        }
    }
    Ok(states)
}

/// A trainer's state: small values as JSON, big ones as arrays.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TrainState {
    /// Small values.
    pub meta: Map<String, Value>,
    /// Arrays by name.
    pub arrays: BTreeMap<String, Array>,
}

impl TrainState {
    /// Sets a small value.
    pub fn put(&mut self, key: &str, value: impl serde::Serialize) -> Result<(), StateError> {
        let v = serde_json::to_value(value).map_err(|e| StateError::new(format!("{key}: {e}")))?;
        self.meta.insert(key.to_string(), v);
        Ok(())
    }

    /// Reads a small value.
    pub fn get<T: serde::de::DeserializeOwned>(&self, key: &str) -> Result<T, StateError> {
        let v = self
            .meta
            .get(key)
            .ok_or_else(|| StateError::new(format!("lacks `{key}`")))?;
        serde_json::from_value(v.clone()).map_err(|e| StateError::new(format!("{key}: {e}")))
    }

    /// Sets an array.
    pub fn put_array(&mut self, key: &str, a: Array) {
        self.arrays.insert(key.to_string(), a);
    }

    /// The array `key` of exactly `len` values of the kind `of` picks (`dtype` names it).
    fn typed<'a, T>(
        &'a self,
        key: &str,
        len: usize,
        dtype: &str,
        of: impl Fn(&'a Array) -> Option<&'a [T]>,
    ) -> Result<&'a [T], StateError> {
        match self.arrays.get(key).and_then(of) {
            Some(v) if v.len() == len => Ok(v),
            Some(v) => Err(StateError::new(format!(
                "{key}: {} values, expected {len}",
                v.len()
            ))),
            None => Err(StateError::new(format!("lacks {dtype} array `{key}`"))),
        }
    }

    typed_getters! {
        /// An f32 array of exactly `len` values.
        f32s: f32 = F32;
        /// An f64 array of exactly `len` values.
        f64s: f64 = F64;
        /// A byte array of exactly `len` values.
        u8s: u8 = U8;
        /// A u64 array of exactly `len` values.
        u64s: u64 = U64;
    }

    /// The safetensors bytes (the same bytes for the same state).
    pub fn to_bytes(&self) -> Result<Vec<u8>, StateError> {
        let data: Vec<(&str, &'static str, usize, Vec<u8>)> = self
            .arrays
            .iter()
            .map(|(k, a)| (k.as_str(), a.dtype_name(), a.len(), a.bytes()))
            .collect();
        let mut tensors: Vec<Tensor<'_>> = data
            .iter()
            .map(|(name, dtype, n, bytes)| Tensor {
                name,
                dtype,
                shape: vec![*n],
                bytes,
            })
            .collect();
        let mut meta = BTreeMap::new();
        meta.insert("format".to_string(), STATE_FORMAT.to_string());
        meta.insert(
            "pongsearch-train-state".to_string(),
            Value::Object(self.meta.clone()).to_string(),
        );
        Ok(safetensors_bytes(&mut tensors, &meta))
    }

    /// Parses safetensors bytes written by [`TrainState::to_bytes`].
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, StateError> {
        let (_, header) =
            SafeTensors::read_metadata(bytes).map_err(|e| StateError::new(e.to_string()))?;
        let meta = header
            .metadata()
            .as_ref()
            .ok_or_else(|| StateError::new("no metadata in the header"))?;
        match meta.get("format") {
            Some(f) if f == STATE_FORMAT => {}
            Some(f) => {
                return Err(StateError::new(format!(
                    "format `{f}`, expected `{STATE_FORMAT}`"
                )))
            }
            None => return Err(StateError::new("not a pongsearch training state")),
        }
        let text = meta
            .get("pongsearch-train-state")
            .ok_or_else(|| StateError::new("metadata lacks `pongsearch-train-state`"))?;
        let Value::Object(meta) =
            serde_json::from_str(text).map_err(|e| StateError::new(format!("metadata: {e}")))?
        else {
            return Err(StateError::new("metadata is not a JSON object"));
        };
        let tensors =
            SafeTensors::deserialize(bytes).map_err(|e| StateError::new(e.to_string()))?;
        let mut arrays = BTreeMap::new();
        for (name, view) in tensors.tensors() {
            arrays.insert(name, Array::from_bytes(view.dtype(), view.data())?);
        }
        Ok(TrainState { meta, arrays })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trips_arrays_values_and_states() {
        let mut st = TrainState::default();
        st.put("episode", 7u64).unwrap();
        st.put_array("w", Array::F32(vec![1.5, -2.0]));
        st.put_array("flags", Array::U8(vec![0, 1, 1]));
        st.put_array("frames", Array::U64(vec![u64::MAX, 3]));
        let game = pong_env::Game::new(pong_env::EnvConfig::double_2ball()).unwrap();
        let states = vec![game.reset(3), game.reset(4)];
        st.put_array("s", Array::F64(states_to_f64(&states)));
        let back = TrainState::from_bytes(&st.to_bytes().unwrap()).unwrap();
        assert_eq!(back, st);
        assert_eq!(back.get::<u64>("episode").unwrap(), 7);
        let s = states_from_f64(back.f64s("s", 2 * STATE_WIDTH).unwrap()).unwrap();
        assert_eq!(s, states);
        assert!(back.f32s("w", 3).is_err());
        assert!(back.get::<u64>("missing").is_err());
    }

    #[test]
    fn rejects_other_files() {
        assert!(TrainState::from_bytes(b"garbage").is_err());
        let mut st = TrainState::default();
        st.put_array("w", Array::F32(vec![1.0; 8]));
        let bytes = st.to_bytes().unwrap();
        assert!(TrainState::from_bytes(&bytes[..bytes.len() - 4]).is_err());
        assert!(TrainState::from_bytes(&bytes[..10]).is_err());
    }
}
