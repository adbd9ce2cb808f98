//! The command-line arguments (clap types), parsed before anything runs.

use clap::{Args, Parser, Subcommand};

/// Fast, reproducible learning + search on a family of Pong games.
#[derive(Parser, Debug)]
#[command(name = "pongsearch", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Step the game from a given state: one JSON object on stdin, one JSON line per step out.
    Simulate,
    /// Evaluate an agent over many episodes (episode i uses seed S + i).
    Eval(EvalArgs),
    /// Measure env, vector-env, MLP and search speed on one core.
    Bench(BenchArgs),
    /// Train a network: dvn (Deep Value Network), dqn (baseline) or fnet (fail-state network).
    Train(TrainArgs),
    /// Solve the thesis's 9-state node problem by Q-learning and V-learning (tables 2.3, 2.5).
    Tabular(JsonArg),
    /// Draw a few hundred frames of an agent's play as an animated GIF.
    Render(RenderArgs),
    /// Regenerate every experiment of the thesis: CSV, SVG, PNG and report.md.
    Reproduce(ReproduceArgs),
}

#[derive(Args, Debug)]
pub struct RenderArgs {
    /// AGENT: NAME[:key=value,…] (as for eval).
    #[arg(long, default_value = "oracle")]
    pub agent: String,
    /// Value-network checkpoint (greedy, dqn, rollout-dvn, mcts-dvn).
    #[arg(long)]
    pub model: Option<String>,
    /// Fail-state network checkpoint (prune=true).
    #[arg(long)]
    pub fnet: Option<String>,
    /// Env: a preset (small, large, double, double-2ball, small-windy, double-windy, double-2ball-windy) or a .toml/.json config file.
    #[arg(long, default_value = "small")]
    pub env: String,
    /// Seed of the first episode (the next ones use seed + 1, …).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Frames to draw.
    #[arg(long, default_value_t = 300)]
    pub frames: usize,
    /// Override the env's hit cap.
    #[arg(long)]
    pub hit_cap: Option<u64>,
    /// `pixels[:scale=S,stack=K]`: write the pixel observations the env hands out, a NumPy
    /// `.npy` array of `(frames, K, H, W)` bytes, instead of a GIF (docs/game.md §1.9).
    #[arg(long, value_name = "OBS")]
    pub obs: Option<String>,
    /// The GIF (or, with --obs pixels, the .npy file) to write.
    #[arg(long)]
    pub out: String,
}

#[derive(Args, Debug)]
pub struct ReproduceArgs {
    /// The short run (about 10 minutes on 2 cores): fewer seeds, episodes and points, same code paths.
    #[arg(long)]
    pub quick: bool,
    /// A few-second run with tiny budgets that checks the whole pipeline (CI smoke test).
    #[arg(long, hide = true, conflicts_with = "quick")]
    pub smoke: bool,
    /// Output directory.
    #[arg(long, default_value = "reproduce")]
    pub out: String,
    /// Only these experiments (comma-separated ids: fig4.1,…,fig4.9,stress,fnet,appA,baselines,play,planners,
    /// beyond.small,…; beyond for every beyond.*), and what they need.
    #[arg(long, value_delimiter = ',')]
    pub only: Vec<String>,
    /// Base seed: training seeds S, S + 1, …; evaluation episode i uses seed 2^44 + S + i (the
    /// evaluation range, apart from every training and validation episode).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Rerun experiments even when their outputs are complete and their config unchanged.
    #[arg(long)]
    pub force: bool,
    /// Run nothing: recompute every verdict in the finished --out DIR from its CSVs by the rule
    /// its record prints, and exit 1 if any differs from the record.
    #[arg(long, conflicts_with_all = ["quick", "smoke", "only", "force"])]
    pub verify: bool,
    /// Run nothing: print the units of work the selected experiments need, one JSON object a
    /// line (`unit`, `needs`, `args`, `timed`), for a driver (Slurm, Ray) to run each once its
    /// needs are done; their runs write under --units-dir.
    #[arg(long, requires = "units_dir", conflicts_with_all = ["verify", "unit", "from_units", "force"])]
    pub list_units: bool,
    /// The directory units run in (with --list-units and --unit); a local reproduce's --out is one.
    #[arg(long, value_name = "ROOT")]
    pub units_dir: Option<String>,
    /// Run one unit (an id --list-units printed) into --units-dir, once its needs are done there;
    /// nothing when it is up to date.
    #[arg(long, value_name = "UNIT", requires = "units_dir", conflicts_with_all = ["verify", "from_units", "only"])]
    pub unit: Option<String>,
    /// Run nothing: write into --out the CSVs, plots and report of the selected experiments from
    /// the finished units in ROOT, wherever they ran.
    #[arg(long, value_name = "ROOT", conflicts_with_all = ["verify", "force", "units_dir"])]
    pub from_units: Option<String>,
    /// Make the last line of stdout one JSON object.
    #[arg(long)]
    pub json: bool,
}

#[derive(Args, Debug)]
pub struct JsonArg {
    /// Make the last line of stdout one JSON object.
    #[arg(long)]
    pub json: bool,
}

/// Which network `train` trains.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum NetKind {
    /// Deep Value Network (thesis algorithm 4).
    Dvn,
    /// Deep Q-Network (thesis algorithm 1).
    Dqn,
    /// Fail-state network (thesis algorithm 5).
    Fnet,
}

#[derive(Args, Debug)]
pub struct TrainArgs {
    /// What to train.
    #[arg(value_enum)]
    pub kind: NetKind,
    /// Env: a preset (small, large, double, double-2ball, small-windy, double-windy, double-2ball-windy) or a .toml/.json config file
    /// [default: small].
    #[arg(long)]
    pub env: Option<String>,
    /// Training episodes (default: the table's of the preset the env equals, thesis tables 3.2/3.3).
    #[arg(long)]
    pub episodes: Option<u64>,
    /// Seed of the run (network init, exploration; training episode i uses env seed S + i)
    /// [default: 0].
    #[arg(long)]
    pub seed: Option<u64>,
    /// dvn: the training recipe: `thesis` (algorithm 4 with tables 3.2/3.3) or `general` (one
    /// set of defaults for every game: features in units of the box and of one fall, discount
    /// per fall, model-based targets, many episodes at once; see docs/algorithms.md §3.5)
    /// [default: thesis].
    #[arg(long, value_enum)]
    pub recipe: Option<Recipe>,
    /// --recipe general: env frames of experience [default: 300000].
    #[arg(long)]
    pub frames: Option<u64>,
    /// --recipe general: train one network on a family of games, `default` (widths 300–1000,
    /// heights 150–800, 1–3 balls, 1–2 rackets, …) or a TOML file of ranges.
    #[arg(long, conflicts_with = "env")]
    pub env_family: Option<String>,
    /// Acting policy while training a DVN (default: greedy one-step), an AGENT string.
    #[arg(long)]
    pub search: Option<String>,
    /// A trained DVN (fnet: the 20% greedy actions come from it).
    #[arg(long)]
    pub model: Option<String>,
    /// Hyperparameters from a TOML file (fields of the run's config.toml), over the preset.
    #[arg(long)]
    pub config: Option<String>,
    /// What the net sees: `vector` (the observation or features, the default) or
    /// `pixels[:scale=S,stack=K]` (train dvn: a convolutional value net on the picture, with
    /// the general recipe; docs/game.md §1.9, docs/algorithms.md §3.6).
    #[arg(long, value_name = "OBS")]
    pub obs: Option<String>,
    /// Use the model-based target max_a [r + γ V′(T(s,a))] instead of TD(0) (DVN).
    #[arg(long)]
    pub model_based: bool,
    /// fnet: what F reads: `obs` (the thesis) or `landing` (also each ball's landing point
    /// relative to the racket and the racket's reach until then) [default: obs].
    #[arg(long, value_parser = ["obs", "landing"])]
    pub features: Option<String>,
    /// fnet: weight fail-state labels by the batch's ratio of safe to fail labels.
    #[arg(long)]
    pub balance: bool,
    /// fnet: label safe every state from which the episode went on to hit all balls before a
    /// miss (hindsight), the others by the thesis's eq. 3.3.
    #[arg(long)]
    pub hindsight: bool,
    /// fnet: choose the threshold as the lowest whose precision on the validation states is
    /// at least this with 95% confidence (Wilson lower bound), so that it holds on new states
    /// (default: the thesis's max TPR − FPR).
    #[arg(long)]
    pub min_precision: Option<f64>,
    /// Output directory (default: runs/<kind>-<env>-s<seed>).
    #[arg(long)]
    pub out: Option<String>,
    /// Episodes between training checkpoints (DIR/train-state.safetensors), and one after the
    /// last.
    #[arg(long, default_value_t = pong_run::resume::DEFAULT_CHECKPOINT_EVERY)]
    pub checkpoint_every: u64,
    /// Continue the run whose checkpoint is in --out, with its settings (any setting given
    /// must agree with them). Without it, a run with the same settings in --out is resumed too.
    #[arg(long)]
    pub resume: bool,
    /// Progress: a bar on a terminal (`auto`), one JSON object a line on stdout (`jsonl`:
    /// episode, env_frames, hits, eval_mean_hits, checkpoint), or `none`.
    #[arg(long, value_enum, default_value = "auto")]
    pub progress: ProgressMode,
    /// Make the last line of stdout one JSON object.
    #[arg(long)]
    pub json: bool,
}

/// How `train dvn` learns.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Recipe {
    /// Thesis algorithm 4 with the settings of tables 3.2/3.3.
    Thesis,
    /// The general recipe (docs/algorithms.md §3.5).
    General,
}

/// How `train` shows its progress.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum ProgressMode {
    /// A bar on a terminal, hidden with --json and in CI.
    Auto,
    /// One JSON object a line on stdout.
    Jsonl,
    /// Nothing.
    None,
}

#[derive(Args, Debug)]
pub struct EvalArgs {
    /// AGENT: NAME[:key=value,…], NAME one of random, oracle, greedy, dqn, rollout,
    /// rollout-dvn, mcts, mcts-dvn. Repeat to compare several agents on the same episodes.
    #[arg(long, default_value = "oracle", num_args = 1)]
    pub agent: Vec<String>,
    /// Env: a preset (small, large, double, double-2ball, small-windy, double-windy, double-2ball-windy) or a .toml/.json config file.
    #[arg(long, default_value = "small")]
    pub env: String,
    /// Value-network checkpoint (greedy, dqn, rollout-dvn, mcts-dvn), or the CNN file of a
    /// value net on pixels (`train dvn --obs pixels`).
    #[arg(long)]
    pub model: Option<String>,
    /// Fail-state network checkpoint (prune=true).
    #[arg(long)]
    pub fnet: Option<String>,
    /// What the agents' value net sees, checked against `--model`: `vector` (a checkpoint) or
    /// `pixels[:scale=S,stack=K]` (a CNN file trained on those pixels).
    #[arg(long, value_name = "OBS")]
    pub obs: Option<String>,
    /// Number of episodes.
    #[arg(long, default_value_t = 100)]
    pub episodes: u64,
    /// Seed S: episode i uses seed S + i. The default, 2^44, is the first evaluation seed: no
    /// training or validation episode of `train` uses it or any above it.
    #[arg(long, default_value_t = pong_agents::seeds::EVALUATION)]
    pub seed: u64,
    /// Override the env's hit cap.
    #[arg(long)]
    pub hit_cap: Option<u64>,
    /// Also write every episode of every agent to this CSV (its seed, hits and what its
    /// decisions spent), for paired comparisons of agents on the same episodes.
    #[arg(long, value_name = "PATH")]
    pub episodes_csv: Option<String>,
    /// Make the last line of stdout one JSON object.
    #[arg(long)]
    pub json: bool,
}

#[derive(Args, Debug)]
pub struct BenchArgs {
    /// Seconds to spend on each measurement.
    #[arg(long, default_value_t = 1.0)]
    pub seconds: f64,
    /// Make the last line of stdout one JSON object.
    #[arg(long)]
    pub json: bool,
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    /// docs/commands.md names every command and every flag the parser takes, so that the
    /// reference cannot fall behind the code.
    #[test]
    fn the_commands_reference_names_every_command_and_flag() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs/commands.md");
        let doc = std::fs::read_to_string(path).unwrap();
        let mut missing = Vec::new();
        for sub in Cli::command().get_subcommands() {
            let name = sub.get_name();
            if !doc.contains(&format!("pongsearch {name}")) {
                missing.push(name.to_string());
            }
            for arg in sub.get_arguments() {
                if let Some(long) = arg.get_long() {
                    if !doc.contains(&format!("--{long}")) {
                        missing.push(format!("{name} --{long}"));
                    }
                }
            }
        }
        assert!(missing.is_empty(), "not in docs/commands.md: {missing:?}");
    }
}
