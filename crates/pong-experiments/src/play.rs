//! Pictures of play: GIFs of single pong (the greedy best DVN) and double pong (RR).

use crate::common::{agent, budget, env};
use crate::experiment::{Io, ModelRef, Outcome, Scale};
use pong_agents::AgentConfig;
use pong_env::Game;
use serde::{Deserialize, Serialize};

/// Everything the pictures' run reads.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Config {
    /// Frames a GIF.
    pub frames: usize,
    /// The DVN of single pong.
    pub dvn: ModelRef,
    /// The agent of double pong.
    pub double: AgentConfig,
    /// The first episode's seed.
    pub seed: u64,
}

/// The config at `scale`.
pub fn config(scale: Scale, seed: u64) -> Config {
    Config {
        frames: scale.pick(30, 300, 300),
        dvn: ModelRef::new("dvn-best.safetensors"),
        double: budget(scale, agent("rollout:horizon=30,budget=5600frames")),
        seed,
    }
}

/// Draws both GIFs.
pub fn run(c: &Config, io: &Io) -> anyhow::Result<Outcome> {
    io.bar.set_length(2);
    let mut facts = Vec::new();
    let mut files = Vec::new();
    for (file, env_name, agent, model) in [
        (
            "play-single.gif",
            "small",
            AgentConfig::greedy(),
            Some(&c.dvn),
        ),
        ("play-double.gif", "double", c.double.clone(), None),
    ] {
        let game = Game::new(env(env_name)?)?;
        let spec = &agent;
        let models = io.models(model, None)?;
        let factory = spec.factory(&game, &models.inputs())?;
        pong_run::gif::render_gif(&game, factory().as_mut(), c.seed, c.frames, &io.path(file))?;
        facts.push((
            file.to_string(),
            format!("`{agent}` on {env_name}, {} frames", c.frames),
        ));
        files.push(file.to_string());
        io.bar.inc(1);
    }
    let verdict = format!(
        "{} frames of single pong (greedy best DVN) and of double pong (RR)",
        c.frames
    );
    Ok(Outcome {
        extra_files: files,
        facts,
        ..Outcome::no_claim(crate::rules::NONE, verdict)
    })
}
