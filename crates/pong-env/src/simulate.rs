//! The machine interface other tools check the game with (`pongsearch simulate`,
//! docs/game.md §1.7).
//!
//! Input, one JSON object on stdin:
//! `{"config": {…EnvConfig, or "preset": "small" with overrides…}, "state": {…}, "actions": […]}`
//! (`"config"` may also be a preset name, and `"seed": S` may stand for `"state"`: the state of
//! `reset(S)`). Output: one JSON line per step,
//! `{"state": {…}, "reward": r, "terminated": b, "truncated": b}`, stopping after the first
//! terminated or truncated step. A windy game (§1.8) also takes `"noise": K`, its noise key
//! (default: the episode's own with `"seed"`, 0 with a `"state"`), and its states carry
//! `"wind": [w_x, w_y]`. Everything is validated before the first line is written, so
//! bad input prints nothing on stdout, one line on stderr, and exits with 2.

#![deny(clippy::unwrap_used, clippy::expect_used)]

use crate::{Ball, EnvConfig, Game, Noise, State};
use serde::{Deserialize, Serialize};

/// Why a `simulate` input was rejected: one line saying what is wrong and where.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct SimulateError(pub String);

fn bad(text: impl Into<String>) -> SimulateError {
    SimulateError(crate::fold_line(&text.into()))
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Input {
    config: serde_json::Value,
    state: Option<StateDoc>,
    seed: Option<u64>,
    noise: Option<u64>,
    actions: Vec<i64>,
}

#[derive(Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct StateDoc {
    balls: Vec<BallDoc>,
    rackets: Vec<f64>,
    #[serde(default)]
    hits: u64,
    #[serde(default)]
    steps: u64,
    /// The wind now (docs/game.md §1.8); written only for windy games.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    wind: Option<[f64; 2]>,
}

#[derive(Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct BallDoc {
    x: f64,
    y: f64,
    vx: f64,
    vy: f64,
}

#[derive(Serialize)]
struct OutLine<'a> {
    state: &'a StateDoc,
    reward: f64,
    terminated: bool,
    truncated: bool,
}

fn to_doc(game: &Game, s: &State) -> StateDoc {
    StateDoc {
        balls: s.balls[..game.n_balls()]
            .iter()
            .map(|b| BallDoc {
                x: b.x,
                y: b.y,
                vx: b.vx,
                vy: b.vy,
            })
            .collect(),
        rackets: s.rackets[..game.n_rackets()].to_vec(),
        hits: s.hits,
        steps: s.steps,
        wind: game.is_windy().then_some(s.wind),
    }
}

/// The largest hit and step counts a state may have: every count up to here is exact in any
/// JSON reader, and adding the steps of any input cannot overflow.
const MAX_COUNT: u64 = 1 << 53;

/// Counters that a run of steps could overflow are refused.
fn check_state(_game: &Game, d: &StateDoc) -> Result<(), SimulateError> {
    for (field, v) in [("state.hits", d.hits), ("state.steps", d.steps)] {
        if v > MAX_COUNT {
            return Err(bad(format!("{field} = {v}: at most {MAX_COUNT}")));
        }
    }
    if let Some(w) = d.wind {
        if w.iter().any(|v| !v.is_finite()) {
            return Err(bad(format!("state.wind = {w:?}: must be finite")));
        }
    }
    Ok(())
}

fn from_doc(game: &Game, d: &StateDoc) -> Result<State, SimulateError> {
    if d.balls.len() != game.n_balls() {
        return Err(bad(format!(
            "state.balls: the config has {} ball(s), the state {}",
            game.n_balls(),
            d.balls.len()
        )));
    }
    if d.rackets.len() != game.n_rackets() {
        return Err(bad(format!(
            "state.rackets: the config has {} racket(s), the state {}",
            game.n_rackets(),
            d.rackets.len()
        )));
    }
    let mut s = State::default();
    for (b, bd) in s.balls.iter_mut().zip(&d.balls) {
        *b = Ball::new(bd.x, bd.y, bd.vx, bd.vy);
    }
    s.rackets[..d.rackets.len()].copy_from_slice(&d.rackets);
    s.hits = d.hits;
    s.steps = d.steps;
    s.wind = d.wind.unwrap_or_default();
    Ok(s)
}

/// A state as the JSON object of the machine interface
/// (`{"balls": [{"x", "y", "vx", "vy"}, …], "rackets": […], "hits", "steps"}`).
pub fn state_to_json(game: &Game, s: &State) -> String {
    serde_json::to_string(&to_doc(game, s)).unwrap_or_default()
}

/// The inverse of [`state_to_json`], checked against `game` (its numbers of balls and rackets,
/// counters that cannot overflow).
pub fn state_from_json(game: &Game, text: &str) -> Result<State, SimulateError> {
    let doc: StateDoc = serde_json::from_str(text).map_err(|e| bad(format!("state: {e}")))?;
    check_state(game, &doc)?;
    from_doc(game, &doc)
}

/// Parses and validates a whole `simulate` input, then plays it; returns the output lines.
/// Nothing is played unless everything is valid.
pub fn simulate_str(text: &str) -> Result<String, SimulateError> {
    let mut de = serde_json::Deserializer::from_str(text);
    let input: Input = serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let path = e.path().to_string();
        if path == "." || path == "?" {
            bad(format!("malformed input JSON: {}", e.inner()))
        } else {
            bad(format!("malformed input JSON at `{path}`: {}", e.inner()))
        }
    })?;
    de.end()
        .map_err(|e| bad(format!("malformed input JSON: {e}")))?;
    let cfg = match input.config {
        serde_json::Value::String(name) => EnvConfig::preset(&name),
        other => EnvConfig::from_json_value(other),
    }
    .map_err(|e| bad(format!("config: {e}")))?;
    let game = Game::new(cfg).map_err(|e| bad(format!("config: {e}")))?;
    if let Some(d) = &input.state {
        check_state(&game, d)?;
    }
    let mut state = match (&input.state, input.seed) {
        (Some(d), None) => from_doc(&game, d)?,
        (None, Some(seed)) => game.reset(seed),
        (None, None) => return Err(bad("input needs a `state` (or a `seed`)")),
        (Some(_), Some(_)) => return Err(bad("input has both `state` and `seed`: give one")),
    };
    let n = game.n_actions() as i64;
    if let Some((i, a)) = input
        .actions
        .iter()
        .enumerate()
        .find(|(_, &a)| !(0..n).contains(&a))
    {
        return Err(bad(format!(
            "actions[{i}] = {a} is out of range: this game has actions 0..{}",
            n - 1
        )));
    }
    let noise = Noise::with_key(match (input.noise, input.seed) {
        (Some(k), _) => k,
        (None, Some(seed)) => Noise::of_episode(seed).key(),
        (None, None) => 0,
    });
    let mut out = String::new();
    for &a in &input.actions {
        let st = game.step_noisy(&mut state, a as usize, &noise);
        let line = OutLine {
            state: &to_doc(&game, &state),
            reward: st.reward,
            terminated: st.terminated,
            truncated: st.truncated,
        };
        let text = serde_json::to_string(&line).map_err(|e| bad(format!("output: {e}")))?;
        out.push_str(&text);
        out.push('\n');
        if st.done() {
            break;
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steps_until_terminated() {
        let input = r#"{"config": {"preset": "small"},
            "state": {"balls": [{"x": 300, "y": 160, "vx": 0, "vy": 5}], "rackets": [190], "hits": 0, "steps": 0},
            "actions": [1, 1, 1, 1, 1, 1]}"#;
        let out = simulate_str(input).unwrap();
        let lines: Vec<&str> = out.lines().collect();
        // y 160 → 165 → 170 → 175: the third step misses 110 px from the racket.
        assert_eq!(lines.len(), 3);
        let last: serde_json::Value = serde_json::from_str(lines[2]).unwrap();
        assert_eq!(last["terminated"], true);
        assert_eq!(last["reward"], -110.0 * 100.0 / 380.0);
        assert!(lines[0].starts_with(r#"{"state":{"balls":[{"x":300.0,"y":165.0,"vx":0.0,"vy":5.0}],"rackets":[190.0],"hits":0,"steps":1},"reward":0.0,"terminated":false,"truncated":false}"#), "{}", lines[0]);
    }

    #[test]
    fn bad_input_is_rejected_before_any_output() {
        let cases = [
            ("{", "malformed"),
            (r#"{"config": "tiny", "seed": 1, "actions": []}"#, "tiny"),
            (
                r#"{"config": {"preset": "small", "width": -3}, "seed": 1, "actions": []}"#,
                "width",
            ),
            (
                r#"{"config": "small", "seed": 1, "actions": [1, 3]}"#,
                "actions[1]",
            ),
            (
                r#"{"config": "small", "seed": 1, "actions": [-1]}"#,
                "actions[0]",
            ),
            (
                r#"{"config": "small", "seed": 1, "actions": [1.5]}"#,
                "actions",
            ),
            (
                r#"{"config": "small", "seed": 1, "actions": [1], "extra": 1}"#,
                "extra",
            ),
            (
                r#"{"config": "double", "state": {"balls": [], "rackets": [1, 2]}, "actions": []}"#,
                "state.balls",
            ),
            (r#"{"config": "small", "actions": [1]}"#, "state"),
            (r#"{"sta\n\ns": 1}"#, "malformed"),
            (
                r#"{"config": "small", "state": {"balls": [{"x": 9, "y": 9, "vx": 0, "vy": 1}], "rackets": [190], "hits": 18446744073709551615}, "actions": [1]}"#,
                "state.hits",
            ),
        ];
        for (input, needle) in cases {
            let msg = simulate_str(input).unwrap_err().to_string();
            assert!(msg.contains(needle), "{input}: `{msg}` lacks {needle}");
            assert!(!msg.contains('\n'), "{msg}");
        }
    }
}
