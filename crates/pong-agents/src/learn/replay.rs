//! A fixed-capacity ring buffer of transitions `(s, a, r, s', terminated)`, observations
//! stored min-max scaled. One transition is one contiguous row `[obs(s), obs(s'), r,
//! terminated, a]` of f32, so that sampling a transition touches one or two cache lines rather
//! than five arrays' worth (docs/speed.md compares the two). Optionally
//! keeps the full game state of `s` (for model-based targets).

use super::state::{get_states, put_states, Array, StateError, TrainState};
use pong_env::State;
use rand::Rng;

/// The replay memory D of thesis algorithms 1 and 4.
#[derive(Clone, Debug)]
pub struct ReplayBuffer {
    capacity: usize,
    obs_len: usize,
    len: usize,
    next: usize,
    /// Transitions, `[capacity, 2·obs_len + 3]`: obs(s), obs(s'), reward, terminated (0/1),
    /// action (exact as f32: at most 81).
    rows: Vec<f32>,
    /// Full states of `s`, `[capacity]` (only if requested).
    states: Option<Vec<State>>,
}

/// A sampled minibatch, in buffers reused across samples.
#[derive(Clone, Debug, Default)]
pub struct Batch {
    /// `[n, obs_len]`.
    pub obs: Vec<f32>,
    /// `[n, obs_len]`.
    pub next_obs: Vec<f32>,
    /// `[n]`.
    pub reward: Vec<f32>,
    /// `[n]`, 1.0 where `s'` is terminal.
    pub terminated: Vec<f32>,
    /// `[n]`.
    pub action: Vec<usize>,
    /// `[n]` full states of `s` (empty unless the buffer keeps states).
    pub states: Vec<State>,
}

impl ReplayBuffer {
    /// An empty buffer of `capacity` transitions of observation length `obs_len`.
    pub fn new(capacity: usize, obs_len: usize, keep_states: bool) -> Self {
        let capacity = capacity.max(1);
        ReplayBuffer {
            capacity,
            obs_len,
            len: 0,
            next: 0,
            rows: vec![0.0; capacity * (2 * obs_len + 3)],
            states: keep_states.then(|| vec![State::default(); capacity]),
        }
    }

    /// Transitions stored.
    pub fn len(&self) -> usize {
        self.len
    }
    /// Whether nothing is stored.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Saves the stored transitions into `st` under `name.*`.
    pub(crate) fn save(&self, st: &mut TrainState, name: &str) -> Result<(), StateError> {
        let w = 2 * self.obs_len + 3;
        st.put(&format!("{name}.len"), self.len)?;
        st.put(&format!("{name}.next"), self.next)?;
        st.put_array(
            &format!("{name}.rows"),
            Array::F32(self.rows[..self.len * w].to_vec()),
        );
        if let Some(states) = &self.states {
            put_states(st, &format!("{name}.states"), &states[..self.len]);
        }
        Ok(())
    }

    /// Restores what [`ReplayBuffer::save`] saved into this (empty, same-shaped) buffer.
    pub(crate) fn restore(&mut self, st: &TrainState, name: &str) -> Result<(), StateError> {
        let w = 2 * self.obs_len + 3;
        let len: usize = st.get(&format!("{name}.len"))?;
        let next: usize = st.get(&format!("{name}.next"))?;
        if len > self.capacity
            || next >= self.capacity.max(1)
            || (len < self.capacity && next != len % self.capacity)
        {
            return Err(StateError(format!(
                "{name}: {len} rows (next {next}) do not fit a memory of {}",
                self.capacity
            )));
        }
        let rows = st.f32s(&format!("{name}.rows"), len * w)?;
        self.rows[..len * w].copy_from_slice(rows);
        if let Some(states) = &mut self.states {
            let saved = get_states(st, &format!("{name}.states"), len)?;
            states[..len].copy_from_slice(&saved);
        }
        (self.len, self.next) = (len, next);
        Ok(())
    }

    /// Stores one transition, overwriting the oldest when full.
    pub fn push(
        &mut self,
        obs: &[f32],
        action: usize,
        reward: f32,
        next_obs: &[f32],
        terminated: bool,
        state: &State,
    ) {
        let (i, d) = (self.next, self.obs_len);
        let w = 2 * d + 3;
        let row = &mut self.rows[i * w..(i + 1) * w];
        row[..d].copy_from_slice(&obs[..d]);
        row[d..2 * d].copy_from_slice(&next_obs[..d]);
        row[2 * d] = reward;
        row[2 * d + 1] = terminated as u8 as f32;
        row[2 * d + 2] = action as f32;
        if let Some(s) = &mut self.states {
            s[i] = *state;
        }
        self.next = (self.next + 1) % self.capacity;
        self.len = (self.len + 1).min(self.capacity);
    }

    /// Samples `n` transitions uniformly with replacement into `out`.
    pub fn sample(&self, n: usize, rng: &mut impl Rng, out: &mut Batch) {
        let d = self.obs_len;
        out.obs.resize(n * d, 0.0);
        out.next_obs.resize(n * d, 0.0);
        out.reward.resize(n, 0.0);
        out.terminated.resize(n, 0.0);
        out.action.resize(n, 0);
        if self.states.is_some() {
            out.states.resize(n, State::default());
        }
        for b in 0..n {
            let i = ((rng.next_u64() as u128 * self.len as u128) >> 64) as usize;
            let w = 2 * d + 3;
            let row = &self.rows[i * w..(i + 1) * w];
            out.obs[b * d..(b + 1) * d].copy_from_slice(&row[..d]);
            out.next_obs[b * d..(b + 1) * d].copy_from_slice(&row[d..2 * d]);
            out.reward[b] = row[2 * d];
            out.terminated[b] = row[2 * d + 1];
            out.action[b] = row[2 * d + 2] as usize;
            if let Some(s) = &self.states {
                out.states[b] = s[i];
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn ring_overwrites_oldest_and_samples_stored_rows() {
        let mut r = ReplayBuffer::new(3, 2, false);
        let s = State::default();
        for k in 0..5 {
            let v = k as f32;
            r.push(&[v, v], k, v, &[v + 0.5, v + 0.5], k == 4, &s);
        }
        assert_eq!(r.len(), 3);
        let mut b = Batch::default();
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(0);
        r.sample(200, &mut rng, &mut b);
        let mut seen = [false; 5];
        for i in 0..200 {
            let k = b.reward[i] as usize;
            assert!(k >= 2, "overwritten transition {k} sampled");
            seen[k] = true;
            assert_eq!(b.obs[2 * i], k as f32);
            assert_eq!(b.next_obs[2 * i + 1], k as f32 + 0.5);
            assert_eq!(b.action[i], k);
            assert_eq!(b.terminated[i], (k == 4) as u8 as f32);
        }
        assert!(seen[2] && seen[3] && seen[4]);
    }

    #[test]
    fn save_and_restore_keep_rows_states_and_position() {
        let game = pong_env::Game::new(pong_env::EnvConfig::small()).unwrap();
        let mut r = ReplayBuffer::new(4, 2, true);
        for k in 0..6 {
            let v = k as f32;
            r.push(&[v, v], k % 3, v, &[v, v], false, &game.reset(k as u64));
        }
        let mut st = TrainState::default();
        r.save(&mut st, "replay").unwrap();
        let mut back = ReplayBuffer::new(4, 2, true);
        back.restore(&st, "replay").unwrap();
        assert_eq!((back.len, back.next), (r.len, r.next));
        assert_eq!(back.rows, r.rows);
        assert_eq!(back.states, r.states);
        // The same draws sample the same rows.
        let (mut a, mut b) = (Batch::default(), Batch::default());
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(5);
        let mut rng2 = rng.clone();
        r.sample(16, &mut rng, &mut a);
        back.sample(16, &mut rng2, &mut b);
        assert_eq!(a.obs, b.obs);
        assert!(ReplayBuffer::new(3, 2, true)
            .restore(&st, "replay")
            .is_err());
    }
}
