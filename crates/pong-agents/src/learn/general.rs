//! The general recipe: one set of defaults that trains a value network able to guide search on
//! every game of the family (docs/algorithms.md §3.5). Beyond the thesis, and labelled so.
//!
//! What differs from thesis algorithm 4, and why:
//! - **inputs**: the general features ([`crate::value::general`]): units of the box and of one
//!   fall of the ball, balls in the order they land, every racket's slack for every ball;
//! - **time scale**: the discount is `gamma_unit` per time unit τ (one average fall), so
//!   `γ = gamma_unit^(1/τ)` per frame: a hit one fall away is worth the same on every field
//!   (γ = 0.95 per frame makes a hit 200 frames away worth 3·10⁻⁵ on `large`);
//! - **targets**: the model is exact, so every replayed state gets the model-based target
//!   `max_a [r(s,a) + γ·V′(T(s,a))]` over all joint actions (no bootstrapping from the action
//!   that happened to be explored); rewards are scaled by 1/100 inside, the saved net is scaled
//!   back so that it speaks the game's reward units;
//! - **experience**: `envs` episodes played at once, their greedy actions valued in one batched
//!   forward pass; ε decays linearly over the first `eps_fraction` of the frame budget; the
//!   budget is counted in env frames (`frames`), not episodes;
//! - **selection**: greedy validation episodes every `eval_every` frames on seeds `2^40 + j`
//!   (and, for a family, configs drawn from those seeds): never the evaluation seeds;
//! - **a family's defaults** ([`GeneralConfig::for_source`]): the plan inputs, targets of an
//!   ε-greedy player and replayed states with redrawn rackets, so that one net tells apart,
//!   on every size, the states one move from a loss from those with room to spare.
//!
//! Training episode j uses env seed `seed + j` (and, for a family, the config drawn with
//! [`family_seed`]`(seed, j)`).

use super::error::check;
use super::nets::{Nets, NetsConfig};
use super::run_log::RunLog;
use super::state::{states_from_f64, states_to_f64, Array, STATE_WIDTH};
use super::{capped_game, rng_from_text, rng_text, EpisodeMetrics, EvalPoint, EVAL_SEED_BASE};
use super::{HyperparameterError, StateError, TrainError, TrainOutcome, TrainState};
use crate::eval::play_episode;
use crate::nn::{loss, Mlp, Output, Pair, SplitWorkspace, Workspace};
use crate::policy::{argmax, GreedyAgent, Ties};
use crate::value::general::{gamma_per_frame, Slots};
use crate::value::{Features, ValueNet};
use pong_env::family::EnvFamily;
use pong_env::{EnvConfig, Game, State, MAX_ACTIONS};
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64Mcg;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// The recipe's name in checkpoints and run configs.
pub const RECIPE: &str = "general";

/// Rewards are multiplied by this inside the trainer; the saved net's output by its inverse.
const REWARD_SCALE: f32 = 0.01;

/// Most env frames a run may ask for.
pub const MAX_FRAMES: u64 = 1 << 40;

/// Every hyperparameter of the general recipe, one line each; the defaults are the recipe,
/// the same for every game.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GeneralConfig {
    /// Env frames of experience.
    pub frames: u64,
    /// Episodes played at once.
    pub envs: usize,
    /// Adam learning rate at the start.
    pub lr: f32,
    /// The learning rate decays linearly to `lr · lr_end` at the end of the budget (the final
    /// weights then settle instead of wandering).
    pub lr_end: f32,
    /// Minibatch size (replayed states).
    pub batch: usize,
    /// Hidden layer widths.
    pub hidden: Vec<usize>,
    /// Discount over one time unit τ (one average fall of the ball).
    pub gamma_unit: f64,
    /// A fixed discount per frame instead of `gamma_unit` (the thesis's way; for ablations).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gamma_frame: Option<f64>,
    /// What the net reads: the general features, or the thesis's raw observation (one game
    /// only; for ablations).
    pub inputs: Inputs,
    /// Gradient steps between target-network syncs.
    pub target_sync: u64,
    /// Frames each action is held in a target: `max_a [Σ_{j<k} γ^j r_j + γ^k V′(s_k)]`.
    pub target_frames: u64,
    /// Double-Q style targets: the action is the online net's argmax, its value the target
    /// net's (the max over many joint actions of a noisy V′ overestimates).
    pub double_q: bool,
    /// Targets of an ε-greedy player: `(1 − ε)·max_a + ε·mean_a` over the joint actions, with
    /// this ε (0: the max). A player that sometimes slips values room to spare: states one
    /// wrong move from a loss are worth less than states with a margin, which the max alone
    /// does not tell apart.
    #[serde(skip_serializing_if = "is_zero_f64")]
    pub target_eps: f64,
    /// The share of replayed states whose rackets are moved to uniformly drawn places (apart,
    /// in their order) before their targets are computed: the model is exact, so any state can
    /// be valued, and a player that plays well stops visiting the states next to a loss that
    /// its value must keep telling apart.
    #[serde(skip_serializing_if = "is_zero_f64")]
    pub racket_resample: f64,
    /// Replay memory capacity, states.
    pub replay: usize,
    /// Env frames per gradient step.
    pub frames_per_step: u64,
    /// Env frames before the first gradient step.
    pub warmup: u64,
    /// ε at the start.
    pub eps_start: f64,
    /// ε after the decay.
    pub eps_end: f64,
    /// ε decays linearly over this fraction of `frames`.
    pub eps_fraction: f64,
    /// Training episodes end after this many hits.
    pub hit_cap: u64,
    /// Env frames between greedy validations (and one at the end).
    pub eval_every: u64,
    /// Env frames between extra validations early in the run, before `eval_early_until`
    /// frames (0: none). A net learns fastest early; these validations (and the snapshots of
    /// what they judged) catch the strengths it passes through between two regular ones.
    #[serde(skip_serializing_if = "is_zero")]
    pub eval_early_every: u64,
    /// Env frames until which `eval_early_every` applies.
    #[serde(skip_serializing_if = "is_zero")]
    pub eval_early_until: u64,
    /// Episodes per greedy validation.
    pub eval_episodes: u64,
    /// Hit cap of the validation episodes.
    pub eval_hit_cap: u64,
    /// Seed of the run: network init, exploration, sampling.
    pub seed: u64,
}

fn is_zero(v: &u64) -> bool {
    *v == 0
}

fn is_zero_f64(v: &f64) -> bool {
    *v == 0.0
}

impl Default for GeneralConfig {
    fn default() -> Self {
        GeneralConfig {
            frames: 300_000,
            envs: 16,
            lr: 0.001,
            lr_end: 0.05,
            batch: 256,
            hidden: vec![64, 64],
            gamma_unit: 0.5,
            gamma_frame: None,
            inputs: Inputs::General,
            target_sync: 200,
            target_frames: 4,
            double_q: false,
            target_eps: 0.0,
            racket_resample: 0.0,
            replay: 200_000,
            frames_per_step: 4,
            warmup: 2_000,
            eps_start: 1.0,
            eps_end: 0.02,
            eps_fraction: 0.25,
            hit_cap: 15,
            eval_every: 25_000,
            eval_early_every: 0,
            eval_early_until: 0,
            eval_episodes: 20,
            eval_hit_cap: 30,
            seed: 0,
        }
    }
}

impl GeneralConfig {
    /// The recipe's defaults for `source`: [`GeneralConfig::default`] for one game; for a
    /// family, three more settings (docs/algorithms.md §3.5): the plan inputs (which racket
    /// takes which ball), ε-greedy targets and rackets redrawn in half the replayed states.
    /// Without them one net did not learn the two-racket, several-ball games across sizes;
    /// the single-game defaults stay those the single-game experiments were measured with.
    pub fn for_source(source: &Source) -> Self {
        match source {
            Source::Env(_) => GeneralConfig::default(),
            Source::Family(_) => GeneralConfig {
                inputs: Inputs::Plan,
                target_eps: 0.1,
                racket_resample: 0.5,
                ..GeneralConfig::default()
            },
        }
    }

    /// Checks every field before anything is built.
    pub fn validate(&self) -> Result<(), HyperparameterError> {
        check::count("frames", self.frames, MAX_FRAMES)?;
        check::count("envs", self.envs as u64, 4096)?;
        check::positive("lr", self.lr as f64)?;
        check::unit("lr_end", self.lr_end as f64)?;
        check::count("batch", self.batch as u64, 65_536)?;
        check::widths("hidden", &self.hidden)?;
        check::unit("gamma_unit", self.gamma_unit)?;
        if let Some(g) = self.gamma_frame {
            check::unit("gamma_frame", g)?;
        }
        check::count("target_sync", self.target_sync, u64::MAX)?;
        check::count("target_frames", self.target_frames, 1000)?;
        check::count("replay", self.replay as u64, super::dvn::MAX_REPLAY as u64)?;
        check::count("frames_per_step", self.frames_per_step, u64::MAX)?;
        check::finite("warmup", self.warmup as f64)?;
        check::unit("eps_start", self.eps_start)?;
        check::unit("eps_end", self.eps_end)?;
        check::unit("eps_fraction", self.eps_fraction)?;
        check::unit("target_eps", self.target_eps)?;
        check::unit("racket_resample", self.racket_resample)?;
        check::count("hit_cap", self.hit_cap, u64::MAX)?;
        check::count("eval_every", self.eval_every, u64::MAX)?;
        // One of the pair without the other would ask for early validations and get none.
        if self.eval_early_until > 0 || self.eval_early_every > 0 {
            check::count("eval_early_every", self.eval_early_every, u64::MAX)?;
            check::count("eval_early_until", self.eval_early_until, u64::MAX)?;
        }
        check::count(
            "eval_episodes",
            self.eval_episodes,
            super::dvn::MAX_EPISODES,
        )?;
        check::count("eval_hit_cap", self.eval_hit_cap, u64::MAX)?;
        if self.batch > self.replay {
            return Err(HyperparameterError {
                field: "batch",
                reason: format!(
                    "must be at most replay ({}), got {}",
                    self.replay, self.batch
                ),
            });
        }
        Ok(())
    }

    /// The discount per frame on `game`.
    pub fn gamma_on(&self, game: &EnvConfig) -> f32 {
        match self.gamma_frame {
            Some(g) => g as f32,
            None => gamma_per_frame(game, self.gamma_unit),
        }
    }

    /// The frame count of the first validation after `frames` frames.
    pub fn next_validation(&self, frames: u64) -> u64 {
        let next = |every: u64| (frames / every + 1) * every;
        let regular = next(self.eval_every);
        if self.eval_early_every > 0 && frames < self.eval_early_until {
            regular.min(next(self.eval_early_every))
        } else {
            regular
        }
    }

    /// ε after `frames` frames.
    pub fn epsilon(&self, frames: u64) -> f64 {
        let span = self.eps_fraction * self.frames as f64;
        if span <= 0.0 {
            return self.eps_end;
        }
        let f = (frames as f64 / span).min(1.0);
        self.eps_start + (self.eps_end - self.eps_start) * f
    }
}

/// What a general-recipe net reads.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Inputs {
    /// [`crate::value::general`]: any game of the family.
    #[default]
    General,
    /// The general inputs and the best assignment of balls to rackets
    /// ([`crate::value::general::write_plan`]): any game of the family.
    Plan,
    /// The observation of docs/game.md §1.5, min-max scaled: one game only.
    Obs,
}

/// What a general run trains on: one game, or a family of games.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Source {
    /// Every episode on this game.
    Env(EnvConfig),
    /// Episode j on the config the family draws with [`family_seed`]`(seed, j)`.
    Family(EnvFamily),
}

impl Source {
    /// The feature slots a net for this source needs.
    pub fn slots(&self) -> Slots {
        match self {
            Source::Env(c) => Slots::of(c),
            Source::Family(f) => {
                let (balls, rackets) = f.max_counts();
                Slots { balls, rackets }
            }
        }
    }

    /// The config of training episode `j` of a run seeded `seed`.
    pub fn config(&self, seed: u64, j: u64) -> EnvConfig {
        match self {
            Source::Env(c) => c.clone(),
            Source::Family(f) => f.sample(family_seed(seed, j)),
        }
    }

    /// The config of validation episode `j`.
    pub fn validation_config(&self, j: u64) -> EnvConfig {
        match self {
            Source::Env(c) => c.clone(),
            Source::Family(f) => f.sample(EVAL_SEED_BASE + j),
        }
    }
}

/// The seed a family draws training episode `j`'s config with.
pub fn family_seed(seed: u64, j: u64) -> u64 {
    seed.wrapping_mul(0x9e37_79b9_7f4a_7c15).wrapping_add(j)
}

/// `net` trained on rewards scaled by [`REWARD_SCALE`], as a net in the game's reward units.
fn in_reward_units(net: &Mlp) -> Mlp {
    let mut out = net.clone();
    let l = out.n_layers() - 1;
    let w: Vec<f32> = out
        .weight_out_in(l)
        .iter()
        .map(|v| v / REWARD_SCALE)
        .collect();
    let b: Vec<f32> = out.bias(l).iter().map(|v| v / REWARD_SCALE).collect();
    out.set_layer(l, &w, &b);
    out
}

/// A game of the run with its discount per frame.
#[derive(Clone, Debug)]
struct RunGame {
    game: Game,
    gamma: f32,
}

/// One of the episodes being played.
#[derive(Clone, Copy, Debug)]
struct Slot {
    /// Its episode index.
    episode: u64,
    /// Index into the run's games.
    game: u32,
    state: State,
}

/// Buffers of one gradient step and one collection step, allocated once.
#[derive(Clone, Debug)]
struct Scratch {
    /// Replay rows of the batch.
    rows: Vec<usize>,
    /// Inputs of the batch's states, `[batch, d]`.
    x: Vec<f32>,
    /// Inputs of every successor, `[rows, d]`.
    succ_x: Vec<f32>,
    /// Scaled reward, alive flag and discount of every successor.
    succ_r: Vec<f32>,
    succ_alive: Vec<f32>,
    /// The first successor of each batch row (and one past the last).
    succ_start: Vec<usize>,
    /// `V′` of the successors.
    vt: Vec<f32>,
    vo: Vec<f32>,
    y: Vec<f32>,
    t: Vec<f32>,
    dz: Vec<f32>,
    /// Collection: each slot's action, which slots act greedily and their successors' values.
    actions: Vec<usize>,
    greedy: Vec<usize>,
    values: Vec<f32>,
    ws: Workspace,
}

/// A general-recipe training run, stepped one finished episode at a time.
pub struct GeneralTrainer {
    source: Source,
    cfg: GeneralConfig,
    features: Features,
    /// Every game played so far (one for a single env; one per episode for a family).
    games: Vec<RunGame>,
    nets: Nets,
    ws: SplitWorkspace,
    target_ws: SplitWorkspace,
    /// The online net on the targets' successors (double-Q).
    online_succ_ws: SplitWorkspace,
    pair: Option<Pair>,
    rng: Pcg64Mcg,
    /// Replayed states and their games: a ring of `cfg.replay`.
    replay_states: Vec<State>,
    replay_games: Vec<u32>,
    replay_next: usize,
    slots: Vec<Slot>,
    next_episode: u64,
    frames: u64,
    log: RunLog,
    next_eval: u64,
    /// The validations since the last [`GeneralTrainer::take_validated`], with the weights they
    /// judged (not part of the saved state: a run writes them out before it saves).
    validated: Vec<(EvalPoint, Mlp)>,
    scratch: Scratch,
}

impl GeneralTrainer {
    /// A fresh run on `source`.
    pub fn new(source: Source, cfg: &GeneralConfig) -> Result<Self, TrainError> {
        cfg.validate()?;
        if let Source::Family(f) = &source {
            f.validate()?;
        }
        let features = match (cfg.inputs, &source) {
            (Inputs::General, _) => Features::General(source.slots()),
            (Inputs::Plan, _) => Features::Plan(source.slots()),
            (Inputs::Obs, Source::Env(_)) => Features::Obs,
            (Inputs::Obs, Source::Family(_)) => {
                return Err(HyperparameterError {
                    field: "inputs",
                    reason: "obs reads one game's observation; a family needs general".into(),
                }
                .into())
            }
        };
        let first = capped_game(&source.config(cfg.seed, 0), cfg.hit_cap)?;
        let nets = Nets::new(
            &first,
            NetsConfig {
                hidden: &cfg.hidden,
                lr: cfg.lr,
                target_sync: cfg.target_sync,
                seed: cfg.seed,
            },
            1,
            Output::Linear,
            features,
        );
        let d = features.len(&first);
        let succ_rows = cfg.batch * MAX_ACTIONS;
        let collect_rows = cfg.envs * MAX_ACTIONS;
        let scratch = Scratch {
            rows: vec![0; cfg.batch],
            x: vec![0.0; cfg.batch * d],
            succ_x: vec![0.0; succ_rows.max(collect_rows) * d],
            succ_r: vec![0.0; succ_rows.max(collect_rows)],
            succ_alive: vec![0.0; succ_rows.max(collect_rows)],
            succ_start: vec![0; cfg.batch.max(cfg.envs) + 1],
            vt: vec![0.0; succ_rows],
            vo: vec![0.0; succ_rows],
            y: vec![0.0; cfg.batch],
            t: vec![0.0; cfg.batch],
            dz: vec![0.0; cfg.batch],
            actions: vec![0; cfg.envs],
            greedy: Vec::with_capacity(cfg.envs),
            values: vec![0.0; collect_rows],
            ws: nets.online.net.workspace(collect_rows),
        };
        let mut t = GeneralTrainer {
            ws: SplitWorkspace::new(&nets.online.net, cfg.batch),
            target_ws: SplitWorkspace::new(&nets.target, succ_rows),
            online_succ_ws: SplitWorkspace::new(&nets.online.net, succ_rows),
            pair: Pair::new(),
            rng: Pcg64Mcg::seed_from_u64(crate::policy::agent_seed(cfg.seed)),
            replay_states: Vec::with_capacity(cfg.replay.min(1 << 20)),
            replay_games: Vec::with_capacity(cfg.replay.min(1 << 20)),
            replay_next: 0,
            slots: Vec::with_capacity(cfg.envs),
            next_episode: 0,
            frames: 0,
            log: RunLog::new(&nets.online.net, u64::MAX, 0),
            next_eval: cfg.next_validation(0),
            validated: Vec::new(),
            games: Vec::new(),
            nets,
            features,
            source,
            cfg: cfg.clone(),
            scratch,
        };
        for _ in 0..cfg.envs {
            let slot = t.start_episode()?;
            t.slots.push(slot);
        }
        Ok(t)
    }

    /// The features the net reads.
    pub fn features(&self) -> Features {
        self.features
    }

    /// The run's config.
    pub fn config(&self) -> &GeneralConfig {
        &self.cfg
    }

    /// What the run trains on.
    pub fn source(&self) -> &Source {
        &self.source
    }

    /// Env frames played so far.
    pub fn frames(&self) -> u64 {
        self.frames
    }

    /// Whether the frame budget is spent.
    pub fn is_done(&self) -> bool {
        self.frames >= self.cfg.frames
    }

    /// Episodes finished so far.
    pub fn episodes_done(&self) -> u64 {
        self.log.metrics.len() as u64
    }

    /// Metrics of the finished episodes, in the order they finished.
    pub fn metrics(&self) -> &[EpisodeMetrics] {
        &self.log.metrics
    }

    /// The greedy validations so far (`episode`: episodes finished by then).
    pub fn evals(&self) -> &[EvalPoint] {
        &self.log.evals
    }

    /// Env frames at each validation.
    pub fn eval_frames(&self) -> Vec<u64> {
        self.log.evals.iter().map(|e| e.frames).collect()
    }

    /// The online net as it is now, in the game's reward units.
    pub fn online(&self) -> Mlp {
        in_reward_units(&self.nets.online.net)
    }

    /// Builds the game of episode `j` (a family draws a new one), returns its index.
    fn game_for(&mut self, j: u64) -> Result<u32, TrainError> {
        if matches!(self.source, Source::Env(_)) && !self.games.is_empty() {
            return Ok(0);
        }
        let game = capped_game(&self.source.config(self.cfg.seed, j), self.cfg.hit_cap)?;
        let gamma = self.cfg.gamma_on(game.config());
        self.games.push(RunGame { game, gamma });
        Ok((self.games.len() - 1) as u32)
    }

    fn start_episode(&mut self) -> Result<Slot, TrainError> {
        let j = self.next_episode;
        self.next_episode += 1;
        let g = self.game_for(j)?;
        let state = self.games[g as usize]
            .game
            .reset(self.cfg.seed.wrapping_add(j));
        Ok(Slot {
            episode: j,
            game: g,
            state,
        })
    }

    /// Plays and learns until the next episode finishes (its metrics), or until the frame
    /// budget is spent (then `None`).
    pub fn train_until_episode(&mut self) -> Option<EpisodeMetrics> {
        let before = self.log.metrics.len();
        while !self.is_done() && self.log.metrics.len() == before {
            self.collect_step();
            let due = (self.frames.saturating_sub(self.cfg.warmup)) / self.cfg.frames_per_step;
            let ready =
                self.replay_states.len() >= self.cfg.batch && self.frames >= self.cfg.warmup;
            while ready && self.log.grad_steps < due {
                self.gradient_step();
            }
            if self.frames >= self.next_eval || self.is_done() {
                self.validate();
                self.next_eval = self.cfg.next_validation(self.frames);
            }
        }
        (self.log.metrics.len() > before).then(|| self.log.metrics[before].clone())
    }

    /// One frame of every episode being played (fewer at the end of the budget).
    fn collect_step(&mut self) {
        let eps = self.cfg.epsilon(self.frames);
        let n = (self.slots.len() as u64).min(self.cfg.frames - self.frames) as usize;
        let d = self.features.len(&self.games[0].game);
        let sc = &mut self.scratch;
        // Which slots explore, and the successors of the others, valued in one pass.
        sc.greedy.clear();
        let actions = &mut sc.actions;
        let mut k = 0;
        for (i, slot) in self.slots[..n].iter().enumerate() {
            let g = &self.games[slot.game as usize];
            let na = g.game.n_actions();
            if self.rng.random::<f64>() < eps {
                actions[i] = self.rng.random_range(0..na);
                continue;
            }
            sc.greedy.push(i);
            sc.succ_start[sc.greedy.len() - 1] = k;
            for a in 0..na {
                let mut s2 = slot.state;
                let st = g.game.step(&mut s2, a);
                self.nets
                    .online
                    .scale(&g.game, &s2, &mut sc.succ_x[k * d..(k + 1) * d]);
                sc.succ_r[k] = st.reward as f32 * REWARD_SCALE;
                sc.succ_alive[k] = (!st.terminated) as u8 as f32 * g.gamma;
                k += 1;
            }
        }
        sc.succ_start[sc.greedy.len()] = k;
        if k > 0 {
            self.nets.online.net.forward_batch(
                &sc.succ_x[..k * d],
                k,
                &mut sc.ws,
                &mut sc.values[..k],
            );
        }
        for (gi, &i) in sc.greedy.iter().enumerate() {
            let (a0, a1) = (sc.succ_start[gi], sc.succ_start[gi + 1]);
            let mut scores = [0.0f32; MAX_ACTIONS];
            for (j, a) in (a0..a1).enumerate() {
                scores[j] = sc.succ_r[a] + sc.succ_alive[a] * sc.values[a];
            }
            actions[i] = argmax(&scores[..a1 - a0], Ties::Random, &mut self.rng);
        }
        for i in 0..n {
            let slot = self.slots[i];
            // Remember the state: the model gives its successors when it is replayed.
            if self.replay_states.len() < self.cfg.replay {
                self.replay_states.push(slot.state);
                self.replay_games.push(slot.game);
            } else {
                self.replay_states[self.replay_next] = slot.state;
                self.replay_games[self.replay_next] = slot.game;
            }
            self.replay_next = (self.replay_next + 1) % self.cfg.replay;
            let mut s = slot.state;
            let st = self.games[slot.game as usize]
                .game
                .step(&mut s, self.scratch.actions[i]);
            self.frames += 1;
            self.log.frames += 1;
            if st.done() {
                self.log.push_episode(slot.episode, &s, eps);
                // Games were validated when the run started: a new episode always starts.
                match self.start_episode() {
                    Ok(next) => self.slots[i] = next,
                    Err(_) => self.slots[i].state = s,
                }
            } else {
                self.slots[i].state = s;
            }
        }
    }

    /// One gradient step on replayed states with model-based targets.
    fn gradient_step(&mut self) {
        let n = self.cfg.batch;
        let d = self.features.len(&self.games[0].game);
        let sc = &mut self.scratch;
        let len = self.replay_states.len();
        for r in sc.rows.iter_mut() {
            *r = self.rng.random_range(0..len);
        }
        let mut k = 0;
        for (b, &row) in sc.rows.iter().enumerate() {
            let g = &self.games[self.replay_games[row] as usize];
            let mut s = self.replay_states[row];
            let p = self.cfg.racket_resample;
            if p > 0.0 && self.rng.random_bool(p) {
                resample_rackets(&g.game, &mut s, &mut self.rng);
            }
            self.nets
                .online
                .scale(&g.game, &s, &mut sc.x[b * d..(b + 1) * d]);
            sc.succ_start[b] = k;
            for a in 0..g.game.n_actions() {
                let mut s2 = s;
                let (mut ret, mut disc) = (0.0f32, 1.0f32);
                for _ in 0..self.cfg.target_frames {
                    let st = g.game.step(&mut s2, a);
                    ret += disc * st.reward as f32 * REWARD_SCALE;
                    if st.terminated {
                        disc = 0.0;
                        break;
                    }
                    disc *= g.gamma;
                }
                self.nets
                    .online
                    .scale(&g.game, &s2, &mut sc.succ_x[k * d..(k + 1) * d]);
                sc.succ_r[k] = ret;
                sc.succ_alive[k] = disc;
                k += 1;
            }
        }
        sc.succ_start[n] = k;
        self.target_ws.forward(
            self.pair.as_mut(),
            &self.nets.target,
            &sc.succ_x[..k * d],
            k,
            &mut sc.vt[..k],
        );
        if self.cfg.double_q {
            self.online_succ_ws.forward(
                self.pair.as_mut(),
                &self.nets.online.net,
                &sc.succ_x[..k * d],
                k,
                &mut sc.vo[..k],
            );
            for b in 0..n {
                let (mut best, mut at) = (f32::NEG_INFINITY, sc.succ_start[b]);
                for j in sc.succ_start[b]..sc.succ_start[b + 1] {
                    let v = sc.succ_r[j] + sc.succ_alive[j] * sc.vo[j];
                    if v > best {
                        (best, at) = (v, j);
                    }
                }
                sc.t[b] = sc.succ_r[at] + sc.succ_alive[at] * sc.vt[at];
            }
        } else {
            for b in 0..n {
                let mut best = f32::NEG_INFINITY;
                for j in sc.succ_start[b]..sc.succ_start[b + 1] {
                    best = best.max(sc.succ_r[j] + sc.succ_alive[j] * sc.vt[j]);
                }
                sc.t[b] = best;
            }
        }
        if self.cfg.target_eps > 0.0 {
            let eps = self.cfg.target_eps as f32;
            for b in 0..n {
                let succ = sc.succ_start[b]..sc.succ_start[b + 1];
                let count = succ.len() as f32;
                let sum: f32 = succ
                    .map(|j| sc.succ_r[j] + sc.succ_alive[j] * sc.vt[j])
                    .sum();
                sc.t[b] = (1.0 - eps) * sc.t[b] + eps * sum / count;
            }
        }
        let done = (self.frames as f64 / self.cfg.frames as f64).min(1.0) as f32;
        self.nets.adam.cfg.lr = self.cfg.lr * (1.0 + (self.cfg.lr_end - 1.0) * done);
        let t = &sc.t;
        let l = self.ws.loss_and_grad(
            self.pair.as_mut(),
            &self.nets.online.net,
            &sc.x,
            n,
            &mut sc.y,
            &mut sc.dz,
            |y, rows, dz| loss::mse_part(y, &t[rows], n, dz),
        );
        self.nets.step(&self.ws.grads, l, &mut self.log);
    }

    /// Greedy validation of the online net; keeps the best weights.
    fn validate(&mut self) {
        let net = self.online();
        let hits = validation_hits(
            &self.source,
            &net,
            self.features,
            &self.cfg,
            self.cfg.eval_episodes,
        );
        let episodes = self.episodes_done();
        let point = EvalPoint {
            episode: episodes,
            mean_hits: hits,
            frames: self.frames,
        };
        self.log.push_eval(point.clone(), &net);
        self.validated.push((point, net));
    }

    /// The validations since the last call, each with the weights it judged (in reward units):
    /// snapshots of the net at every strength it went through.
    pub fn take_validated(&mut self) -> Vec<(EvalPoint, Mlp)> {
        std::mem::take(&mut self.validated)
    }

    /// The whole state between episodes, to resume from.
    pub fn save(&self) -> Result<TrainState, StateError> {
        let mut st = TrainState::default();
        st.put("kind", "dvn")?;
        st.put("recipe", RECIPE)?;
        st.put("source", &self.source)?;
        st.put("config", &self.cfg)?;
        st.put("frames", self.frames)?;
        st.put("episode", self.episodes_done())?;
        st.put("next_episode", self.next_episode)?;
        st.put("next_eval", self.next_eval)?;
        st.put("replay_next", self.replay_next)?;
        st.put("rng", rng_text(&self.rng)?)?;
        st.put(
            "slots",
            self.slots
                .iter()
                .map(|s| (s.episode, s.game))
                .collect::<Vec<_>>(),
        )?;
        let states: Vec<State> = self.slots.iter().map(|s| s.state).collect();
        st.put_array("slot_states", Array::F64(states_to_f64(&states)));
        st.put_array(
            "replay.states",
            Array::F64(states_to_f64(&self.replay_states)),
        );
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

    /// The run saved in `st`: it continues exactly as the run that was saved would have.
    pub fn restore(st: &TrainState) -> Result<Self, TrainError> {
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
        let states = states_from_f64(st.f64s("slot_states", slots.len() * STATE_WIDTH)?)?;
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
        t.replay_states = states_from_f64(st.f64s("replay.states", games.len() * STATE_WIDTH)?)?;
        if t.replay_next >= cfg.replay {
            return Err(StateError("replay position out of range".into()).into());
        }
        t.nets.restore(st)?;
        t.log.restore(st)?;
        Ok(t)
    }

    /// The run's outcome: metrics, validations, final and best weights (in reward units).
    pub fn finish(self) -> TrainOutcome {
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

/// Moves the rackets of `s` to places drawn uniformly over the floor, in their order and apart
/// (unchanged if 16 draws all overlap).
fn resample_rackets(game: &Game, s: &mut State, rng: &mut Pcg64Mcg) {
    let (lo, hi) = game.racket_bounds();
    let m = game.n_rackets();
    let w = game.config().racket_width;
    let mut c = [0.0f64; pong_env::MAX_RACKETS];
    for _ in 0..16 {
        for v in c[..m].iter_mut() {
            *v = rng.random_range(lo..=hi);
        }
        c[..m].sort_by(f64::total_cmp);
        if c[..m].windows(2).all(|p| p[1] - p[0] >= w) {
            s.rackets[..m].copy_from_slice(&c[..m]);
            return;
        }
    }
}

/// Mean hits of the greedy policy of `net` (reward units, general `features`) over validation
/// episodes `0..episodes` of `source` (seeds `2^40 + j`).
pub fn validation_hits(
    source: &Source,
    net: &Mlp,
    features: Features,
    cfg: &GeneralConfig,
    episodes: u64,
) -> f64 {
    let total: u64 = (0..episodes)
        .into_par_iter()
        .map(|j| {
            let Ok(game) = capped_game(&source.validation_config(j), cfg.eval_hit_cap) else {
                return 0;
            };
            let v = ValueNet::with_features(net.clone(), &game, features, 1);
            let gamma = cfg.gamma_on(game.config());
            let mut agent = GreedyAgent::new(v, gamma, Ties::Random);
            play_episode(&game, &mut agent, EVAL_SEED_BASE + j).hits
        })
        .sum();
    total as f64 / episodes.max(1) as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tiny() -> GeneralConfig {
        GeneralConfig {
            frames: 3_000,
            envs: 4,
            batch: 32,
            hidden: vec![16],
            warmup: 200,
            eval_every: 1_000,
            eval_episodes: 2,
            eval_hit_cap: 3,
            ..GeneralConfig::default()
        }
    }

    fn run(source: Source, cfg: &GeneralConfig) -> TrainOutcome {
        let mut t = GeneralTrainer::new(source, cfg).unwrap();
        while !t.is_done() {
            t.train_until_episode();
        }
        t.finish()
    }

    #[test]
    fn same_seed_same_run_and_the_budget_is_exact() {
        let cfg = tiny();
        let a = run(Source::Env(EnvConfig::small()), &cfg);
        let b = run(Source::Env(EnvConfig::small()), &cfg);
        assert_eq!(a.last, b.last);
        assert_eq!(a.frames, 3_000);
        assert_eq!(a.grad_steps, (3_000 - 200) / 4);
        assert_eq!(a.evals.len(), 3);
        let strip = |o: &TrainOutcome| {
            o.metrics
                .iter()
                .map(|m| (m.episode, m.hits, m.steps))
                .collect::<Vec<_>>()
        };
        assert_eq!(strip(&a), strip(&b));
        assert!(!a.metrics.is_empty());
    }

    #[test]
    fn early_validations_are_extra_points_and_leave_the_run_unchanged() {
        let cfg = GeneralConfig {
            eval_early_every: 250,
            eval_early_until: 1_000,
            ..tiny()
        };
        assert_eq!(
            [0, 10, 250, 999, 1_000, 1_999].map(|f| cfg.next_validation(f)),
            [250, 250, 500, 1_000, 2_000, 2_000]
        );
        let plain = run(Source::Env(EnvConfig::small()), &tiny());
        let early = run(Source::Env(EnvConfig::small()), &cfg);
        // Validation plays its own seeds: the weights learnt do not move.
        assert_eq!(plain.last, early.last);
        let frames = |o: &TrainOutcome| o.evals.iter().map(|e| e.frames).collect::<Vec<_>>();
        assert_eq!(frames(&plain), [1_000, 2_000, 3_000]);
        assert_eq!(frames(&early), [252, 500, 752, 1_000, 2_000, 3_000]);
        for (every, until, field) in [(0, 1_000, "eval_early_every"), (250, 0, "eval_early_until")]
        {
            let half = GeneralConfig {
                eval_early_every: every,
                eval_early_until: until,
                ..tiny()
            };
            assert_eq!(half.validate().unwrap_err().field, field);
        }
    }

    #[test]
    fn a_family_run_builds_one_game_per_episode() {
        let mut cfg = tiny();
        cfg.frames = 1_500;
        let fam = EnvFamily::default();
        let mut t = GeneralTrainer::new(Source::Family(fam.clone()), &cfg).unwrap();
        while !t.is_done() {
            t.train_until_episode();
        }
        assert_eq!(t.games.len() as u64, t.next_episode);
        assert_eq!(
            t.features(),
            Features::General(Slots {
                balls: 3,
                rackets: 2
            })
        );
        for (j, g) in t.games.iter().enumerate() {
            assert!(fam.contains(g.game.config()), "{j}");
        }
    }

    #[test]
    fn redrawn_rackets_stay_on_the_floor_in_order_and_apart() {
        let game = Game::new(EnvConfig::double()).unwrap();
        let (lo, hi) = game.racket_bounds();
        let w = game.config().racket_width;
        let mut rng = Pcg64Mcg::seed_from_u64(7);
        let start = game.reset(1);
        let mut moved = 0;
        for _ in 0..200 {
            let mut s = start;
            resample_rackets(&game, &mut s, &mut rng);
            let c = &s.rackets[..2];
            assert!(c.iter().all(|&x| (lo..=hi).contains(&x)), "{c:?}");
            assert!(c[1] - c[0] >= w, "{c:?}");
            assert!(!game.rackets_collide(&s));
            assert_eq!(s.balls, start.balls, "balls untouched");
            moved += usize::from(s.rackets != start.rackets);
        }
        assert!(moved > 190, "{moved}");
    }

    /// A family's defaults turn on the three settings, a single game's leave them off (so the
    /// single-game experiments keep their nets); on, they change what a family run learns.
    #[test]
    fn the_family_settings_change_family_runs_only() {
        let fam = Source::Family(EnvFamily::default());
        let env = Source::Env(EnvConfig::small());
        assert_eq!(GeneralConfig::for_source(&env), GeneralConfig::default());
        let family = GeneralConfig::for_source(&fam);
        assert_eq!((family.target_eps, family.racket_resample), (0.1, 0.5));
        assert_eq!(family.inputs, Inputs::Plan);
        let on = GeneralConfig {
            inputs: Inputs::Plan,
            target_eps: family.target_eps,
            racket_resample: family.racket_resample,
            frames: 1_500,
            ..tiny()
        };
        let off = GeneralConfig {
            target_eps: 0.0,
            racket_resample: 0.0,
            ..on.clone()
        };
        assert_ne!(run(fam.clone(), &on).last, run(fam, &off).last);
    }

    #[test]
    fn resumes_bit_for_bit() {
        let cfg = tiny();
        let straight = run(Source::Env(EnvConfig::double()), &cfg);
        let mut t = GeneralTrainer::new(Source::Env(EnvConfig::double()), &cfg).unwrap();
        for _ in 0..3 {
            t.train_until_episode();
        }
        let bytes = t.save().unwrap().to_bytes().unwrap();
        drop(t);
        let mut t = GeneralTrainer::restore(&TrainState::from_bytes(&bytes).unwrap()).unwrap();
        while !t.is_done() {
            t.train_until_episode();
        }
        let resumed = t.finish();
        assert_eq!(resumed.last, straight.last);
        assert_eq!(resumed.best, straight.best);
        assert_eq!(resumed.evals, straight.evals);
        let strip = |o: &TrainOutcome| {
            o.metrics
                .iter()
                .map(|m| (m.episode, m.hits, m.steps, m.epsilon, m.mean_loss))
                .collect::<Vec<_>>()
        };
        assert_eq!(strip(&resumed), strip(&straight));
    }

    #[test]
    fn saved_nets_speak_reward_units() {
        let net = Mlp::new(
            crate::nn::MlpShape {
                input: 3,
                hidden: vec![4],
                output: 1,
                out: Output::Linear,
            },
            1,
        );
        let scaled = in_reward_units(&net);
        let x = [0.2, 0.5, 0.9];
        let (mut w1, mut w2) = (net.workspace(1), scaled.workspace(1));
        let (a, b) = (net.value(&x, &mut w1), scaled.value(&x, &mut w2));
        assert!(
            (b - a / REWARD_SCALE).abs() < 1e-4 * b.abs().max(1.0),
            "{a} {b}"
        );
    }

    #[test]
    fn bad_settings_name_their_field() {
        for (cfg, field) in [
            (
                GeneralConfig {
                    frames: 0,
                    ..GeneralConfig::default()
                },
                "frames",
            ),
            (
                GeneralConfig {
                    gamma_unit: 1.5,
                    ..GeneralConfig::default()
                },
                "gamma_unit",
            ),
            (
                GeneralConfig {
                    batch: 300_000,
                    ..GeneralConfig::default()
                },
                "batch",
            ),
            (
                GeneralConfig {
                    envs: 0,
                    ..GeneralConfig::default()
                },
                "envs",
            ),
        ] {
            assert_eq!(cfg.validate().unwrap_err().field, field);
        }
    }
}
