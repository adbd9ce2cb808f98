//! A general run as a [`Trainer`]: its whole state saved between episodes and restored, how far
//! it is, its metrics and validations, its outcome.

use super::{GeneralConfig, GeneralTrainer, Slot, Source, RECIPE};
use crate::learn::state::{get_states, put_states, Array};
use crate::learn::trainer::state_header;
use crate::learn::{rng_from_text, EpisodeMetrics, EvalPoint, RunLength, StateError};
use crate::learn::{TrainError, TrainOutcome, TrainProgress, TrainState, Trainer};
use crate::value::CheckpointKind;
use pong_env::{Noise, State};

impl Trainer for GeneralTrainer {
    type Inputs<'a> = ();
    type Outcome = TrainOutcome;
    const KIND: CheckpointKind = CheckpointKind::Dvn;

    /// The run saved in `st`: it continues exactly as the run that was saved would have.
    fn restore(st: &TrainState, (): ()) -> Result<Self, TrainError> {
        let recipe: Option<String> = st.get("recipe").ok();
        if recipe.as_deref() != Some(RECIPE) {
            return Err(StateError("holds no general-recipe run".into()).into());
        }
        let source: Source = st.get("source")?;
        let cfg: GeneralConfig = st.get("config")?;
        let mut t = Self::new(source, &cfg)?;
        // The games of every episode started, in the order they were built.
        let n_games: usize = st.get("games")?;
        let next_episode: u64 = st.get("next_episode")?;
        if matches!(t.source, Source::Family(_)) {
            if n_games as u64 != next_episode {
                return Err(StateError("games do not match the episodes".into()).into());
            }
            t.games.clear();
            for j in 0..next_episode {
                t.game_for(j)?;
            }
        }
        t.next_episode = next_episode;
        t.frames = st.get("frames")?;
        t.next_eval = st.get("next_eval")?;
        t.replay_next = st.get("replay_next")?;
        t.rng = rng_from_text(&st.get::<String>("rng")?)?;
        let slots: Vec<(u64, u32)> = st.get("slots")?;
        let states = get_states(st, "slot_states", slots.len())?;
        let bad_game = |g: u32| g as usize >= t.games.len();
        if slots.len() != cfg.envs || slots.iter().any(|&(_, g)| bad_game(g)) {
            return Err(StateError("episodes in play do not fit the run".into()).into());
        }
        t.slots = slots
            .iter()
            .zip(states)
            .map(|(&(episode, game), state)| Slot {
                episode,
                game,
                state,
                noise: Noise::of_episode(cfg.seed.wrapping_add(episode)),
            })
            .collect();
        let len: usize = st.get("replay.len")?;
        if len > cfg.replay {
            return Err(StateError("replay longer than its capacity".into()).into());
        }
        let games = st.u64s("replay.games", len)?;
        if games.len() > cfg.replay || games.iter().any(|&g| g as usize >= t.games.len()) {
            return Err(StateError("replay games do not fit the run".into()).into());
        }
        t.replay_games = games.iter().map(|&g| g as u32).collect();
        t.replay_states = get_states(st, "replay.states", games.len())?;
        if t.replay_next >= cfg.replay {
            return Err(StateError("replay position out of range".into()).into());
        }
        t.nets.restore(st)?;
        t.log.restore(st)?;
        Ok(t)
    }

    /// The whole state between episodes, to resume from.
    fn save(&self) -> Result<TrainState, StateError> {
        let mut st = state_header(
            Self::KIND,
            "source",
            &self.source,
            &self.cfg,
            self.episodes_done(),
            &self.rng,
        )?;
        st.put("recipe", RECIPE)?;
        st.put("frames", self.frames)?;
        st.put("next_episode", self.next_episode)?;
        st.put("next_eval", self.next_eval)?;
        st.put("replay_next", self.replay_next)?;
        st.put(
            "slots",
            self.slots
                .iter()
                .map(|s| (s.episode, s.game))
                .collect::<Vec<_>>(),
        )?;
        let states: Vec<State> = self.slots.iter().map(|s| s.state).collect();
        put_states(&mut st, "slot_states", &states);
        put_states(&mut st, "replay.states", &self.replay_states);
        st.put_array(
            "replay.games",
            Array::U64(self.replay_games.iter().map(|&g| g as u64).collect()),
        );
        st.put("games", self.games.len())?;
        st.put("replay.len", self.replay_states.len())?;
        self.nets.save(&mut st)?;
        self.log.save(&mut st)?;
        Ok(st)
    }

    fn step(&mut self) -> Option<EpisodeMetrics> {
        self.train_until_episode()
    }

    /// Whether the frame budget is spent.
    fn is_done(&self) -> bool {
        self.frames >= self.cfg.frames
    }

    fn progress(&self) -> TrainProgress {
        TrainProgress {
            episodes: self.episodes_done(),
            frames: self.frames,
            length: RunLength::Frames(self.cfg.frames),
        }
    }

    /// Metrics of the finished episodes, in the order they finished.
    fn metrics(&self) -> &[EpisodeMetrics] {
        &self.log.metrics
    }

    /// The greedy validations so far (`episode`: episodes finished by then).
    fn evals(&self) -> &[EvalPoint] {
        &self.log.evals
    }

    /// The run's outcome: metrics, validations, final and best weights (in reward units).
    fn finish(self) -> TrainOutcome {
        let last = self.online();
        let mut out = self.log.finish(last);
        out.best = if out.best_hits.is_finite() {
            out.best
        } else {
            out.last.clone()
        };
        out
    }
}
