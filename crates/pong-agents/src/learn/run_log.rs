//! What a training run records: a row per episode, the periodic greedy evaluations, and the
//! weights of the best evaluation kept beside the last.

use super::state::{Array, StateError, TrainState};
use crate::nn::{Mlp, Weights};
use pong_env::State;
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// One row of `metrics.csv`: what one training episode did.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EpisodeMetrics {
    /// Episode index, from 0.
    pub episode: u64,
    /// Hits in the episode.
    pub hits: u64,
    /// Frames in the episode.
    pub steps: u64,
    /// Exploration rate during the episode.
    pub epsilon: f64,
    /// Mean training loss over the episode's gradient steps (0 before training starts).
    pub mean_loss: f64,
    /// Wall-clock seconds since training started, at the end of the episode.
    pub wall_s: f64,
}

/// A periodic greedy evaluation during training.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EvalPoint {
    /// Episodes trained when it ran.
    pub episode: u64,
    /// Mean hits of the greedy policy on the fixed evaluation seeds.
    pub mean_hits: f64,
    /// Env frames played when it ran.
    #[serde(default)]
    pub frames: u64,
}

/// What a training run produced.
#[derive(Clone, Debug)]
pub struct TrainOutcome<N = Mlp> {
    /// One row per episode.
    pub metrics: Vec<EpisodeMetrics>,
    /// The periodic greedy evaluations.
    pub evals: Vec<EvalPoint>,
    /// Final weights.
    pub last: N,
    /// Weights of the best greedy evaluation (ties: the later one).
    pub best: N,
    /// Episodes trained when the best weights were taken.
    pub best_episode: u64,
    /// Mean hits of the best greedy evaluation.
    pub best_hits: f64,
    /// Frames played.
    pub frames: u64,
    /// Gradient steps taken.
    pub grad_steps: u64,
    /// Frames the acting policy simulated.
    pub sim_frames: u64,
    /// Wall-clock seconds.
    pub wall_s: f64,
}

/// The bookkeeping every trainer shares: per-episode metrics, periodic greedy evaluations, and
/// the weights of the best evaluation (ties: the later one).
#[derive(Clone, Debug)]
pub(crate) struct RunLog<N: Weights = Mlp> {
    start: Instant,
    pub(crate) metrics: Vec<EpisodeMetrics>,
    pub(crate) evals: Vec<EvalPoint>,
    pub(crate) best: N,
    pub(crate) best_hits: f64,
    pub(crate) best_episode: u64,
    loss_sum: f64,
    loss_n: u64,
    /// Frames played.
    pub(crate) frames: u64,
    /// Gradient steps taken.
    pub(crate) grad_steps: u64,
    /// Frames the acting policy simulated.
    pub(crate) sim_frames: u64,
    /// Episodes between greedy evaluations (0: only after the last).
    eval_every: u64,
    /// Episodes in the run.
    episodes: u64,
}

impl<N: Weights> RunLog<N> {
    /// A log for a run of `episodes` episodes of `net`, evaluated every `eval_every`.
    pub(crate) fn new(net: &N, episodes: u64, eval_every: u64) -> Self {
        RunLog {
            eval_every,
            episodes,
            start: Instant::now(),
            metrics: Vec::new(),
            evals: Vec::new(),
            best: net.clone(),
            best_hits: f64::NEG_INFINITY,
            best_episode: 0,
            loss_sum: 0.0,
            loss_n: 0,
            frames: 0,
            grad_steps: 0,
            sim_frames: 0,
        }
    }

    /// Saves the log (between episodes) into `st`.
    pub(crate) fn save(&self, st: &mut TrainState) -> Result<(), StateError> {
        st.put("log.metrics", &self.metrics)?;
        st.put("log.evals", &self.evals)?;
        st.put(
            "log.best_hits",
            self.best_hits.is_finite().then_some(self.best_hits),
        )?;
        st.put("log.best_episode", self.best_episode)?;
        st.put("log.frames", self.frames)?;
        st.put("log.grad_steps", self.grad_steps)?;
        st.put("log.sim_frames", self.sim_frames)?;
        st.put("log.wall_s", self.start.elapsed().as_secs_f64())?;
        // As bits: a JSON float may not parse back to the same f64.
        st.put("log.loss", (self.loss_sum.to_bits(), self.loss_n))?;
        st.put_array("log.best", Array::F32(self.best.params().to_vec()));
        Ok(())
    }

    /// Restores what [`RunLog::save`] saved; the clock goes on from the saved wall time.
    pub(crate) fn restore(&mut self, st: &TrainState) -> Result<(), StateError> {
        self.metrics = st.get("log.metrics")?;
        self.evals = st.get("log.evals")?;
        self.best_hits = st
            .get::<Option<f64>>("log.best_hits")?
            .unwrap_or(f64::NEG_INFINITY);
        self.best_episode = st.get("log.best_episode")?;
        self.frames = st.get("log.frames")?;
        self.grad_steps = st.get("log.grad_steps")?;
        self.sim_frames = st.get("log.sim_frames")?;
        let wall: f64 = st.get("log.wall_s")?;
        self.start = Instant::now()
            .checked_sub(std::time::Duration::from_secs_f64(wall.clamp(0.0, 1e9)))
            .unwrap_or_else(Instant::now);
        let n = self.best.params().len();
        if !self.best.set_params(st.f32s("log.best", n)?) {
            return Err(StateError("log.best: wrong length".into()));
        }
        // The losses since the last finished episode (none when a trainer saves between
        // episodes; a checkpoint written before they were kept has none either).
        let (bits, n): (u64, u64) = st.get("log.loss").unwrap_or((0, 0));
        (self.loss_sum, self.loss_n) = (f64::from_bits(bits), n);
        Ok(())
    }

    /// Records one gradient step's loss.
    pub(crate) fn step(&mut self, loss: f32) {
        self.grad_steps += 1;
        self.loss_sum += loss as f64;
        self.loss_n += 1;
    }

    /// Closes episode `ep` (final state `s`, exploration `eps`): its metrics row, and a greedy
    /// evaluation of `net` by `eval` every `eval_every` episodes and after the last.
    pub(crate) fn end_episode(
        &mut self,
        ep: u64,
        s: &State,
        eps: f64,
        net: &N,
        eval: impl Fn(&N) -> f64,
    ) -> &EpisodeMetrics {
        self.push_episode(ep, s, eps);
        if (self.eval_every > 0 && (ep + 1).is_multiple_of(self.eval_every))
            || ep + 1 == self.episodes
        {
            let point = EvalPoint {
                episode: ep + 1,
                mean_hits: eval(net),
                frames: self.frames,
            };
            self.push_eval(point, net);
        }
        self.metrics.last().expect("just pushed")
    }

    /// Records a finished episode `ep` (final state `s`, exploration `eps`) of a trainer that
    /// evaluates on its own schedule.
    pub(crate) fn push_episode(&mut self, ep: u64, s: &State, eps: f64) {
        let m = EpisodeMetrics {
            episode: ep,
            hits: s.hits,
            steps: s.steps,
            epsilon: eps,
            mean_loss: if self.loss_n > 0 {
                self.loss_sum / self.loss_n as f64
            } else {
                0.0
            },
            wall_s: self.start.elapsed().as_secs_f64(),
        };
        (self.loss_sum, self.loss_n) = (0.0, 0);
        self.metrics.push(m);
    }

    /// Records an evaluation of `net`, keeping it as the best if it is (ties: the later one).
    pub(crate) fn push_eval(&mut self, point: EvalPoint, net: &N) {
        if point.mean_hits >= self.best_hits {
            (self.best, self.best_hits, self.best_episode) =
                (net.clone(), point.mean_hits, point.episode);
        }
        self.evals.push(point);
    }

    /// The outcome, with `last` as the final weights.
    pub(crate) fn finish(self, last: N) -> TrainOutcome<N> {
        TrainOutcome {
            wall_s: self.start.elapsed().as_secs_f64(),
            metrics: self.metrics,
            evals: self.evals,
            last,
            best: self.best,
            best_episode: self.best_episode,
            best_hits: self.best_hits,
            frames: self.frames,
            grad_steps: self.grad_steps,
            sim_frames: self.sim_frames,
        }
    }
}
