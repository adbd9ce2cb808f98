//! `pongsearch render`: a few hundred frames of an agent's play as an animated GIF (the box, the
//! red floor zone, rackets, balls, hit and episode counters), or with `--obs pixels[:…]` the
//! pixel observations of that play as a `.npy` array. When an episode ends before the last
//! frame, the next one starts (seed + 1).

use crate::args::RenderArgs;
use crate::error::{bad, from_run, load_env, parse_obs};
use pong_agents::AgentSpec;
use pong_env::Game;
use pong_run::Models;
use std::path::Path;

/// The most frames one GIF holds (about 5 minutes at 30 frames a second).
const MAX_FRAMES: usize = 10_000;

pub fn run(args: RenderArgs) -> anyhow::Result<()> {
    let spec = AgentSpec::parse(&args.agent).map_err(|e| bad(format!("--agent: {e}")))?;
    let mut env = load_env(&args.env)?;
    if let Some(k) = args.hit_cap {
        env.hit_cap = k;
    }
    let game = Game::new(env).map_err(|e| bad(format!("--hit-cap: {e}")))?;
    if args.frames == 0 || args.frames > MAX_FRAMES {
        return Err(bad(format!(
            "--frames must be from 1 to {MAX_FRAMES} (every frame is held in memory), got {}",
            args.frames
        )));
    }
    let models = Models::load(
        args.model.as_deref().map(Path::new),
        args.fnet.as_deref().map(Path::new),
    )
    .map_err(from_run)?;
    let factory = spec
        .factory(&game, &models.inputs())
        .map_err(|e| bad(format!("--agent {spec}: {e}")))?;
    let out = Path::new(&args.out);
    let pixels = parse_obs(args.obs.as_deref())?;
    let what = match pixels {
        Some(cfg) => {
            pong_run::observe::render_pixels(
                &game,
                factory().as_mut(),
                args.seed,
                args.frames,
                cfg,
                out,
            )
            .map_err(from_run)?;
            format!(" as {cfg} observations")
        }
        None => {
            pong_run::gif::render_gif(&game, factory().as_mut(), args.seed, args.frames, out)
                .map_err(from_run)?;
            String::new()
        }
    };
    println!(
        "wrote {} ({} frames of {spec} on {}, seed {}{what})",
        out.display(),
        args.frames,
        args.env,
        args.seed
    );
    Ok(())
}
