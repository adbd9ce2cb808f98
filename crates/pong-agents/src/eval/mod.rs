//! Evaluation: many episodes of one agent, in parallel over all cores.
//!
//! Episode *i* of a run with seed *S* uses seed `S + i` for the env and for the agent's own
//! randomness ([`crate::policy::agent_seed`]), and every episode starts from a freshly reset
//! agent, so the results are the same at any number of threads.

pub mod coordination;

use crate::policy::Agent;
use pong_env::{Game, Noise, State};
use rayon::prelude::*;
use std::time::Instant;

/// What one episode gave.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct EpisodeResult {
    /// The episode's seed, `S + i`.
    pub seed: u64,
    /// Hits (all balls together).
    pub hits: u64,
    /// Frames played.
    pub steps: u64,
    /// Sum of rewards.
    pub reward: f64,
    /// Ended by a miss or a collision.
    pub terminated: bool,
    /// Ended by `hit_cap` or `max_steps`.
    pub truncated: bool,
    /// Ended by `hit_cap`: the agent made every hit the episode allows.
    pub at_cap: bool,
    /// Frames the agent's search simulated.
    pub sim_frames: u64,
    /// States the agent's networks evaluated.
    pub net_evals: u64,
    /// The most frames one decision simulated.
    pub max_frames: u64,
    /// The most network evaluations one decision made.
    pub max_net_evals: u64,
    /// Work of the agent's decisions in frames (frames plus evaluations at their cost).
    pub work: u64,
    /// The most work of one decision.
    pub max_work: u64,
    /// Wall-clock seconds the episode took on its thread (acting and stepping).
    pub wall_s: f64,
}

/// A per-decision figure over an evaluation: its mean over all decisions and its largest.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct PerDecision {
    /// Mean over every decision of every episode.
    pub mean: f64,
    /// The largest of any decision.
    pub max: u64,
}

/// Summary of an evaluation (docs/algorithms.md §5 `eval --json`).
#[derive(Clone, Debug, PartialEq)]
pub struct EvalReport {
    /// Every episode, in seed order.
    pub episodes: Vec<EpisodeResult>,
    /// Mean hits per episode.
    pub mean_hits: f64,
    /// Standard deviation of hits per episode (population, ddof = 0).
    pub std_hits: f64,
    /// Mean frames per episode.
    pub mean_steps: f64,
    /// Decisions per second per core: all decisions over the summed episode wall times.
    pub decisions_per_s: f64,
    /// Simulated frames per decision (0 for agents that do not search).
    pub sim_frames_per_decision: f64,
    /// Frames simulated per decision: mean and most.
    pub frames_used: PerDecision,
    /// Network evaluations per decision (states, a batched call counting each): mean and most.
    pub net_evals: PerDecision,
    /// Work per decision in frames (frames plus every evaluation at its cost): what a frame
    /// budget is spent by.
    pub work: PerDecision,
    /// Fraction of the episodes ended by the hit cap.
    pub at_cap: f64,
}

impl EvalReport {
    /// Summarises episode results (in seed order).
    pub fn from_episodes(episodes: Vec<EpisodeResult>) -> Self {
        let n = episodes.len().max(1) as f64;
        let mean_hits = episodes.iter().map(|e| e.hits as f64).sum::<f64>() / n;
        let var = episodes
            .iter()
            .map(|e| (e.hits as f64 - mean_hits).powi(2))
            .sum::<f64>()
            / n;
        let decisions: u64 = episodes.iter().map(|e| e.steps).sum();
        let wall: f64 = episodes.iter().map(|e| e.wall_s).sum();
        let sim: u64 = episodes.iter().map(|e| e.sim_frames).sum();
        let evals: u64 = episodes.iter().map(|e| e.net_evals).sum();
        let work: u64 = episodes.iter().map(|e| e.work).sum();
        let per_decision = |total: u64, max: fn(&EpisodeResult) -> u64| PerDecision {
            mean: total as f64 / decisions.max(1) as f64,
            max: episodes.iter().map(max).max().unwrap_or(0),
        };
        EvalReport {
            mean_hits,
            std_hits: var.sqrt(),
            mean_steps: decisions as f64 / n,
            decisions_per_s: if wall > 0.0 {
                decisions as f64 / wall
            } else {
                0.0
            },
            sim_frames_per_decision: sim as f64 / decisions.max(1) as f64,
            frames_used: per_decision(sim, |e| e.max_frames),
            net_evals: per_decision(evals, |e| e.max_net_evals),
            work: per_decision(work, |e| e.max_work),
            at_cap: episodes.iter().filter(|e| e.at_cap).count() as f64 / n,
            episodes,
        }
    }

    /// Standard error of the mean hits.
    pub fn stderr_hits(&self) -> f64 {
        self.std_hits / (self.episodes.len().max(1) as f64).sqrt()
    }

    /// Hits of every episode, in episode order.
    pub fn hits(&self) -> Vec<f64> {
        self.episodes.iter().map(|e| e.hits as f64).collect()
    }
}

/// Plays one episode with seed `seed`.
pub fn play_episode(game: &Game, agent: &mut dyn Agent, seed: u64) -> EpisodeResult {
    play_episode_observed(game, agent, seed, &mut |_, _| {})
}

/// Plays one episode with seed `seed`, showing `observe` every frame's state before and after
/// it (the watcher's time counts in the episode's wall time).
pub fn play_episode_observed(
    game: &Game,
    agent: &mut dyn Agent,
    seed: u64,
    observe: &mut dyn FnMut(&State, &State),
) -> EpisodeResult {
    let start = Instant::now();
    let mut s = game.reset(seed);
    let noise = Noise::of_episode(seed);
    agent.reset(game, seed);
    agent.foresee(&noise);
    let mut reward = 0.0;
    let (mut max_frames, mut max_net_evals, mut max_work) = (0, 0, 0);
    loop {
        let before = agent.work();
        let a = agent.act(game, &s);
        let spent = agent.work() - before;
        max_frames = max_frames.max(spent.frames);
        max_net_evals = max_net_evals.max(spent.net_evals);
        max_work = max_work.max(spent.cost);
        let prev = s;
        let st = game.step_noisy(&mut s, a, &noise);
        observe(&prev, &s);
        reward += st.reward;
        if st.done() {
            return EpisodeResult {
                seed,
                hits: s.hits,
                steps: s.steps,
                reward,
                terminated: st.terminated,
                truncated: st.truncated,
                at_cap: !st.terminated && s.hits >= game.config().hit_cap,
                sim_frames: agent.work().frames,
                net_evals: agent.work().net_evals,
                max_frames,
                max_net_evals,
                work: agent.work().cost,
                max_work,
                wall_s: start.elapsed().as_secs_f64(),
            };
        }
    }
}

/// Plays episodes `seed, seed + 1, …, seed + episodes − 1` in parallel (rayon), one agent per
/// worker made by `make_agent`; `progress` is called once per finished episode.
pub fn evaluate<F>(
    game: &Game,
    make_agent: F,
    episodes: u64,
    seed: u64,
    progress: &(dyn Fn() + Sync),
) -> EvalReport
where
    F: Fn() -> Box<dyn Agent> + Sync,
{
    let results: Vec<EpisodeResult> = (0..episodes)
        .into_par_iter()
        .map_init(&make_agent, |agent, i| {
            let r = play_episode(game, agent.as_mut(), seed + i);
            progress();
            r
        })
        .collect();
    EvalReport::from_episodes(results)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::policy::{OracleAgent, RandomAgent};
    use pong_env::EnvConfig;

    fn run(cfg: EnvConfig, agent: fn() -> Box<dyn Agent>, n: u64, threads: usize) -> EvalReport {
        let game = Game::new(cfg).unwrap();
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| evaluate(&game, agent, n, 1000, &|| {}))
    }

    fn random() -> Box<dyn Agent> {
        Box::new(RandomAgent::default())
    }
    fn oracle() -> Box<dyn Agent> {
        Box::new(OracleAgent::default())
    }

    fn without_time(r: &EvalReport) -> Vec<EpisodeResult> {
        r.episodes
            .iter()
            .map(|e| EpisodeResult {
                wall_s: 0.0,
                ..e.clone()
            })
            .collect()
    }

    #[test]
    fn same_results_at_any_thread_count() {
        let one = run(EnvConfig::small(), random, 200, 1);
        let two = run(EnvConfig::small(), random, 200, 2);
        let four = run(EnvConfig::small(), random, 200, 4);
        assert_eq!(without_time(&one), without_time(&two));
        assert_eq!(without_time(&one), without_time(&four));
        assert_eq!(one.episodes[7].seed, 1007);
        // With wind the episodes are random beyond their start, and still do not depend on
        // the number of threads.
        let windy = EnvConfig::preset("small-windy").unwrap();
        let one = run(windy.clone(), oracle, 40, 1);
        let two = run(windy, oracle, 40, 2);
        assert_eq!(without_time(&one), without_time(&two));
        assert!(
            one.mean_hits < 15.0,
            "the fair oracle misses some windy balls"
        );
    }

    #[test]
    fn oracle_never_misses_on_the_presets() {
        for cfg in [EnvConfig::small(), EnvConfig::large(), EnvConfig::double()] {
            let r = run(cfg.clone(), oracle, 1000, 2);
            assert_eq!(r.mean_hits, 15.0, "{cfg:?}");
            assert!(r.episodes.iter().all(|e| e.truncated && !e.terminated));
        }
    }

    #[test]
    fn random_is_weak() {
        let r = run(EnvConfig::small(), random, 500, 2);
        assert!(r.mean_hits < 3.0, "random got {}", r.mean_hits);
        assert!(r.std_hits > 0.0);
    }
}
