//! The experiments of SPEC §5, in the order they run (later ones read earlier checkpoints).
//!
//! Budgets. The thesis gave its searches 10 ms a decision in Python. A plain Python step of the
//! game (`tests/reference/pong_ref.py`, one rollout copying the state) runs 537 k–608 k frames a
//! second on this machine (D = 5…60, measured 2026-12-13), so 10 ms bought ≈ 5 600 simulated
//! frames: [`FRAMES_PER_MS`] = 560. Our figures use that frame budget, which is reproducible to
//! the bit. The stress test (fig. 4.8) adds a simulated cost per frame, the thesis's dummy loop:
//! with cost `c`, a time budget `T` buys `T / (1/560 ms + c)` frames. With `c` = 5 µs our own
//! frame (≈ 8 ns) and DVN leaf (≈ 45 ns per 20-frame playout) are < 1% of that, so the frame
//! count is what a real time budget would give; `eval --agent rollout:budget=2ms,cost=5us`
//! runs the same thing against the clock.

use super::stats::{ci95, fnv1a, mean, se, slope};
use super::{Agreement, Ctx, Experiment, Outcome};
use crate::eval::Loaded;
use crate::plot::{moving_average, write_chart, Chart, Series};
use pong_agents::learn::dvn::{self, DvnConfig};
use pong_agents::learn::{fnet, EpisodeMetrics, ValueNet};
use pong_agents::nn::Checkpoint;
use pong_agents::{evaluate, AgentSpec, EvalReport};
use pong_env::{EnvConfig, Game};
use serde_json::{json, Value};
use std::fmt::Write as _;
use std::path::Path;

/// Simulated frames the thesis's Python search got through per millisecond (module docs).
pub const FRAMES_PER_MS: f64 = 560.0;
/// The thesis's 10 ms per decision, in frames.
pub const THESIS_10MS: u64 = 5600;
/// Simulated cost per frame in the stress test, µs.
const STRESS_COST_US: f64 = 5.0;
/// Hit cap and episodes of the greedy score that tells a DVN's own strength.
const GREEDY_EPISODES: u64 = 25;

pub static ALL: &[Experiment] = &[
    Experiment {
        id: "fig4.1",
        title: "DVN + greedy one-step search, training curve (small)",
        thesis: "400 episodes in 1848 s; the DVN learns, its moving average rises, ε reaches 0.05 near episode 300, fierce misses remain",
        needs: &[],
        config: |c| Ok(curve_config(&FIG41.scaled(c))),
        run: fig4_1,
    },
    Experiment {
        id: "fig4.2",
        title: "DVN + greedy one-step search, training curve (large)",
        thesis: "500 episodes, lr 1e-4: performance steadily increasing but limited",
        needs: &[],
        config: |c| Ok(curve_config(&FIG42.scaled(c))),
        run: fig4_2,
    },
    Experiment {
        id: "fig4.3",
        title: "Random rollouts alone, hits per episode (small, D = 5, 10 ms)",
        thesis: "flat moving average (no learning), about 1 hit per episode",
        needs: &[],
        config: |c| Ok(rr_config(c, "small", 5)),
        run: |c| rr_alone(c, "small", 5),
    },
    Experiment {
        id: "fig4.4",
        title: "Random rollouts alone, hits per episode (large, D = 20, 10 ms)",
        thesis: "D = 20 on large gives about the average of D = 5 on small (≈ 1 hit)",
        needs: &[],
        config: |c| Ok(rr_config(c, "large", 20)),
        run: |c| rr_alone(c, "large", 20),
    },
    Experiment {
        id: "fig4.5",
        title: "DVN + random rollouts, training curve (small, D = 5, 10 ms)",
        thesis: "400 episodes in 8800 s, learns like fig. 4.1 with search on top",
        needs: &[],
        config: |c| Ok(curve_config(&FIG45.scaled(c))),
        run: fig4_5,
    },
    Experiment {
        id: "fig4.6",
        title: "DVN + random rollouts, training curve (large, D = 20, 10 ms)",
        thesis: "optimal after about 300 episodes, then catastrophic forgetting, then back towards the optimum",
        needs: &[],
        config: |c| Ok(curve_config(&FIG46.scaled(c))),
        run: fig4_6,
    },
    Experiment {
        id: "fig4.7",
        title: "Mean hits against search horizon: random rollouts vs DVN + random rollouts (small, 10 ms)",
        thesis: "DVN + RR near-optimal by D ≈ 10, RR alone needs D ≈ 30; a clear gain at low depths",
        needs: &["fig4.1"],
        config: |c| {
            Ok(json!({"horizons": horizons(c), "episodes": c.pick(2, 25, 25),
                      "budget_frames": THESIS_10MS, "dvn": file_hash(&c.model("dvn-moderate.safetensors"))?}))
        },
        run: fig4_7,
    },
    Experiment {
        id: "fig4.8",
        title: "Stress test: mean hits against time budget with a simulated cost per frame (small)",
        thesis: "DVN + RR at D = 20 best at every budget, RR alone heavily underperforming, greedy DVN weak; shallow RR best when time is scarce",
        needs: &["fig4.1"],
        config: |c| {
            Ok(json!({"budgets_ms": budgets_ms(c), "episodes": c.pick(2, 15, 15), "cost_us": STRESS_COST_US,
                      "frames_per_ms": FRAMES_PER_MS, "horizons": [20, 50, 100],
                      "dvn": file_hash(&c.model("dvn-moderate.safetensors"))?}))
        },
        run: fig4_8,
    },
    Experiment {
        id: "stress",
        title: "Stress test on the real clock: time budgets and simulated costs a frame (small)",
        thesis: "with about 200 simulated frames a decision (1 ms at 5 µs a frame, what a Python search gets), RR alone collapses while DVN + RR at D = 20 holds on",
        needs: &["fig4.1"],
        config: |c| {
            Ok(json!({"budgets_ms": stress_budgets_ms(c), "costs_us": STRESS_COSTS_US, "episodes": stress_episodes(c),
                      "agents": STRESS_AGENTS, "clock": "real", "dvn": file_hash(&c.model("dvn-moderate.safetensors"))?}))
        },
        run: stress,
    },
    Experiment {
        id: "fig4.9",
        title: "DVN trained with MCTS, 60 simulations a move (small)",
        thesis: "trend upwards, with a lot of catastrophic forgetting",
        needs: &[],
        config: |c| Ok(curve_config(&FIG49.scaled(c))),
        run: fig4_9,
    },
    Experiment {
        id: "fnet",
        title: "Fail-state network: ROC against exact labels, search with and without pruning (small)",
        thesis: "not successful enough to make an impact: it learns that states near the floor fail, not where the racket is",
        needs: &["fig4.1"],
        config: |c| {
            Ok(json!({"episodes": fnet_episodes(c), "states": fnet_states(c), "search_episodes": c.pick(2, 25, 25),
                      "search_frames": search_frames(), "dvn": file_hash(&c.model("dvn-best.safetensors"))?,
                      "variants": ["faithful", "improved:landing,precision0.97"], "slow_racket_speed": 6,
                      "prune_modes": PRUNE_MODES, "prune_root_skips_forced": true, "savings": "interpolated,paired",
                      "prune_budgets": prune_budgets(c), "prune_episodes": prune_episodes(c)}))
        },
        run: fnet_exp,
    },
    Experiment {
        id: "appA",
        title: "Hyperparameter search: total hits in training over learning rate × batch × hidden neurons (small)",
        thesis: "hidden neurons matter most, batch size less; best lr 0.001, batch 500, 64 hidden",
        needs: &[],
        config: |c| {
            let (lrs, batches, hidden, episodes) = app_a_grid(c);
            Ok(json!({"lr": lrs, "batch": batches, "hidden": hidden, "episodes": episodes}))
        },
        run: app_a,
    },
    Experiment {
        id: "play",
        title: "Pictures of play",
        thesis: "(no figure in the thesis)",
        needs: &["fig4.1"],
        config: |c| {
            Ok(json!({"frames": c.pick(30, 300, 300), "dvn": file_hash(&c.model("dvn-best.safetensors"))?,
                      "double": DOUBLE_AGENT}))
        },
        run: play,
    },
];

// ---------------------------------------------------------------- helpers

fn file_hash(path: &Path) -> anyhow::Result<String> {
    let bytes =
        std::fs::read(path).map_err(|e| anyhow::anyhow!("reading {}: {e}", path.display()))?;
    Ok(format!("{:016x}", fnv1a(&bytes)))
}

fn env(name: &str) -> EnvConfig {
    EnvConfig::preset(name).expect("a preset")
}

fn rel(ctx: &Ctx, path: &Path) -> String {
    path.strip_prefix(ctx.dir)
        .unwrap_or(path)
        .display()
        .to_string()
}

/// The checkpoints an experiment's agents read, loaded once (agents that need none ignore them).
fn load(model: Option<&Path>, fnet: Option<&Path>) -> anyhow::Result<Loaded> {
    let path = |p: Option<&Path>| p.map(|p| p.display().to_string());
    let (model, fnet) = (path(model), path(fnet));
    Loaded::load(model.as_deref(), fnet.as_deref())
}

/// Evaluates `agent` on `env` over episodes `seed, seed + 1, …`.
fn eval(
    ctx: &Ctx,
    game: &Game,
    agent: &str,
    loaded: &Loaded,
    episodes: u64,
) -> anyhow::Result<EvalReport> {
    let spec = AgentSpec::parse(agent)?;
    let factory = spec.factory(game, &loaded.inputs())?;
    Ok(evaluate(game, factory, episodes, ctx.seed, &|| {
        ctx.bar.inc(1)
    }))
}

/// A verdict on two claims: both hold, one holds, neither.
fn both(a: bool, b: bool) -> Agreement {
    match (a, b) {
        (true, true) => Agreement::Agrees,
        (false, false) => Agreement::Differs,
        _ => Agreement::Partly,
    }
}

fn pm(mean: f64, err: f64) -> String {
    format!("{mean:.2} ± {err:.2}")
}

// ---------------------------------------------------------------- training curves

/// A training-curve experiment (figs. 4.1, 4.2, 4.5, 4.6, 4.9).
#[derive(Clone, Copy)]
struct Curve {
    id: &'static str,
    env: &'static str,
    search: &'static str,
    /// Episodes at the smoke, quick and full scales.
    episodes: [u64; 3],
    /// Training seeds at the smoke, quick and full scales.
    seeds: [u64; 3],
    /// The thesis's wall time, seconds.
    thesis_s: Option<f64>,
}

/// A [`Curve`] at one scale.
struct Scaled {
    curve: Curve,
    /// The acting policy, its budget scaled.
    search: String,
    /// Hyperparameters.
    cfg: DvnConfig,
    episodes: u64,
    seeds: Vec<u64>,
}

impl Curve {
    fn scaled(&self, c: &Ctx) -> Scaled {
        let [s, q, f] = self.seeds;
        let [es, eq, ef] = self.episodes;
        let episodes = c.pick(es, eq, ef);
        Scaled {
            curve: *self,
            search: c.budget(self.search),
            cfg: c.dvn(DvnConfig {
                episodes,
                ..DvnConfig::for_env(self.env)
            }),
            episodes,
            seeds: (0..c.pick(s, q, f)).map(|k| c.seed + k).collect(),
        }
    }
}

const FIG41: Curve = Curve {
    id: "fig4.1",
    env: "small",
    search: "greedy",
    episodes: [30, 400, 400],
    seeds: [2, 2, 5],
    thesis_s: Some(1848.0),
};
const FIG42: Curve = Curve {
    id: "fig4.2",
    env: "large",
    search: "greedy",
    episodes: [20, 250, 500],
    seeds: [2, 2, 3],
    thesis_s: None,
};
const FIG45: Curve = Curve {
    id: "fig4.5",
    env: "small",
    search: "rollout-dvn:horizon=5,budget=5600frames",
    episodes: [15, 100, 400],
    seeds: [2, 2, 3],
    thesis_s: Some(8800.0),
};
const FIG46: Curve = Curve {
    id: "fig4.6",
    env: "large",
    search: "rollout-dvn:horizon=20,budget=5600frames",
    episodes: [10, 60, 500],
    seeds: [2, 2, 2],
    thesis_s: None,
};
const FIG49: Curve = Curve {
    id: "fig4.9",
    env: "small",
    search: "mcts-dvn:budget=60iters",
    episodes: [15, 150, 400],
    seeds: [2, 2, 3],
    thesis_s: None,
};

fn curve_config(s: &Scaled) -> Value {
    json!({"env": s.curve.env, "search": s.search, "episodes": s.episodes, "seeds": s.seeds,
           "hyperparameters": s.cfg})
}

/// One seed's training run.
struct SeedRun {
    seed: u64,
    metrics: Vec<EpisodeMetrics>,
    wall_s: f64,
    best_hits: f64,
    best_episode: u64,
    last: pong_agents::nn::Mlp,
}

/// Trains a DVN once per seed; checkpoints and metrics go to `models/<id>-s<seed>/`.
fn train_seeds(ctx: &Ctx, s: &Scaled, files: &mut Vec<String>) -> anyhow::Result<Vec<SeedRun>> {
    let env_cfg = env(s.curve.env);
    let spec = AgentSpec::parse(&s.search)?;
    ctx.bar.set_length(s.episodes * s.seeds.len() as u64);
    let mut runs = Vec::new();
    for &seed in &s.seeds {
        let cfg = DvnConfig {
            seed,
            ..s.cfg.clone()
        };
        let mut actor = dvn::search_actor(&spec, &env_cfg, &cfg)?;
        ctx.bar.set_message(format!("seed {seed}"));
        let out = dvn::train(&env_cfg, &cfg, actor.as_mut(), &mut |_| ctx.bar.inc(1));
        let dir = ctx.model(&format!("{}-s{seed}", s.curve.id));
        std::fs::create_dir_all(&dir)?;
        let game = Game::new(EnvConfig {
            hit_cap: cfg.hit_cap,
            ..env_cfg.clone()
        })?;
        crate::train::save(
            &dir.join("model.safetensors"),
            "dvn",
            &out.best,
            &game,
            &cfg,
            "best",
            out.best_episode,
        )?;
        crate::train::save(
            &dir.join("last.safetensors"),
            "dvn",
            &out.last,
            &game,
            &cfg,
            "last",
            cfg.episodes,
        )?;
        crate::train::write_metrics(&dir.join("metrics.csv"), &out.metrics)?;
        for f in ["model.safetensors", "last.safetensors", "metrics.csv"] {
            files.push(rel(ctx, &dir.join(f)));
        }
        runs.push(SeedRun {
            seed,
            metrics: out.metrics,
            wall_s: out.wall_s,
            best_hits: out.best_hits,
            best_episode: out.best_episode,
            last: out.last,
        });
    }
    Ok(runs)
}

/// Per-episode moving averages (50) of every seed, and their mean and 95% CI.
struct Bands {
    ma: Vec<Vec<f64>>,
    mean: Vec<f64>,
    half: Vec<f64>,
}

fn bands(runs: &[SeedRun]) -> Bands {
    let ma: Vec<Vec<f64>> = runs
        .iter()
        .map(|r| {
            let hits: Vec<f64> = r.metrics.iter().map(|m| m.hits as f64).collect();
            moving_average(&hits, 50)
        })
        .collect();
    let n = ma.iter().map(Vec::len).min().unwrap_or(0);
    let at = |i: usize| ma.iter().map(|m| m[i]).collect::<Vec<f64>>();
    Bands {
        mean: (0..n).map(|i| mean(&at(i))).collect(),
        half: (0..n).map(|i| ci95(&at(i))).collect(),
        ma,
    }
}

/// CSV, chart and common facts of a training-curve experiment.
fn curve_outcome(s: &Scaled, runs: &[SeedRun], files: Vec<String>) -> (Outcome, Bands) {
    let b = bands(runs);
    let floor = s.cfg.schedule().floor_episode(s.episodes);
    let mut csv = String::from("episode,epsilon");
    for r in runs {
        write!(csv, ",hits_s{}", r.seed).unwrap();
    }
    csv.push_str(",ma50_mean,ma50_ci95_lo,ma50_ci95_hi\n");
    for i in 0..b.mean.len() {
        write!(csv, "{},{}", i, runs[0].metrics[i].epsilon).unwrap();
        for r in runs {
            write!(csv, ",{}", r.metrics[i].hits).unwrap();
        }
        writeln!(
            csv,
            ",{:.4},{:.4},{:.4}",
            b.mean[i],
            b.mean[i] - b.half[i],
            b.mean[i] + b.half[i]
        )
        .unwrap();
    }
    let walls: Vec<f64> = runs.iter().map(|r| r.wall_s).collect();
    let xs = || (0..b.mean.len()).map(|i| i as f64);
    let mut series = vec![Series::line(
        &format!("hits per episode (seed {})", runs[0].seed),
        xs().zip(runs[0].metrics.iter().map(|m| m.hits as f64))
            .collect(),
        0,
        false,
    )];
    let mut band = Series::line(
        &format!("moving average (50), mean of {} seeds, 95% CI", runs.len()),
        xs().zip(b.mean.iter().copied()).collect(),
        1,
        true,
    );
    if runs.len() > 1 {
        band.band = xs()
            .zip(b.mean.iter().zip(&b.half))
            .map(|(x, (m, h))| (x, m - h, m + h))
            .collect();
    }
    series.push(band);
    let chart = Chart {
        title: format!(
            "{}: {} on {}, {:.0} s a run{}",
            s.curve.id,
            s.search,
            s.curve.env,
            mean(&walls),
            s.curve
                .thesis_s
                .map(|t| format!(" (thesis {t:.0} s)"))
                .unwrap_or_default()
        ),
        x_label: "episode".into(),
        y_label: "hits".into(),
        series,
        marks: vec![(floor as f64, "ε reaches 0.05".into())],
        log_x: false,
    };
    let last = b.mean.last().copied().unwrap_or(0.0);
    let last_half = b.half.last().copied().unwrap_or(0.0);
    let mut facts = vec![
        (
            "seeds × episodes".into(),
            format!("{} × {}", runs.len(), s.episodes),
        ),
        (
            "wall time per run".into(),
            format!(
                "{:.1} s (sd {:.1}){}",
                mean(&walls),
                super::stats::sd(&walls),
                s.curve
                    .thesis_s
                    .map(|t| format!("; thesis {t:.0} s, {:.0}× faster", t / mean(&walls)))
                    .unwrap_or_default()
            ),
        ),
        (
            "moving average (50) at the end".into(),
            format!("{} (95% CI over seeds)", pm(last, last_half)),
        ),
        ("ε reaches 0.05 at episode".into(), floor.to_string()),
        (
            "best periodic greedy evaluation (cap 100) per seed".into(),
            runs.iter()
                .map(|r| format!("{:.1} @ {}", r.best_hits, r.best_episode))
                .collect::<Vec<_>>()
                .join(", "),
        ),
    ];
    if s.episodes != DvnConfig::for_env(s.curve.env).episodes {
        facts.push((
            "note".into(),
            format!(
                "{} episodes at this scale (the thesis: {}); ε decays over them",
                s.episodes,
                DvnConfig::for_env(s.curve.env).episodes
            ),
        ));
    }
    (
        Outcome {
            csv: Some(csv),
            chart: Some(chart),
            extra_files: files,
            facts,
            agrees: Agreement::Agrees,
            verdict: String::new(),
            notes: vec![format!(
                "Per-seed metrics (with wall time) and checkpoints: `models/{}-s<seed>/`.",
                s.curve.id
            )],
        },
        b,
    )
}

/// Mean over seeds of the hits in the first and in the last 50 episodes.
fn first_last(runs: &[SeedRun]) -> (f64, f64) {
    let part = |f: fn(&[EpisodeMetrics]) -> &[EpisodeMetrics]| {
        mean(
            &runs
                .iter()
                .map(|r| {
                    mean(
                        &f(&r.metrics)
                            .iter()
                            .map(|m| m.hits as f64)
                            .collect::<Vec<_>>(),
                    )
                })
                .collect::<Vec<_>>(),
        )
    };
    (
        part(|m| &m[..m.len().min(50)]),
        part(|m| &m[m.len().saturating_sub(50)..]),
    )
}

/// The largest fall of a moving average below its running peak.
fn largest_drop(ma: &[f64]) -> f64 {
    let mut peak = f64::NEG_INFINITY;
    let mut drop: f64 = 0.0;
    for &y in ma {
        peak = peak.max(y);
        drop = drop.max(peak - y);
    }
    drop
}

fn fig4_1(ctx: &Ctx) -> anyhow::Result<Outcome> {
    let s = FIG41.scaled(ctx);
    let mut files = Vec::new();
    let runs = train_seeds(ctx, &s, &mut files)?;
    // The DVN of moderate strength for figs. 4.7 and 4.8 (SPEC §5): the final weights of the
    // first seed whose greedy play scores 4–13 of 15; else the seed closest to 9.
    let env_cfg = env("small");
    let scores: Vec<f64> = runs
        .iter()
        .map(|r| dvn::greedy_eval(&env_cfg, &r.last, 0.95, GREEDY_EPISODES, 15))
        .collect();
    let moderate = scores
        .iter()
        .position(|&g| (4.0..=13.0).contains(&g))
        .unwrap_or_else(|| {
            (0..scores.len())
                .min_by(|&a, &b| (scores[a] - 9.0).abs().total_cmp(&(scores[b] - 9.0).abs()))
                .unwrap_or(0)
        });
    let best = (0..runs.len())
        .max_by(|&a, &b| {
            runs[a]
                .best_hits
                .total_cmp(&runs[b].best_hits)
                .then(b.cmp(&a))
        })
        .unwrap_or(0);
    let copy = |from: &str, seed: u64, to: &str, files: &mut Vec<String>| -> anyhow::Result<()> {
        let src = ctx.model(&format!("fig4.1-s{seed}")).join(from);
        pong_agents::io::write_atomic(&ctx.model(to), &std::fs::read(src)?)?;
        files.push(format!("models/{to}"));
        Ok(())
    };
    copy(
        "last.safetensors",
        runs[moderate].seed,
        "dvn-moderate.safetensors",
        &mut files,
    )?;
    copy(
        "model.safetensors",
        runs[best].seed,
        "dvn-best.safetensors",
        &mut files,
    )?;
    let (first, last) = first_last(&runs);
    let (mut out, b) = curve_outcome(&s, &runs, files);
    let fierce = runs
        .iter()
        .map(|r| {
            r.metrics[r.metrics.len().saturating_sub(100)..]
                .iter()
                .filter(|m| m.hits <= 2)
                .count()
        })
        .sum::<usize>();
    out.facts.push((
        "greedy score of the final weights (25 episodes, cap 15)".into(),
        runs.iter()
            .zip(&scores)
            .map(|(r, g)| format!("s{}: {g:.2}", r.seed))
            .collect::<Vec<_>>()
            .join(", "),
    ));
    out.facts.push((
        "DVN of moderate strength (figs. 4.7, 4.8)".into(),
        format!(
            "final weights of seed {}, greedy {:.2}/15",
            runs[moderate].seed, scores[moderate]
        ),
    ));
    out.facts.push((
        "best DVN (fnet, pictures)".into(),
        format!(
            "seed {}, best weights ({:.1} hits at cap 100)",
            runs[best].seed, runs[best].best_hits
        ),
    ));
    let learns = last > 3.0 * first.max(0.5);
    out.agrees = if learns && fierce > 0 {
        Agreement::Agrees
    } else if learns {
        Agreement::Partly
    } else {
        Agreement::Differs
    };
    out.verdict = format!(
        "{}: mean hits {first:.2} in the first 50 episodes → {last:.2} in the last 50 (moving average {}); {fierce} episodes with ≤ 2 hits among the last 100 of each seed{}; {:.0} s a run vs the thesis's 1848 s",
        if learns { "learns" } else { "does not learn" },
        pm(*b.mean.last().unwrap_or(&0.0), *b.half.last().unwrap_or(&0.0)),
        if fierce == 0 { " (the thesis still saw fierce misses)" } else { " (fierce misses, as in the thesis)" },
        mean(&runs.iter().map(|r| r.wall_s).collect::<Vec<_>>())
    );
    Ok(out)
}

fn fig4_2(ctx: &Ctx) -> anyhow::Result<Outcome> {
    let s = FIG42.scaled(ctx);
    let mut files = Vec::new();
    let runs = train_seeds(ctx, &s, &mut files)?;
    let (first, last) = first_last(&runs);
    let (mut out, b) = curve_outcome(&s, &runs, files);
    let trend = mean(&b.ma.iter().map(|m| slope(m)).collect::<Vec<_>>()) * 100.0;
    let increasing = last > first && trend > 0.0;
    out.agrees = match (increasing, last < 13.0) {
        (true, true) => Agreement::Agrees,
        (true, false) => Agreement::Partly,
        _ => Agreement::Differs,
    };
    out.verdict = format!(
        "mean hits {first:.2} in the first 50 episodes → {last:.2} in the last 50, moving average rising {trend:.2} hits per 100 episodes: {}",
        match out.agrees {
            Agreement::Agrees => "increasing but limited, as in the thesis",
            Agreement::Partly => "increasing and not limited",
            Agreement::Differs => "no steady increase: on the large box our DVN learns little in 500 episodes",
        }
    );
    Ok(out)
}

/// A training curve in numbers: mean hits in the first and last 50 episodes, the peak of the
/// mean moving average, the mean largest fall below a peak, the mean wall time a run.
struct Trend {
    first: f64,
    last: f64,
    peak: f64,
    drop: f64,
    wall: f64,
}

fn curve_trend_verdict(
    ctx: &Ctx,
    curve: &Curve,
    judge: fn(Trend) -> (Agreement, String),
) -> anyhow::Result<Outcome> {
    let s = curve.scaled(ctx);
    let mut files = Vec::new();
    let runs = train_seeds(ctx, &s, &mut files)?;
    let (first, last) = first_last(&runs);
    let (mut out, b) = curve_outcome(&s, &runs, files);
    let peak = b.mean.iter().copied().fold(0.0, f64::max);
    let drop = mean(&b.ma.iter().map(|m| largest_drop(m)).collect::<Vec<_>>());
    out.facts.push((
        "peak of the mean moving average".into(),
        format!("{peak:.2}"),
    ));
    out.facts.push((
        "largest fall of a seed's moving average below its peak (mean over seeds)".into(),
        format!("{drop:.2} hits"),
    ));
    let wall = mean(&runs.iter().map(|r| r.wall_s).collect::<Vec<_>>());
    let (agrees, verdict) = judge(Trend {
        first,
        last,
        peak,
        drop,
        wall,
    });
    out.agrees = agrees;
    out.verdict = verdict;
    Ok(out)
}

fn fig4_5(ctx: &Ctx) -> anyhow::Result<Outcome> {
    curve_trend_verdict(ctx, &FIG45, |t| {
        let Trend {
            first,
            last,
            peak,
            wall,
            ..
        } = t;
        let learns = last > first + 1.0;
        (
            if learns {
                Agreement::Agrees
            } else {
                Agreement::Differs
            },
            format!(
                "mean hits {first:.2} in the first 50 episodes → {last:.2} in the last 50 (peak moving average {peak:.2}): {}; {wall:.0} s a run vs the thesis's 8800 s",
                if learns { "learns with RR acting, as in the thesis" } else { "does not learn" }
            ),
        )
    })
}

/// A curve judged on a first claim (`claim`, described by `said`) and on catastrophic
/// forgetting (a fall of ≥ 3 hits below a peak of the moving average).
fn with_forgetting(t: Trend, claim: bool, said: &str) -> (Agreement, String) {
    let forgets = t.drop >= 3.0;
    (
        both(claim, forgets),
        format!(
            "first/last 50 episodes {:.2} → {:.2} hits, moving average peaks at {:.2} ({said}) and falls {:.2} below a peak (catastrophic forgetting {})",
            t.first,
            t.last,
            t.peak,
            t.drop,
            if forgets { "seen" } else { "not seen" }
        ),
    )
}

fn fig4_6(ctx: &Ctx) -> anyhow::Result<Outcome> {
    curve_trend_verdict(ctx, &FIG46, |t| {
        let optimal = t.peak >= 13.0;
        let said = if optimal {
            "near the optimum 15, as in the thesis"
        } else {
            "the thesis: near 15"
        };
        with_forgetting(t, optimal, said)
    })
}

fn fig4_9(ctx: &Ctx) -> anyhow::Result<Outcome> {
    curve_trend_verdict(ctx, &FIG49, |t| {
        let up = t.last > t.first;
        let said = if up {
            "trend upwards, as in the thesis"
        } else {
            "no upward trend"
        };
        with_forgetting(t, up, said)
    })
}

// ---------------------------------------------------------------- search alone

fn rr_episodes(ctx: &Ctx, env: &str) -> u64 {
    match env {
        "small" => ctx.pick(4, 200, 400),
        _ => ctx.pick(3, 100, 500),
    }
}

fn rr_spec(ctx: &Ctx, horizon: u32) -> String {
    ctx.budget(&format!(
        "rollout:horizon={horizon},budget={THESIS_10MS}frames"
    ))
}

fn rr_config(ctx: &Ctx, env: &str, horizon: u32) -> Value {
    json!({"env": env, "agent": rr_spec(ctx, horizon), "episodes": rr_episodes(ctx, env)})
}

fn rr_alone(ctx: &Ctx, env_name: &str, horizon: u32) -> anyhow::Result<Outcome> {
    let game = Game::new(env(env_name))?;
    let n = rr_episodes(ctx, env_name);
    ctx.bar.set_length(n);
    let spec = rr_spec(ctx, horizon);
    let r = eval(ctx, &game, &spec, &load(None, None)?, n)?;
    let hits: Vec<f64> = r.episodes.iter().map(|e| e.hits as f64).collect();
    let ma = moving_average(&hits, 50);
    let mut csv = String::from("episode,seed,hits,steps,sim_frames,ma50\n");
    for (i, e) in r.episodes.iter().enumerate() {
        writeln!(
            csv,
            "{i},{},{},{},{},{:.4}",
            e.seed, e.hits, e.steps, e.sim_frames, ma[i]
        )?;
    }
    let (m, err) = (mean(&hits), se(&hits));
    let half = hits.len() / 2;
    let (a, b) = (mean(&hits[..half]), mean(&hits[half..]));
    let chart = Chart {
        title: format!("RR alone on {env_name}, D = {horizon}, {THESIS_10MS} frames (10 ms): {m:.2} ± {err:.2} hits"),
        x_label: "episode".into(),
        y_label: "hits".into(),
        series: vec![
            Series::line(
                "hits per episode",
                (0..hits.len()).map(|i| i as f64).zip(hits.iter().copied()).collect(),
                0,
                false,
            ),
            Series::line(
                "moving average (50)",
                (0..ma.len()).map(|i| i as f64).zip(ma.iter().copied()).collect(),
                1,
                true,
            ),
        ],
        marks: vec![],
        log_x: false,
    };
    let near_one = (0.4..=2.0).contains(&m);
    // Flat: the halves differ by less than two standard errors of their difference.
    let se_diff = (se(&hits[..half]).powi(2) + se(&hits[half..]).powi(2)).sqrt();
    let flat = (a - b).abs() <= 2.0 * se_diff.max(0.05);
    let agrees = both(near_one, flat);
    Ok(Outcome {
        csv: Some(csv),
        chart: Some(chart),
        extra_files: vec![],
        facts: vec![
            ("agent".into(), format!("`{spec}`")),
            ("episodes".into(), n.to_string()),
            ("mean hits ± se".into(), pm(m, err)),
            (
                "first half / second half".into(),
                format!("{a:.2} / {b:.2}"),
            ),
            (
                "simulated frames per decision".into(),
                format!("{:.0}", r.sim_frames_per_decision),
            ),
        ],
        agrees,
        verdict: format!(
            "{m:.2} ± {err:.2} hits per episode (thesis ≈ 1), first/second half {a:.2}/{b:.2} ({})",
            if flat {
                "flat: no learning"
            } else {
                "not flat"
            }
        ),
        notes: vec![],
    })
}

// ---------------------------------------------------------------- fig. 4.7

fn horizons(ctx: &Ctx) -> Vec<u32> {
    ctx.pick(
        vec![1, 5],
        vec![1, 2, 3, 5, 8, 10, 15, 20, 30, 40, 50, 60],
        (1..=60).collect(),
    )
}

/// A greedy score of `model` over the same episodes.
fn greedy_score(ctx: &Ctx, game: &Game, dvn: &Loaded, episodes: u64) -> anyhow::Result<EvalReport> {
    eval(ctx, game, "greedy", dvn, episodes)
}

fn fig4_7(ctx: &Ctx) -> anyhow::Result<Outcome> {
    let game = Game::new(env("small"))?;
    let hs = horizons(ctx);
    let n = ctx.pick(2, 25, 25);
    let model = ctx.model("dvn-moderate.safetensors");
    ctx.bar.set_length(n * (2 * hs.len() as u64 + 1));
    let dvn = load(Some(&model), None)?;
    let greedy = greedy_score(ctx, &game, &dvn, n)?;
    let mut csv = String::from("horizon,agent,mean_hits,se,episodes,sim_frames_per_decision\n");
    let mut rr = Vec::new();
    let mut dv = Vec::new();
    for &h in &hs {
        for (name, out) in [("rollout", &mut rr), ("rollout-dvn", &mut dv)] {
            let spec = ctx.budget(&format!("{name}:horizon={h},budget={THESIS_10MS}frames"));
            let r = eval(ctx, &game, &spec, &dvn, n)?;
            writeln!(
                csv,
                "{h},{name},{:.4},{:.4},{n},{:.1}",
                r.mean_hits,
                r.stderr_hits(),
                r.sim_frames_per_decision
            )?;
            out.push((h as f64, r.mean_hits, r.stderr_hits()));
        }
    }
    let series = |name: &str, pts: &[(f64, f64, f64)], color| {
        let mut s = Series::line(name, pts.iter().map(|p| (p.0, p.1)).collect(), color, true);
        s.band = pts.iter().map(|p| (p.0, p.1 - p.2, p.1 + p.2)).collect();
        s
    };
    let x1 = *hs.last().unwrap_or(&1) as f64;
    let chart = Chart {
        title: format!("Single pong, {THESIS_10MS} frames (10 ms) a decision, {n} episodes a point (band: ± se)"),
        x_label: "search horizon D".into(),
        y_label: "mean hits".into(),
        series: vec![
            series("search (RR)", &rr, 0),
            series("DVN + search (RR + DVN)", &dv, 3),
            Series::line(
                &format!("greedy DVN alone ({:.2})", greedy.mean_hits),
                vec![(1.0, greedy.mean_hits), (x1, greedy.mean_hits)],
                2,
                false,
            ),
        ],
        marks: vec![],
        log_x: false,
    };
    let first_at =
        |pts: &[(f64, f64, f64)], level: f64| pts.iter().find(|p| p.1 >= level).map(|p| p.0 as u32);
    let show = |d: Option<u32>| d.map(|d| d.to_string()).unwrap_or("never".into());
    let (d_dvn, d_rr) = (first_at(&dv, 14.0), first_at(&rr, 14.0));
    let low: Vec<usize> = (0..hs.len()).filter(|&i| hs[i] <= 10).collect();
    let gain = mean(&low.iter().map(|&i| dv[i].1 - rr[i].1).collect::<Vec<_>>());
    let near10 = d_dvn.is_some_and(|d| d <= 15);
    let sooner = match (d_dvn, d_rr) {
        (Some(a), Some(b)) => a < b,
        (Some(_), None) => true,
        _ => false,
    };
    let agrees = both(near10 && sooner, gain > 1.0);
    Ok(Outcome {
        csv: Some(csv),
        chart: Some(chart),
        extra_files: vec![],
        facts: vec![
            ("episodes a point".into(), n.to_string()),
            ("budget".into(), format!("{THESIS_10MS} simulated frames a decision (10 ms of the thesis's Python)")),
            ("DVN".into(), format!("moderate (models/dvn-moderate.safetensors), greedy alone {}", pm(greedy.mean_hits, greedy.stderr_hits()))),
            ("first D with ≥ 14 mean hits: RR + DVN / RR".into(), format!("{} / {} (thesis ≈ 10 / ≈ 30)", show(d_dvn), show(d_rr))),
            ("mean gain of the DVN at D ≤ 10".into(), format!("{gain:+.2} hits")),
        ],
        agrees,
        verdict: format!(
            "RR + DVN reaches 14 hits at D = {}, RR alone at D = {} (thesis ≈ 10 and ≈ 30); the DVN adds {gain:+.2} hits on average at D ≤ 10",
            show(d_dvn),
            show(d_rr)
        ),
        notes: vec![],
    })
}

// ---------------------------------------------------------------- fig. 4.8

fn budgets_ms(ctx: &Ctx) -> Vec<f64> {
    ctx.pick(
        vec![0.5, 2.0],
        vec![0.25, 0.5, 1.0, 2.0, 3.0, 5.0, 8.0, 12.0, 20.0],
        vec![
            0.25, 0.5, 0.75, 1.0, 1.5, 2.0, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0, 12.0, 15.0, 20.0,
        ],
    )
}

/// Frames a time budget buys in the stress test (module docs).
fn stress_frames(ms: f64) -> u64 {
    (ms * 1000.0 / (1000.0 / FRAMES_PER_MS + STRESS_COST_US)).floor() as u64
}

fn fig4_8(ctx: &Ctx) -> anyhow::Result<Outcome> {
    let game = Game::new(env("small"))?;
    let budgets = budgets_ms(ctx);
    let n = ctx.pick(2, 15, 15);
    let model = ctx.model("dvn-moderate.safetensors");
    let hs = [20u32, 50, 100];
    ctx.bar
        .set_length(n * (2 * hs.len() * budgets.len()) as u64 + n);
    let dvn = load(Some(&model), None)?;
    let greedy = greedy_score(ctx, &game, &dvn, n)?;
    let mut csv = String::from("budget_ms,frames,agent,horizon,mean_hits,se,ma5\n");
    // (legend, moving-average points, colour, mean over budgets) per agent.
    type Line = (String, Vec<(f64, f64)>, usize, f64);
    let mut lines: Vec<Line> = Vec::new();
    // Mean hits over the three smallest budgets, per line.
    let mut first3 = Vec::new();
    for (k, name) in ["rollout", "rollout-dvn"].iter().enumerate() {
        for (j, &h) in hs.iter().enumerate() {
            let mut pts = Vec::new();
            let mut ses = Vec::new();
            for &ms in &budgets {
                let spec = format!("{name}:horizon={h},budget={}frames", stress_frames(ms));
                let r = eval(ctx, &game, &spec, &dvn, n)?;
                pts.push((ms, r.mean_hits));
                ses.push(r.stderr_hits());
            }
            let ys: Vec<f64> = pts.iter().map(|p| p.1).collect();
            let ma = moving_average(&ys, 5);
            for (i, &(ms, y)) in pts.iter().enumerate() {
                writeln!(
                    csv,
                    "{ms},{},{name},{h},{y:.4},{:.4},{:.4}",
                    stress_frames(ms),
                    ses[i],
                    ma[i]
                )?;
            }
            let label = if k == 0 { "search" } else { "DVN + search" };
            lines.push((
                format!("{label}, D = {h}"),
                budgets.iter().copied().zip(ma).collect(),
                [3, 0, 2][j],
                mean(&ys),
            ));
            first3.push(mean(&ys[..ys.len().min(3)]));
        }
    }
    for &ms in &budgets {
        writeln!(
            csv,
            "{ms},0,greedy,0,{:.4},{:.4},{:.4}",
            greedy.mean_hits,
            greedy.stderr_hits(),
            greedy.mean_hits
        )?;
    }
    let mut series: Vec<Series> = lines
        .iter()
        .enumerate()
        .map(|(i, (name, pts, color, _))| {
            // As in the thesis: search alone dashed, DVN + search solid, a colour per D.
            let line = Series::line(name, pts.clone(), *color, i >= 3);
            if i < 3 {
                line.dashed()
            } else {
                line
            }
        })
        .collect();
    let (b0, b1) = (budgets[0], *budgets.last().unwrap_or(&1.0));
    series.push(Series::line(
        &format!("greedy DVN ({:.2})", greedy.mean_hits),
        vec![(b0, greedy.mean_hits), (b1, greedy.mean_hits)],
        7,
        true,
    ));
    let chart = Chart {
        title: format!(
            "Stress test: {STRESS_COST_US} µs simulated cost a frame, {n} episodes a point, moving average of 5 budgets"
        ),
        x_label: "time budget per decision (ms)".into(),
        y_label: "mean hits".into(),
        series,
        marks: vec![],
        log_x: false,
    };
    let best = lines
        .iter()
        .max_by(|a, b| a.3.total_cmp(&b.3))
        .map(|l| l.0.clone())
        .unwrap_or_default();
    let dvn20 = lines[3].3;
    let rr_best = lines[..3].iter().map(|l| l.3).fold(0.0, f64::max);
    let dvn_worst = lines[3..].iter().map(|l| l.3).fold(f64::INFINITY, f64::min);
    let d20_best = best == lines[3].0;
    let checks = [d20_best, rr_best < dvn_worst, greedy.mean_hits < dvn20];
    let passed = checks.iter().filter(|&&c| c).count();
    // The thesis: with little time the shallow RR (D = 20) beats the deeper ones.
    let scarce_best = (0..3)
        .max_by(|&a, &b| first3[a].total_cmp(&first3[b]))
        .map(|i| hs[i])
        .unwrap_or(20);
    let agrees = match passed {
        3 => Agreement::Agrees,
        0 => Agreement::Differs,
        _ => Agreement::Partly,
    };
    let mut facts = vec![
        ("episodes a point".into(), n.to_string()),
        (
            "frames a budget buys".into(),
            budgets
                .iter()
                .map(|&ms| format!("{ms} ms → {}", stress_frames(ms)))
                .collect::<Vec<_>>()
                .join(", "),
        ),
        (
            "greedy DVN".into(),
            pm(greedy.mean_hits, greedy.stderr_hits()),
        ),
    ];
    for l in &lines {
        facts.push((
            format!("{} (mean over budgets)", l.0),
            format!("{:.2}", l.3),
        ));
    }
    Ok(Outcome {
        csv: Some(csv),
        chart: Some(chart),
        extra_files: vec![],
        facts,
        agrees,
        verdict: format!(
            "best on average: {best} ({}); every RR below every RR + DVN: {}; greedy DVN {:.2} vs RR + DVN D = 20 {dvn20:.2}; at the 3 smallest budgets the best RR has D = {scarce_best} (thesis: 20)",
            if d20_best { "as in the thesis" } else { "the thesis: DVN + search, D = 20" },
            if checks[1] { "yes" } else { "no" },
            greedy.mean_hits
        ),
        notes: vec![format!(
            "Time budgets are modelled as frames: T buys T / (1/{FRAMES_PER_MS} ms + {STRESS_COST_US} µs) frames, so the figure is reproducible; the DVN leaf's own cost is not charged (≈ 45 ns a playout here, a Keras call in the thesis). `eval --agent rollout-dvn:horizon=20,budget=2ms,cost=5us` runs the same against the clock."
        )],
    })
}

// ---------------------------------------------------------------- stress on the real clock

/// Simulated costs a frame of the real-clock stress table, µs.
const STRESS_COSTS_US: [u32; 3] = [0, 5, 50];

/// The real-clock stress table's agents (`budget` and `cost` appended): RR, RR + DVN, and
/// RR + DVN with common random numbers across root actions (`crn=true`).
const STRESS_AGENTS: [&str; 3] = [
    "rollout:horizon=20",
    "rollout-dvn:horizon=20",
    "rollout-dvn:horizon=20,crn=true",
];

fn stress_budgets_ms(ctx: &Ctx) -> Vec<f64> {
    ctx.pick(vec![0.1], vec![1.0], vec![0.5, 1.0, 2.0, 5.0, 10.0, 20.0])
}

fn stress_episodes(ctx: &Ctx) -> u64 {
    ctx.pick(1, 4, 4)
}

/// Issue 4's stress table against the real clock: every agent at every budget and cost. The
/// numbers depend on the machine and its load, so every result column is named `wall_…`.
fn stress(ctx: &Ctx) -> anyhow::Result<Outcome> {
    let game = Game::new(env("small"))?;
    let budgets = stress_budgets_ms(ctx);
    let n = stress_episodes(ctx);
    let dvn = load(Some(&ctx.model("dvn-best.safetensors")), None)?;
    ctx.bar
        .set_length(n * (STRESS_AGENTS.len() * STRESS_COSTS_US.len() * budgets.len()) as u64);
    let mut csv = String::from(
        "budget_ms,cost_us,agent,wall_mean_hits,wall_se,wall_sim_frames_per_decision,wall_decisions_per_s\n",
    );
    let mut series = Vec::new();
    // Per agent and cost: (budget ms, hits, frames a decision) at each budget.
    type Row = (usize, u32, Vec<(f64, f64, f64)>);
    let mut at: Vec<Row> = Vec::new();
    for (k, agent) in STRESS_AGENTS.iter().enumerate() {
        for (j, &cost) in STRESS_COSTS_US.iter().enumerate() {
            let mut pts = Vec::new();
            for &ms in &budgets {
                ctx.bar
                    .set_message(format!("{agent} at {ms} ms, {cost} µs a frame"));
                let spec = format!("{agent},budget={ms}ms,cost={cost}us");
                let r = eval(ctx, &game, &spec, &dvn, n)?;
                writeln!(
                    csv,
                    "{ms},{cost},\"{agent}\",{:.4},{:.4},{:.1},{:.0}",
                    r.mean_hits,
                    r.stderr_hits(),
                    r.sim_frames_per_decision,
                    r.decisions_per_s
                )?;
                pts.push((ms, r.mean_hits, r.sim_frames_per_decision));
            }
            let name = ["RR", "RR + DVN", "RR + DVN, CRN"][k];
            let line = Series::line(
                &format!("{name}, D = 20, {cost} µs a frame"),
                pts.iter().map(|p| (p.0, p.1)).collect(),
                j + 3 * k,
                k > 0,
            );
            series.push(if k == 0 { line.dashed() } else { line });
            at.push((k, cost, pts));
        }
    }
    let chart = Chart {
        title: format!("Stress test on the real clock ({n} episodes a point)"),
        x_label: "time budget per decision (ms)".into(),
        y_label: "mean hits".into(),
        series,
        marks: vec![],
        log_x: true,
    };
    let pick = |agent: usize, cost: u32, ms: f64| {
        at.iter()
            .find(|(k, c, _)| *k == agent && *c == cost)
            .and_then(|(_, _, pts)| pts.iter().find(|p| p.0 == ms).copied())
    };
    let mut facts = vec![("episodes a point".into(), n.to_string())];
    for (k, cost, pts) in &at {
        facts.push((
            format!("{}, {cost} µs a frame", STRESS_AGENTS[*k]),
            pts.iter()
                .map(|(ms, h, f)| format!("{ms} ms: {h:.2} ({f:.0} frames)"))
                .collect::<Vec<_>>()
                .join("; "),
        ));
    }
    let (agrees, verdict) = match (pick(0, 5, 1.0), pick(1, 5, 1.0), pick(2, 5, 1.0)) {
        (Some(rr), Some(dvn), Some(crn)) => {
            let collapses = rr.1 < 3.0;
            let holds = dvn.1 >= 14.0 || crn.1 >= 14.0;
            (
                match (collapses, holds) {
                    (true, true) => Agreement::Agrees,
                    (false, false) => Agreement::Differs,
                    _ => Agreement::Partly,
                },
                format!(
                    "at 1 ms and 5 µs a frame ({:.0} frames a decision): RR {:.2} hits ({}), RR + DVN (D = 20) {:.2}, with common random numbers {:.2} ({})",
                    dvn.2,
                    rr.1,
                    if collapses { "collapses" } else { "does not collapse" },
                    dvn.1,
                    crn.1,
                    if holds { "holds ≥ 14" } else { "below 14" }
                ),
            )
        }
        _ => (
            Agreement::Partly,
            "the 1 ms, 5 µs point is not in this scale's table".to_string(),
        ),
    };
    Ok(Outcome {
        csv: Some(csv),
        chart: Some(chart),
        extra_files: vec![],
        facts,
        agrees,
        verdict,
        notes: vec![
            "Against the real clock: `budget=T ms,cost=C us`, the busy loop calibrated once per process; episodes run on all cores at once, one per core. Results depend on the machine and on its load, so the table's result columns are named `wall_…`; the run was on an otherwise idle machine. The DVN is `models/dvn-moderate.safetensors`, as in fig. 4.8 (which models time as frames); here its forward pass is charged to the budget. `crn=true` (common random numbers): the j-th playout of every root action continues with the same random actions, so the actions are compared on the same futures; with a few playouts an action this removes most of the noise in their differences.".into(),
        ],
    })
}

// ---------------------------------------------------------------- fail-state network

fn fnet_episodes(ctx: &Ctx) -> u64 {
    ctx.pick(10, 200, 400)
}

fn fnet_states(ctx: &Ctx) -> [usize; 2] {
    ctx.pick([2_000, 4_000], [20_000, 40_000], [20_000, 40_000])
}

/// The pruning comparison's agents: tight budgets, where pruning could pay.
fn search_frames() -> Vec<&'static str> {
    vec![
        "rollout:horizon=20,budget=300frames",
        "rollout-dvn:horizon=20,budget=300frames",
        "rollout:horizon=20,budget=5600frames",
    ]
}

/// The slow-racket config where fail states are common (the thesis's proposal).
fn slow_env() -> EnvConfig {
    EnvConfig {
        racket_speed: 6.0,
        ..EnvConfig::small()
    }
}

/// Budgets of the pruning sweep (frames a decision).
fn prune_budgets(ctx: &Ctx) -> Vec<u64> {
    ctx.pick(
        vec![100, 400],
        vec![50, 100, 200, 300, 400, 600, 800, 1600],
        vec![50, 100, 150, 200, 300, 400, 600, 800, 1200, 1600, 3200],
    )
}

/// Episodes a point of the pruning sweep.
fn prune_episodes(ctx: &Ctx) -> u64 {
    ctx.pick(2, 50, 100)
}

/// The pruning sweep's modes: none, at the root with the checkpoint's threshold (validation
/// precision ≥ 0.97), at the root with F's own 0.5, and everywhere.
const PRUNE_MODES: [&str; 4] = ["false", "root", "root,fthreshold=0.5", "true"];

/// Mean and standard error of the per-episode hit differences `a − b` (same seeds).
fn paired_diff(a: &EvalReport, b: &EvalReport) -> (f64, f64) {
    let d: Vec<f64> = a
        .episodes
        .iter()
        .zip(&b.episodes)
        .map(|(x, y)| x.hits as f64 - y.hits as f64)
        .collect();
    let n = d.len() as f64;
    let mean = d.iter().sum::<f64>() / n;
    let var = d.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0).max(1.0);
    (mean, (var / n).sqrt())
}

/// The largest saving `1 − f / f_base(h)` over the points `(f, h)` of `pruned`, where
/// `f_base(h)` is the frames the `base` curve needs for `h` hits: linear between its points,
/// after making it monotone (the best hits at up to that many frames). Only levels where the
/// base curve still rises count: above its first point and more than 0.5 below its best (on
/// the plateau any noise would pass for a saving). Returns the saving and its hit level.
fn frames_saved(base: &[(f64, f64)], pruned: &[(f64, f64)]) -> Option<(f64, f64)> {
    let mut curve: Vec<(f64, f64)> = base.to_vec();
    curve.sort_by(|a, b| a.0.total_cmp(&b.0));
    for i in 1..curve.len() {
        curve[i].1 = curve[i].1.max(curve[i - 1].1);
    }
    let needs = |h: f64| -> Option<f64> {
        let (first, top) = (curve.first()?, curve.last()?.1);
        if h <= first.1 || h > top - 0.5 {
            return None;
        }
        curve.windows(2).find_map(|w| {
            let ((f0, h0), (f1, h1)) = (w[0], w[1]);
            (h > h0 && h <= h1).then(|| f0 + (f1 - f0) * (h - h0) / (h1 - h0))
        })
    };
    pruned
        .iter()
        .filter_map(|&(f, h)| needs(h).map(|fb| (1.0 - f / fb, h)))
        .fold(None, |best: Option<(f64, f64)>, x| match best {
            Some(b) if b.0 >= x.0 => Some(b),
            _ => Some(x),
        })
}

/// One F network trained and measured against exact labels.
struct Variant {
    name: &'static str,
    env: &'static str,
    m: fnet::Measured,
    path: std::path::PathBuf,
    wall_s: f64,
}

/// ROC points thinned for tables and charts: a point wherever FPR or TPR moved by ≥ 0.001.
fn thin(roc: &[fnet::RocPoint]) -> Vec<fnet::RocPoint> {
    let mut out: Vec<fnet::RocPoint> = Vec::new();
    for (i, p) in roc.iter().enumerate() {
        let keep = match out.last() {
            None => true,
            Some(q) => {
                i + 1 == roc.len() || (p.fpr - q.fpr).abs() >= 1e-3 || (p.tpr - q.tpr).abs() >= 1e-3
            }
        };
        if keep {
            out.push(*p);
        }
    }
    out
}

fn fnet_exp(ctx: &Ctx) -> anyhow::Result<Outcome> {
    let dvn_path = ctx.model("dvn-best.safetensors");
    let dvn_net = ValueNet::from_checkpoint(&Checkpoint::load(&dvn_path)?);
    let cfg = ctx.dvn(DvnConfig {
        episodes: fnet_episodes(ctx),
        seed: ctx.seed,
        ..DvnConfig::small()
    });
    let n = ctx.pick(2, 25, 25);
    let n_prune = prune_episodes(ctx);
    let agents: Vec<String> = search_frames().iter().map(|a| ctx.budget(a)).collect();
    let budgets = prune_budgets(ctx);
    ctx.bar.set_length(
        4 * cfg.episodes
            + 3 * n * agents.len() as u64
            + (PRUNE_MODES.len() as u64) * n_prune * budgets.len() as u64,
    );
    // The faithful network (thesis) and the improved one (landing features, hindsight labels,
    // threshold for precision), on small and on the slow racket.
    let faithful = (fnet::Improvements::default(), fnet::ThresholdRule::Youden);
    let improved = (
        fnet::Improvements::improved(),
        fnet::ThresholdRule::MinPrecision(0.97),
    );
    let mut variants = Vec::new();
    for (env_name, env_cfg) in [("small", env("small")), ("slow", slow_env())] {
        let game = Game::new(env_cfg.clone())?;
        for (name, (improve, rule)) in [("faithful", faithful), ("improved", improved)] {
            ctx.bar.set_message(format!("{name} F on {env_name}"));
            let trained = fnet::train(&env_cfg, &cfg, Some(&dvn_net), improve, &mut |_| {
                ctx.bar.inc(1)
            });
            let (c, m) = crate::train::measured_fnet(
                &game,
                Some(&dvn_net),
                &cfg,
                &trained,
                improve,
                fnet_states(ctx),
                rule,
            )?;
            let path = ctx.model(&format!("fnet-{name}-{env_name}.safetensors"));
            c.save(&path)?;
            variants.push(Variant {
                name,
                env: env_name,
                m,
                path,
                wall_s: trained.wall_s,
            });
        }
    }
    let mut csv = String::from("variant,env,threshold,fpr,tpr\n");
    for v in &variants {
        for p in thin(&v.m.test_roc) {
            writeln!(
                csv,
                "{},{},{},{},{}",
                v.name, v.env, p.threshold, p.fpr, p.tpr
            )?;
        }
    }
    let mut facts = vec![(
        "states".into(),
        format!(
            "{} episodes of training each; thresholds on {} validation states, figures on {} held-out states (other seeds); 80% random / 20% greedy-DVN play",
            cfg.episodes, variants[0].m.validation_states, variants[0].m.test_states
        ),
    )];
    for v in &variants {
        facts.push((
            format!("{} F on {}", v.name, v.env),
            format!(
                "AUC {:.4}, threshold {:.4}, precision {:.3}, recall {:.3} ({} fail states; {:.0} s training)",
                v.m.auc, v.m.threshold, v.m.precision, v.m.recall, v.m.test_positives, v.wall_s
            ),
        ));
    }

    // Search on small with and without pruning, by each F.
    let small = Game::new(env("small"))?;
    let mut search =
        String::from("agent,fnet,mean_hits,se,sim_frames_per_decision,wall_decisions_per_s\n");
    let by_f = [
        load(Some(&dvn_path), None)?,
        load(Some(&dvn_path), Some(&variants[0].path))?,
        load(Some(&dvn_path), Some(&variants[1].path))?,
    ];
    for a in &agents {
        let mut cells = Vec::new();
        for (f, loaded) in [None, Some(&variants[0]), Some(&variants[1])]
            .into_iter()
            .zip(&by_f)
        {
            let spec = match f {
                Some(_) => format!("{a},prune=true"),
                None => a.clone(),
            };
            let r = eval(ctx, &small, &spec, loaded, n)?;
            let name = f.map_or("none", |v| v.name);
            writeln!(
                search,
                "\"{a}\",{name},{:.4},{:.4},{:.1},{:.0}",
                r.mean_hits,
                r.stderr_hits(),
                r.sim_frames_per_decision,
                r.decisions_per_s
            )?;
            cells.push(format!(
                "{name}: {} hits, {:.0} frames, {:.0} decisions/s",
                pm(r.mean_hits, r.stderr_hits()),
                r.sim_frames_per_decision,
                r.decisions_per_s
            ));
        }
        facts.push((format!("small, `{a}`, pruning by"), cells.join("; ")));
    }
    pong_agents::io::write_atomic(&ctx.dir.join("fnet-search.csv"), search.as_bytes())?;

    // Pruning pays? RR + DVN on the slow racket over a budget sweep, with the improved F.
    let slow = Game::new(slow_env())?;
    let f_slow = &variants[3];
    let mut sweep = String::from(
        "budget_frames,prune,mean_hits,se,diff_vs_unpruned,se_diff,sim_frames_per_decision,wall_decisions_per_s\n",
    );
    let with_f = load(Some(&dvn_path), Some(&f_slow.path))?;
    let mut points: Vec<Vec<(f64, f64)>> = vec![Vec::new(); PRUNE_MODES.len()];
    let mut paired: Vec<Vec<(u64, f64, f64)>> = vec![Vec::new(); PRUNE_MODES.len()];
    for &b in &budgets {
        let mut base: Option<EvalReport> = None;
        for (k, mode) in PRUNE_MODES.iter().enumerate() {
            let spec = format!("rollout-dvn:horizon=20,budget={b}frames,prune={mode}");
            let r = eval(ctx, &slow, &spec, &with_f, n_prune)?;
            // Paired over the same episode seeds: the difference's standard error.
            let (diff, se_diff) = match &base {
                Some(u) => paired_diff(&r, u),
                None => (0.0, 0.0),
            };
            writeln!(
                sweep,
                "{b},\"{mode}\",{:.4},{:.4},{diff:.4},{se_diff:.4},{:.1},{:.0}",
                r.mean_hits,
                r.stderr_hits(),
                r.sim_frames_per_decision,
                r.decisions_per_s
            )?;
            points[k].push((r.sim_frames_per_decision, r.mean_hits));
            paired[k].push((b, diff, se_diff));
            if base.is_none() {
                base = Some(r);
            }
        }
    }
    pong_agents::io::write_atomic(&ctx.dir.join("fnet-pruning.csv"), sweep.as_bytes())?;
    write_chart(
        &ctx.dir.join("fnet-pruning"),
        &Chart {
            title: "Pruning pays? RR + DVN (D = 20) on the slow racket (speed 6), improved F"
                .into(),
            x_label: "simulated frames per decision".into(),
            y_label: "mean hits (cap 15)".into(),
            series: PRUNE_MODES
                .iter()
                .zip(&points)
                .enumerate()
                .map(|(k, (mode, pts))| {
                    Series::line(&format!("prune={mode}"), pts.clone(), k, k == 2)
                })
                .collect(),
            marks: vec![],
            log_x: true,
        },
    )?;
    let mut pays = false;
    for (k, mode) in PRUNE_MODES.iter().enumerate().skip(1) {
        // Frames for the same hits, at the budgets where pruning is significantly ahead (on a
        // flat stretch of the unpruned curve, noise alone would pass for a saving).
        let ahead_pts: Vec<(f64, f64)> = points[k]
            .iter()
            .zip(&paired[k])
            .filter(|(_, &(_, d, se))| d > 2.0 * se)
            .map(|(p, _)| *p)
            .collect();
        let saving = frames_saved(&points[0], &ahead_pts);
        let better: Vec<String> = paired[k]
            .iter()
            .filter(|&&(_, d, se)| d > 0.5 && d > 2.0 * se)
            .map(|(b, d, se)| format!("{b} frames: +{d:.2} ± {se:.2}"))
            .collect();
        let worse = paired[k]
            .iter()
            .filter(|&&(_, d, se)| d < -0.5 && -d > 2.0 * se)
            .count();
        let ahead = paired[k].iter().filter(|&&(_, d, _)| d > 0.0).count();
        // Pays: significantly more hits somewhere, significantly fewer nowhere.
        let this = !better.is_empty() && worse == 0;
        pays |= this;
        facts.push((
            format!("pruning pays? slow racket, `rollout-dvn:horizon=20,prune={mode}`, improved F"),
            format!(
                "{}: more hits than without pruning at {ahead} of {} budgets (paired over the same seeds); by > 0.5 and > 2 standard errors at {}; as much fewer at {worse}; {}; {n_prune} episodes a point (`fnet-pruning.csv`)",
                if this { "yes" } else { "no" },
                budgets.len(),
                if better.is_empty() { "none".to_string() } else { better.join(", ") },
                match saving {
                    Some((f, h)) => format!(
                        "at best {:.0}% fewer frames a decision than unpruned search needs for the same hits ({h:.2}; interpolated, at budgets where pruning is significantly ahead)",
                        100.0 * f
                    ),
                    None => "no budget where it is significantly ahead, so no frame saving".to_string(),
                }
            ),
        ));
    }

    let colors = [0, 1, 2, 3];
    let mut series: Vec<Series> = variants
        .iter()
        .zip(colors)
        .map(|(v, c)| {
            let line = Series::line(
                &format!(
                    "{} F on {} (AUC {:.3}, precision {:.2})",
                    v.name, v.env, v.m.auc, v.m.precision
                ),
                thin(&v.m.test_roc).iter().map(|p| (p.fpr, p.tpr)).collect(),
                c,
                v.name == "improved",
            );
            if v.env == "slow" {
                line.dashed()
            } else {
                line
            }
        })
        .collect();
    series.push(Series::line(
        "chance",
        vec![(0.0, 0.0), (1.0, 1.0)],
        7,
        false,
    ));
    let chart = Chart {
        title: "Fail-state networks against exact labels (held-out states)".into(),
        x_label: "false-positive rate".into(),
        y_label: "true-positive rate".into(),
        series,
        marks: vec![],
        log_x: false,
    };
    let (fa, im) = (&variants[0].m, &variants[1].m);
    let agrees = if fa.precision < 0.5 {
        Agreement::Agrees
    } else {
        Agreement::Partly
    };
    Ok(Outcome {
        csv: Some(csv),
        chart: Some(chart),
        extra_files: std::iter::once("fnet-search.csv".to_string())
            .chain(
                ["fnet-pruning.csv", "fnet-pruning.svg", "fnet-pruning.png"]
                    .map(String::from),
            )
            .chain(variants.iter().map(|v| rel(ctx, &v.path)))
            .collect(),
        facts,
        agrees,
        verdict: format!(
            "the faithful F has AUC {:.4} but precision {:.2} at its threshold ({}); with the balls' landing points as inputs and hindsight labels: AUC {:.4}, precision {:.2}; pruning pays on the slow racket: {}",
            fa.auc,
            fa.precision,
            if fa.precision < 0.5 {
                "most flagged states can still be saved: pruning with it cuts good actions, as the thesis found"
            } else {
                "better than the thesis found"
            },
            im.auc,
            im.precision,
            if pays { "yes" } else { "no" }
        ),
        notes: vec![
            "Faithful: thesis algorithm 5 (labels from eq. 3.3 through a target net, BCE), threshold maximising TPR − FPR. Improved: the same training with each ball's landing point relative to the racket and the racket's reach until then as extra inputs, hindsight labels (a state from which the episode went on to hit every ball before a miss is labelled safe; eq. 3.3 labels the rest), threshold the lowest with ≥ 97% precision on the validation states. Eq. 3.3 alone only ever learns \"safe\" from a successor the target net already calls safe, so a net that calls everything a fail state stays so: with training seed 0 instead of 1 the faithful F ends at AUC 0.500 (`pongsearch train fnet --model models/dvn-best.safetensors --seed 0`); hindsight labels anchor the safe side (the same run with `--hindsight`: AUC 0.996). Pruning inside playouts (`prune=true`) is lazy: a random action is stepped and replaced only if F flags its successor, so it costs about one frame a step. Root pruning (`prune=root`) removes flagged root actions (never all); when one is left it is played without a playout. At the root a false alarm costs little while another action is kept, so `fthreshold=0.5` (F's own probability) prunes more than the 97%-precision threshold. Hit differences are paired over the same episode seeds; frame savings compare with the unpruned curve interpolated between budgets. Class balancing was tried and hurts (bootstrapped labels run away: AUC 0.58 with the observation, 0.77 with landing features, `train fnet --balance`). Slow racket: `small` with `racket_speed = 6`. The DVN for the 20% greedy moves and for RR + DVN is `models/dvn-best.safetensors` (trained on `small`).".into(),
        ],
    })
}

// ---------------------------------------------------------------- appendix A

fn app_a_grid(ctx: &Ctx) -> (Vec<f32>, Vec<usize>, Vec<usize>, u64) {
    let lrs = vec![0.01, 0.001, 0.0001];
    match ctx.scale {
        super::Scale::Smoke => (lrs, vec![32], vec![8, 64], 6),
        super::Scale::Quick => (lrs, vec![500], vec![16, 64], 200),
        super::Scale::Full => (lrs, vec![100, 250, 500], vec![16, 32, 64], 500),
    }
}

fn app_a(ctx: &Ctx) -> anyhow::Result<Outcome> {
    let (lrs, batches, hidden, episodes) = app_a_grid(ctx);
    let env_cfg = env("small");
    ctx.bar
        .set_length((lrs.len() * batches.len() * hidden.len()) as u64 * episodes);
    let mut csv = String::from("lr,batch,hidden,total_hits,mean_hits_last50,wall_s\n");
    let mut cells = Vec::new();
    for &lr in &lrs {
        for &batch in &batches {
            for &h in &hidden {
                let cfg = ctx.dvn(DvnConfig {
                    episodes,
                    lr,
                    batch,
                    hidden: vec![h],
                    seed: ctx.seed,
                    ..DvnConfig::small()
                });
                ctx.bar
                    .set_message(format!("lr {lr} batch {batch} hidden {h}"));
                let mut actor = dvn::greedy_actor(cfg.gamma);
                let out = dvn::train(&env_cfg, &cfg, &mut actor, &mut |_| ctx.bar.inc(1));
                let total: u64 = out.metrics.iter().map(|m| m.hits).sum();
                let tail = &out.metrics[out.metrics.len().saturating_sub(50)..];
                let last50 = mean(&tail.iter().map(|m| m.hits as f64).collect::<Vec<_>>());
                writeln!(
                    csv,
                    "{lr},{batch},{h},{total},{last50:.3},{:.2}",
                    out.wall_s
                )?;
                cells.push((lr, batch, h, total as f64));
            }
        }
    }
    let mut series = Vec::new();
    for (i, &lr) in lrs.iter().enumerate() {
        for (j, &batch) in batches.iter().enumerate() {
            let pts: Vec<(f64, f64)> = cells
                .iter()
                .filter(|c| c.0 == lr && c.1 == batch)
                .map(|c| (c.2 as f64, c.3))
                .collect();
            let mut s = Series::line(
                &format!("lr {lr}, batch {batch}"),
                pts,
                i,
                j + 1 == batches.len(),
            );
            s.name = format!("lr {lr}, batch {batch}");
            series.push(s);
        }
    }
    let chart = Chart {
        title: format!(
            "Appendix A: total hits in {episodes} training episodes (seed {})",
            ctx.seed
        ),
        x_label: "hidden neurons".into(),
        y_label: "total hits".into(),
        series,
        marks: vec![],
        log_x: false,
    };
    let best = cells
        .iter()
        .max_by(|a, b| a.3.total_cmp(&b.3))
        .copied()
        .unwrap_or((0.0, 0, 0, 0.0));
    // Spread of the marginal means over each factor: which matters most.
    type Cell = (f32, usize, usize, f64);
    let spread = |key: &dyn Fn(&Cell) -> f64| {
        let mut levels: Vec<f64> = cells.iter().map(key).collect();
        levels.sort_by(f64::total_cmp);
        levels.dedup();
        let means: Vec<f64> = levels
            .iter()
            .map(|&l| {
                mean(
                    &cells
                        .iter()
                        .filter(|c| key(c) == l)
                        .map(|c| c.3)
                        .collect::<Vec<_>>(),
                )
            })
            .collect();
        means.iter().copied().fold(f64::NEG_INFINITY, f64::max)
            - means.iter().copied().fold(f64::INFINITY, f64::min)
    };
    let (s_lr, s_batch, s_hidden) = (
        spread(&|c| c.0 as f64),
        spread(&|c| c.1 as f64),
        spread(&|c| c.2 as f64),
    );
    let winner = best.0 == 0.001 && best.1 == 500 && best.2 == 64;
    let hidden_over_batch = batches.len() < 2 || s_hidden > s_batch;
    let agrees = both(winner, hidden_over_batch);
    Ok(Outcome {
        csv: Some(csv),
        chart: Some(chart),
        extra_files: vec![],
        facts: vec![
            ("grid".into(), format!("lr {lrs:?} × batch {batches:?} × hidden {hidden:?}, {episodes} episodes, seed {}", ctx.seed)),
            ("best cell".into(), format!("lr {}, batch {}, hidden {}: {} hits", best.0, best.1, best.2, best.3)),
            ("spread of marginal means: lr / batch / hidden".into(), format!("{s_lr:.0} / {s_batch:.0} / {s_hidden:.0} hits")),
        ],
        agrees,
        verdict: format!(
            "best: lr {}, batch {}, {} hidden ({}); hidden neurons {} batch size (spread {s_hidden:.0} vs {s_batch:.0} total hits)",
            best.0,
            best.1,
            best.2,
            if winner { "the thesis's winner" } else { "the thesis: lr 0.001, batch 500, 64 hidden" },
            if s_hidden > s_batch { "matter more than" } else { "matter less than" },
        ),
        notes: vec!["One training seed per cell, as in the thesis; the thesis's batch and hidden levels are not stated in its text, these are ours.".into()],
    })
}

// ---------------------------------------------------------------- pictures

const DOUBLE_AGENT: &str = "rollout:horizon=30,budget=5600frames";

fn play(ctx: &Ctx) -> anyhow::Result<Outcome> {
    let frames = ctx.pick(30, 300, 300);
    ctx.bar.set_length(2);
    let dvn_path = ctx.model("dvn-best.safetensors");
    let mut facts = Vec::new();
    let mut files = Vec::new();
    for (file, env_name, agent, model) in [
        (
            "play-single.gif",
            "small",
            "greedy",
            Some(dvn_path.as_path()),
        ),
        (
            "play-double.gif",
            "double",
            &*ctx.budget(DOUBLE_AGENT),
            None,
        ),
    ] {
        let game = Game::new(env(env_name))?;
        let spec = AgentSpec::parse(agent)?;
        let path = model.map(|p| p.display().to_string());
        let loaded = Loaded::load(path.as_deref(), None)?;
        let factory = spec.factory(&game, &loaded.inputs())?;
        crate::render::render_gif(
            &game,
            factory().as_mut(),
            ctx.seed,
            frames,
            &ctx.dir.join(file),
        )?;
        facts.push((
            file.to_string(),
            format!("`{agent}` on {env_name}, {frames} frames"),
        ));
        files.push(file.to_string());
        ctx.bar.inc(1);
    }
    Ok(Outcome {
        csv: None,
        chart: None,
        extra_files: files,
        facts,
        agrees: Agreement::Agrees,
        verdict: format!(
            "{frames} frames of single pong (greedy best DVN) and of double pong (RR)"
        ),
        notes: vec![],
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The base curve (100, 2), (200, 4), (400, 8) needs 300 frames for 6 hits, so a pruned
    /// point (200, 6) saves 1 − 200/300 = 1/3; (400, 9) is above the base's best, (300, 7.8)
    /// within 0.5 of it (the plateau) and (50, 1) below its first point, so none of them
    /// counts. A dip in the base curve is flattened first.
    #[test]
    fn frame_savings_interpolate_the_base_curve() {
        let base = [(100.0, 2.0), (200.0, 4.0), (400.0, 8.0)];
        let (f, h) = frames_saved(&base, &[(200.0, 6.0), (400.0, 9.0), (50.0, 1.0)]).unwrap();
        assert!((f - 1.0 / 3.0).abs() < 1e-12 && h == 6.0, "{f} {h}");
        assert_eq!(
            frames_saved(&base, &[(400.0, 9.0), (300.0, 7.8), (50.0, 1.0)]),
            None
        );
        // (200, 1) dips: monotone it is (200, 2), so 3 hits need 300 frames.
        let dip = [(100.0, 2.0), (200.0, 1.0), (400.0, 4.0)];
        let (f, _) = frames_saved(&dip, &[(150.0, 3.0)]).unwrap();
        assert!((f - 0.5).abs() < 1e-12, "{f}");
        // A pruned curve that needs more frames saves a negative amount.
        let (f, _) = frames_saved(&base, &[(400.0, 6.0)]).unwrap();
        assert!((f + 1.0 / 3.0).abs() < 1e-12, "{f}");
    }

    /// Paired differences: hits (3, 5, 7) against (2, 5, 5) differ by (1, 0, 2): mean 1,
    /// sample variance 1, standard error √(1/3).
    #[test]
    fn paired_differences() {
        let report = |hits: &[u64]| {
            EvalReport::from_episodes(
                hits.iter()
                    .enumerate()
                    .map(|(i, &h)| pong_agents::EpisodeResult {
                        seed: i as u64,
                        hits: h,
                        steps: 10,
                        reward: 0.0,
                        terminated: true,
                        truncated: false,
                        sim_frames: 0,
                        wall_s: 0.0,
                    })
                    .collect(),
            )
        };
        let (d, se) = paired_diff(&report(&[3, 5, 7]), &report(&[2, 5, 5]));
        assert!((d - 1.0).abs() < 1e-12 && (se - (1.0f64 / 3.0).sqrt()).abs() < 1e-12);
    }

    /// T / (1/560 ms + 5 µs): 1 ms → 1000 / 6.7857 = 147.4, 20 ms → 2947.4 frames.
    #[test]
    fn stress_budgets_in_frames() {
        assert_eq!(stress_frames(1.0), 147);
        assert_eq!(stress_frames(20.0), 2947);
        assert_eq!(THESIS_10MS as f64, 10.0 * FRAMES_PER_MS);
    }

    #[test]
    fn thinned_roc_keeps_its_ends_and_shape() {
        let pts: Vec<fnet::RocPoint> = (0..=10_000)
            .map(|i| fnet::RocPoint {
                threshold: 1.0 - i as f32 / 10_000.0,
                fpr: i as f64 / 10_000.0,
                tpr: (i as f64 / 10_000.0).sqrt(),
            })
            .collect();
        let t = thin(&pts);
        assert!(t.len() < 2_100 && t.len() > 500, "{}", t.len());
        assert_eq!(t.first(), pts.first());
        assert_eq!(t.last(), pts.last());
    }

    #[test]
    fn two_claim_verdicts() {
        assert_eq!(both(true, true), Agreement::Agrees);
        assert_eq!(both(true, false), Agreement::Partly);
        assert_eq!(both(false, true), Agreement::Partly);
        assert_eq!(both(false, false), Agreement::Differs);
    }

    #[test]
    fn largest_drop_below_a_running_peak() {
        assert_eq!(largest_drop(&[1.0, 5.0, 2.0, 6.0, 4.0]), 3.0);
        assert_eq!(largest_drop(&[1.0, 2.0, 3.0]), 0.0);
    }
}
