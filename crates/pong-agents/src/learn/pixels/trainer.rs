//! A pixel run as a [`Trainer`]: its whole state saved between episodes and restored, how far
//! it is, its metrics and validations, its outcome.

use super::{PixelTrainer, Slot, RECIPE};
use crate::learn::general::GeneralConfig;
use crate::learn::nets::{restore_weights, save_weights};
use crate::learn::state::{get_states, put_states};
use crate::learn::trainer::state_header;
use crate::learn::{rng_from_text, EpisodeMetrics, EvalPoint, RunLength, StateError};
use crate::learn::{TrainError, TrainOutcome, TrainProgress, TrainState, Trainer};
use crate::nn::Cnn;
use crate::value::CheckpointKind;
use pong_env::pixels::PixelConfig;
use pong_env::{EnvConfig, Noise, State};

impl Trainer for PixelTrainer {
    type Inputs<'a> = ();
    type Outcome = TrainOutcome<Cnn>;
    const KIND: CheckpointKind = CheckpointKind::Dvn;

    /// The run saved in `st`: it continues exactly as the run that was saved would have.
    fn restore(st: &TrainState, (): ()) -> Result<Self, TrainError> {
        let recipe: Option<String> = st.get("recipe").ok();
        if recipe.as_deref() != Some(RECIPE) {
            return Err(StateError("holds no pixel run".into()).into());
        }
        let env: EnvConfig = st.get("env")?;
        let cfg: GeneralConfig = st.get("config")?;
        let pixels =
            PixelConfig::parse(&st.get::<String>("pixels")?).map_err(|e| StateError(e.0))?;
        let mut t = Self::new(env, &cfg, pixels)?;
        t.next_episode = st.get("next_episode")?;
        t.frames = st.get("frames")?;
        t.next_eval = st.get("next_eval")?;
        t.replay_next = st.get("replay_next")?;
        t.rng = rng_from_text(&st.get::<String>("rng")?)?;
        let episodes: Vec<u64> = st.get("slots")?;
        if episodes.len() != cfg.envs {
            return Err(StateError("episodes in play do not fit the run".into()).into());
        }
        let states = get_states(st, "slot_states", episodes.len())?;
        t.slots = episodes
            .iter()
            .zip(states)
            .map(|(&episode, state)| Slot {
                episode,
                state,
                noise: Noise::of_episode(cfg.seed.wrapping_add(episode)),
            })
            .collect();
        let len: usize = st.get("replay.len")?;
        if len > cfg.replay || t.replay_next >= cfg.replay {
            return Err(StateError("replay does not fit its capacity".into()).into());
        }
        t.replay = get_states(st, "replay.states", len)?;
        restore_weights(st, &mut t.online.net, &mut t.target, &mut t.adam)?;
        t.log.restore(st)?;
        Ok(t)
    }

    fn save(&self) -> Result<TrainState, StateError> {
        let mut st = state_header(
            Self::KIND,
            "env",
            &self.env,
            &self.cfg,
            self.episodes_done(),
            &self.rng,
        )?;
        st.put("recipe", RECIPE)?;
        st.put("pixels", self.pixels.to_string())?;
        st.put("frames", self.frames)?;
        st.put("next_episode", self.next_episode)?;
        st.put("next_eval", self.next_eval)?;
        st.put("replay_next", self.replay_next)?;
        st.put(
            "slots",
            self.slots.iter().map(|s| s.episode).collect::<Vec<_>>(),
        )?;
        let states: Vec<State> = self.slots.iter().map(|s| s.state).collect();
        put_states(&mut st, "slot_states", &states);
        put_states(&mut st, "replay.states", &self.replay);
        st.put("replay.len", self.replay.len())?;
        save_weights(&mut st, &self.online.net, &self.target, &self.adam)?;
        self.log.save(&mut st)?;
        Ok(st)
    }

    fn step(&mut self) -> Option<EpisodeMetrics> {
        self.train_until_episode()
    }

    fn is_done(&self) -> bool {
        PixelTrainer::is_done(self)
    }

    fn progress(&self) -> TrainProgress {
        TrainProgress {
            episodes: self.episodes_done(),
            frames: self.frames,
            length: RunLength::Frames(self.cfg.frames),
        }
    }

    fn metrics(&self) -> &[EpisodeMetrics] {
        &self.log.metrics
    }

    fn evals(&self) -> &[EvalPoint] {
        &self.log.evals
    }

    /// Metrics, validations, final and best weights (in reward units).
    fn finish(self) -> TrainOutcome<Cnn> {
        let last = self.online();
        let mut out = self.log.finish(last);
        if !out.best_hits.is_finite() {
            out.best = out.last.clone();
        }
        out
    }
}
