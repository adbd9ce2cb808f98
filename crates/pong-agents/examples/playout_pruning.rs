//! Why pruning inside playouts (`prune=true`) loses hits: it flattens the root actions' values.
//!
//! Plays RR + DVN (horizon 20) on the slow racket (`small` with `racket_speed = 6`) and, at
//! every state of its episodes, also searches with no pruning, root pruning and playout pruning
//! by the same fail-state network. Prints, for each, the playouts a decision and the mean
//! spread `max q − min q` over the root actions searched.
//!
//! ```sh
//! cargo run --release -p pong-agents --example playout_pruning -- \
//!     reproduce/models/dvn-best.safetensors reproduce/models/fnet-improved-slow.safetensors 600
//! ```

use pong_agents::Checkpoint;
use pong_agents::ValueNet;
use pong_agents::{Agent, Budget, RolloutConfig};
use pong_agents::{Leaf, Pruner, RolloutAgent};
use pong_env::{EnvConfig, Game};
use std::path::Path;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [dvn_path, f_path, rest @ ..] = args.as_slice() else {
        return Err(
            "usage: playout_pruning DVN.safetensors FNET.safetensors [BUDGET_FRAMES]".into(),
        );
    };
    let budget: u32 = rest.first().map_or(Ok(600), |b| b.parse())?;
    let game = Game::new(EnvConfig {
        racket_speed: 6.0,
        ..EnvConfig::small()
    })?;
    let dvn = ValueNet::from_checkpoint(&Checkpoint::load(Path::new(dvn_path))?);
    let fc = Checkpoint::load(Path::new(f_path))?;
    let threshold: f32 = fc.extra.get("threshold").ok_or("no threshold")?.parse()?;
    let f = ValueNet::from_checkpoint(&fc);
    let cfg = RolloutConfig::new(20, Budget::Frames(budget.into()));
    let make = |prune: Option<bool>| -> Result<RolloutAgent, Box<dyn std::error::Error>> {
        let a = RolloutAgent::new(cfg.clone(), Leaf::Dvn(Box::new(dvn.clone())));
        Ok(match prune {
            Some(playouts) => a.with_pruner(Pruner::new(f.clone(), threshold), playouts),
            None => a,
        })
    };
    let mut player = make(None)?;
    let names = ["none", "prune=root", "prune=true"];
    let mut probes = [make(None)?, make(Some(false))?, make(Some(true))?];
    let (mut spread, mut searched, mut playouts, mut decisions) =
        ([0.0f64; 3], [0u64; 3], [0u64; 3], 0u64);
    for ep in 0..20u64 {
        let mut s = game.reset(1 + ep);
        player.reset(&game, 1 + ep);
        for p in probes.iter_mut() {
            p.reset(&game, 1_000 + ep);
        }
        loop {
            let a = player.act(&game, &s);
            for (i, p) in probes.iter_mut().enumerate() {
                p.act(&game, &s);
                let q: Vec<f32> = (0..game.n_actions())
                    .filter(|&k| p.n[k] > 0)
                    .map(|k| p.q[k])
                    .collect();
                if q.len() >= 2 {
                    let (lo, hi) = q
                        .iter()
                        .fold((f32::MAX, f32::MIN), |(l, h), &v| (l.min(v), h.max(v)));
                    spread[i] += (hi - lo) as f64;
                    searched[i] += 1;
                }
                playouts[i] += p.n[..game.n_actions()]
                    .iter()
                    .map(|&n| n as u64)
                    .sum::<u64>();
            }
            decisions += 1;
            if game.step(&mut s, a).done() {
                break;
            }
        }
    }
    for i in 0..3 {
        println!(
            "{:10}  {:5.1} playouts a decision, mean q spread {:.2} over {} decisions",
            names[i],
            playouts[i] as f64 / decisions as f64,
            spread[i] / searched[i].max(1) as f64,
            searched[i]
        );
    }
    Ok(())
}
