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

mod config;
mod play;
mod source;
mod targets;
#[cfg(test)]
mod tests;
mod trainer;
mod validation;

pub use config::{GeneralConfig, Inputs, MAX_TARGET_SAMPLES, WINDY_TARGET_SAMPLES};
pub use source::{family_seed, Source};
pub(crate) use targets::{action_value, samples_on, Held};
pub use validation::validation_hits;

use super::nets::Nets;
use super::run_log::RunLog;
use super::EvalPoint;
use crate::nn::{Mlp, Pair, SplitWorkspace, Workspace};
use crate::value::Features;
use pong_env::{Game, Noise, State};
use rand_pcg::Pcg64Mcg;

/// The recipe's name in checkpoints and run configs.
pub const RECIPE: &str = "general";

/// Rewards are multiplied by this inside the trainer; the saved net's output by its inverse.
pub(crate) const REWARD_SCALE: f32 = 0.01;

/// Most env frames a run may ask for.
pub const MAX_FRAMES: u64 = 1 << 40;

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
    /// Its episode's wind to come (the env's, docs/game.md §1.8).
    noise: Noise,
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
