//! `EnvConfig`: the parameters of one Pong game (docs/game.md §1.1), its presets, loading from TOML or
//! JSON, and validation.
//!
//! A config document is either complete (every field of docs/game.md §1.1) or names a `preset` and
//! overrides some of its fields:
//!
//! ```toml
//! preset = "small"
//! racket_speed = 6
//! ```
//!
//! Unknown fields are an error, and so is every invalid value of docs/game.md §1.1; each error names
//! the field.

#![deny(clippy::unwrap_used, clippy::expect_used)]

use serde::{Deserialize, Serialize};
use std::fmt;
use std::path::Path;

/// The most balls a game may have (the state is a fixed-size `Copy` value, see [`crate::State`]).
pub const MAX_BALLS: usize = 4;
/// The most rackets a game may have (`3^4 = 81` joint actions).
pub const MAX_RACKETS: usize = 4;

/// The names of the built-in presets, in the order `--help` lists them. The `-windy` ones turn
/// on friction, air resistance and wind (docs/game.md §1.8).
pub const PRESETS: [&str; 7] = [
    "small",
    "large",
    "double",
    "double-2ball",
    "small-windy",
    "double-windy",
    "double-2ball-windy",
];

/// How the wind changes from frame to frame (docs/game.md §1.8).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum WindProcess {
    /// Gusts: in each frame, with probability `wind_change`, a new wind is drawn uniformly
    /// (its standard deviation `wind`); otherwise the wind keeps its value.
    #[default]
    Gusts,
    /// A mean-reverting walk: each frame the wind decays by `1 − wind_change` and gets a
    /// uniform kick, so that its stationary standard deviation is `wind`.
    MeanReverting,
}

impl WindProcess {
    fn is_default(&self) -> bool {
        *self == WindProcess::default()
    }
}

/// `wind_change` when a document does not give it.
pub const DEFAULT_WIND_CHANGE: f64 = 0.02;

fn default_wind_change() -> f64 {
    DEFAULT_WIND_CHANGE
}

fn is_default_wind_change(v: &f64) -> bool {
    *v == DEFAULT_WIND_CHANGE
}

fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

/// The parameters of one game (docs/game.md §1.1). Coordinates are pixels, x grows right, y grows
/// down, origin top-left; velocities are pixels per frame.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EnvConfig {
    /// Frame width in px.
    pub width: f64,
    /// Frame height in px; the floor (racket line) is `y = height`.
    pub height: f64,
    /// Number of rackets on the floor (1 = single pong, 2 = double pong).
    pub rackets: usize,
    /// Racket width in px.
    pub racket_width: f64,
    /// Racket speed in px per frame.
    pub racket_speed: f64,
    /// Number of balls (they pass through each other).
    pub balls: usize,
    /// Ball radius in px.
    pub ball_radius: f64,
    /// Inclusive integer range of the initial x-velocity, px per frame.
    pub vx_range: [i64; 2],
    /// Inclusive integer range of the initial upward speed U, px per frame; initial `vy = -U`.
    pub vy_range: [i64; 2],
    /// The episode is truncated after this many hits (all balls together).
    pub hit_cap: u64,
    /// The episode is truncated after this many frames.
    pub max_steps: u64,
    /// Racket friction (docs/game.md §1.8): the share of the hitting racket's move in the frame
    /// added to a hit ball's x-velocity; 0 = off.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub friction: f64,
    /// Air resistance: the share of its velocity a ball loses each frame, in [0, 1); 0 = off.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub air_resistance: f64,
    /// Horizontal wind: the standard deviation of its acceleration, px per frame²; 0 = off.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub wind: f64,
    /// Vertical wind, as `wind`; 0 = off.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub wind_vertical: f64,
    /// How the wind changes.
    #[serde(default, skip_serializing_if = "WindProcess::is_default")]
    pub wind_process: WindProcess,
    /// Per frame: the probability of a new gust, or the mean-reverting walk's decay rate.
    #[serde(
        default = "default_wind_change",
        skip_serializing_if = "is_default_wind_change"
    )]
    pub wind_change: f64,
}

/// A config document: an optional preset and any fields that override it.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct ConfigDoc {
    preset: Option<String>,
    width: Option<f64>,
    height: Option<f64>,
    rackets: Option<usize>,
    racket_width: Option<f64>,
    racket_speed: Option<f64>,
    balls: Option<usize>,
    ball_radius: Option<f64>,
    vx_range: Option<[i64; 2]>,
    vy_range: Option<[i64; 2]>,
    hit_cap: Option<u64>,
    max_steps: Option<u64>,
    friction: Option<f64>,
    air_resistance: Option<f64>,
    wind: Option<f64>,
    wind_vertical: Option<f64>,
    wind_process: Option<WindProcess>,
    wind_change: Option<f64>,
}

/// Why a config was rejected. Every variant names the field (or the preset) at fault.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ConfigError {
    /// A field holds a value docs/game.md §1.1 does not allow.
    #[error("invalid config: {field}: {reason}")]
    Invalid {
        /// The field at fault.
        field: &'static str,
        /// What is wrong with it.
        reason: String,
    },
    /// No preset of that name.
    #[error(
        "unknown preset `{0}` (expected one of: small, large, double, double-2ball, \
         small-windy, double-windy, double-2ball-windy)"
    )]
    UnknownPreset(String),
    /// A complete config (no `preset`) lacks a field.
    #[error("invalid config: missing field `{0}` (give every field, or a `preset` to start from)")]
    Missing(&'static str),
    /// The document does not parse, or a field has the wrong type or an unknown name.
    #[error("invalid config: {0}")]
    Parse(String),
}

fn invalid(field: &'static str, reason: impl fmt::Display) -> ConfigError {
    ConfigError::Invalid {
        field,
        reason: reason.to_string(),
    }
}

impl EnvConfig {
    /// The `small` preset (thesis table 3.1): 380×180 px, racket 50 px at 10 px/frame.
    pub fn small() -> Self {
        EnvConfig {
            width: 380.0,
            height: 180.0,
            rackets: 1,
            racket_width: 50.0,
            racket_speed: 10.0,
            balls: 1,
            ball_radius: 5.0,
            vx_range: [-5, 5],
            vy_range: [1, 5],
            hit_cap: 15,
            max_steps: 100_000,
            friction: 0.0,
            air_resistance: 0.0,
            wind: 0.0,
            wind_vertical: 0.0,
            wind_process: WindProcess::Gusts,
            wind_change: DEFAULT_WIND_CHANGE,
        }
    }

    /// The `large` preset (thesis table 3.1): 1000×800 px, racket 120 px at 10 px/frame.
    pub fn large() -> Self {
        EnvConfig {
            width: 1000.0,
            height: 800.0,
            racket_width: 120.0,
            ..Self::small()
        }
    }

    /// The `double` preset: `small` with two rackets on a 480 px wide floor.
    pub fn double() -> Self {
        EnvConfig {
            rackets: 2,
            width: 480.0,
            ..Self::small()
        }
    }

    /// The `double-2ball` preset: `double` with two balls.
    pub fn double_2ball() -> Self {
        EnvConfig {
            balls: 2,
            ..Self::double()
        }
    }

    /// `self` with the `-windy` presets' physics (docs/game.md §1.8): racket friction 0.5, air
    /// resistance 0.0005 a frame, gusts of horizontal and vertical wind with standard deviation
    /// 0.2 px/frame², a new gust every 20 frames on average.
    pub fn windy(self) -> Self {
        EnvConfig {
            friction: 0.5,
            air_resistance: 0.0005,
            wind: 0.2,
            wind_vertical: 0.2,
            wind_process: WindProcess::Gusts,
            wind_change: 0.05,
            ..self
        }
    }

    /// Whether every physics option of docs/game.md §1.8 is off: the game of §1.4 exactly.
    pub fn is_plain(&self) -> bool {
        self.friction == 0.0 && self.air_resistance == 0.0 && !self.is_windy()
    }

    /// Whether the game has wind, so that its episodes are random beyond their start.
    pub fn is_windy(&self) -> bool {
        self.wind > 0.0 || self.wind_vertical > 0.0
    }

    /// The preset of that name (see [`PRESETS`]).
    pub fn preset(name: &str) -> Result<Self, ConfigError> {
        match name {
            "small" => Ok(Self::small()),
            "large" => Ok(Self::large()),
            "double" => Ok(Self::double()),
            "double-2ball" => Ok(Self::double_2ball()),
            "small-windy" => Ok(Self::small().windy()),
            "double-windy" => Ok(Self::double().windy()),
            "double-2ball-windy" => Ok(Self::double_2ball().windy()),
            other => Err(ConfigError::UnknownPreset(fold_line(other))),
        }
    }

    /// Parses a JSON config document (complete, or a `preset` with overrides) and validates it.
    pub fn from_json_str(text: &str) -> Result<Self, ConfigError> {
        let mut de = serde_json::Deserializer::from_str(text);
        let doc: ConfigDoc = serde_path_to_error::deserialize(&mut de).map_err(path_error)?;
        de.end().map_err(|e| ConfigError::Parse(one_line(&e)))?;
        Self::from_doc(doc)
    }

    /// Builds a config from an already parsed JSON value (as inside `simulate`'s input).
    pub fn from_json_value(value: serde_json::Value) -> Result<Self, ConfigError> {
        let doc: ConfigDoc = serde_path_to_error::deserialize(value).map_err(path_error)?;
        Self::from_doc(doc)
    }

    /// Parses a TOML config document (complete, or a `preset` with overrides) and validates it.
    pub fn from_toml_str(text: &str) -> Result<Self, ConfigError> {
        let de = toml::Deserializer::parse(text).map_err(|e| ConfigError::Parse(one_line(&e)))?;
        let doc: ConfigDoc = serde_path_to_error::deserialize(de).map_err(path_error)?;
        Self::from_doc(doc)
    }

    /// Resolves a `--env` argument: a preset name, or the path of a `.toml` or `.json` file.
    pub fn from_arg(arg: &str) -> Result<Self, ConfigError> {
        if PRESETS.contains(&arg) {
            return Self::preset(arg);
        }
        let path = Path::new(arg);
        let is_file_like = arg.ends_with(".toml") || arg.ends_with(".json") || path.exists();
        if !is_file_like {
            return Err(ConfigError::UnknownPreset(fold_line(arg)));
        }
        let text = std::fs::read_to_string(path)
            .map_err(|e| ConfigError::Parse(format!("{arg}: cannot read: {e}")))?;
        let parsed = if arg.ends_with(".json") {
            Self::from_json_str(&text)
        } else {
            Self::from_toml_str(&text)
        };
        parsed.map_err(|e| match e {
            ConfigError::Parse(m) => ConfigError::Parse(format!("{arg}: {m}")),
            ConfigError::Invalid { field, reason } => ConfigError::Invalid {
                field,
                reason: format!("{reason} (in {arg})"),
            },
            other => other,
        })
    }

    fn from_doc(doc: ConfigDoc) -> Result<Self, ConfigError> {
        let base = match &doc.preset {
            Some(name) => Some(Self::preset(name)?),
            None => None,
        };
        macro_rules! field {
            ($name:ident) => {
                match (doc.$name, &base) {
                    (Some(v), _) => v,
                    (None, Some(b)) => b.$name.clone(),
                    (None, None) => return Err(ConfigError::Missing(stringify!($name))),
                }
            };
        }
        // The physics options may be left out of a complete document (they are off).
        macro_rules! optional {
            ($name:ident, $off:expr) => {
                match (doc.$name, &base) {
                    (Some(v), _) => v,
                    (None, Some(b)) => b.$name,
                    (None, None) => $off,
                }
            };
        }
        let cfg = EnvConfig {
            width: field!(width),
            height: field!(height),
            rackets: field!(rackets),
            racket_width: field!(racket_width),
            racket_speed: field!(racket_speed),
            balls: field!(balls),
            ball_radius: field!(ball_radius),
            vx_range: field!(vx_range),
            vy_range: field!(vy_range),
            hit_cap: field!(hit_cap),
            max_steps: field!(max_steps),
            friction: optional!(friction, 0.0),
            air_resistance: optional!(air_resistance, 0.0),
            wind: optional!(wind, 0.0),
            wind_vertical: optional!(wind_vertical, 0.0),
            wind_process: optional!(wind_process, WindProcess::Gusts),
            wind_change: optional!(wind_change, DEFAULT_WIND_CHANGE),
        };
        cfg.validate()?;
        Ok(cfg)
    }

    /// Initial centre of racket `i` (docs/game.md §1.2): rackets evenly spaced, `c_i = W·(i+1)/(m+1)`.
    pub fn initial_racket(&self, i: usize) -> f64 {
        self.width * (i + 1) as f64 / (self.rackets + 1) as f64
    }

    /// Largest |vx| a ball can have, px per frame: the largest it can start with, plus what
    /// friction can add at a hit (docs/game.md §1.8). Velocities are clamped to it.
    pub fn vx_limit(&self) -> f64 {
        self.max_abs_vx() + self.friction * self.racket_speed
    }

    /// Largest |vx| a ball can start with, px per frame.
    pub fn max_abs_vx(&self) -> f64 {
        self.vx_range[0]
            .unsigned_abs()
            .max(self.vx_range[1].unsigned_abs()) as f64
    }

    /// Largest |vy| a ball can start with, px per frame.
    pub fn max_abs_vy(&self) -> f64 {
        self.vy_range[0]
            .unsigned_abs()
            .max(self.vy_range[1].unsigned_abs()) as f64
    }

    /// Checks every rule of docs/game.md §1.1; the error names the field at fault. (One check
    /// after another, in the order of that list: long, but flat.)
    pub fn validate(&self) -> Result<(), ConfigError> {
        let finite_positive = |field: &'static str, v: f64| -> Result<(), ConfigError> {
            if !v.is_finite() {
                Err(invalid(field, format!("must be finite, got {v}")))
            } else if v <= 0.0 {
                Err(invalid(field, format!("must be positive, got {v}")))
            } else {
                Ok(())
            }
        };
        finite_positive("width", self.width)?;
        finite_positive("height", self.height)?;
        finite_positive("racket_width", self.racket_width)?;
        finite_positive("racket_speed", self.racket_speed)?;
        finite_positive("ball_radius", self.ball_radius)?;
        let count = |field: &'static str, n: usize, max: usize| -> Result<(), ConfigError> {
            match n {
                0 => Err(invalid(field, "must be at least 1")),
                n if n > max => Err(invalid(
                    field,
                    format!("at most {max} are supported, got {n}"),
                )),
                _ => Ok(()),
            }
        };
        count("rackets", self.rackets, MAX_RACKETS)?;
        count("balls", self.balls, MAX_BALLS)?;
        if self.hit_cap == 0 {
            return Err(invalid("hit_cap", "must be positive"));
        }
        if self.max_steps == 0 {
            return Err(invalid("max_steps", "must be positive"));
        }
        let r = self.ball_radius;
        if self.width <= 2.0 * r {
            return Err(invalid(
                "width",
                format!("must exceed 2·ball_radius = {}", 2.0 * r),
            ));
        }
        if self.height <= 2.0 * r {
            return Err(invalid(
                "height",
                format!("must exceed 2·ball_radius = {}", 2.0 * r),
            ));
        }
        if self.rackets as f64 * self.racket_width > self.width {
            return Err(invalid(
                "racket_width",
                format!(
                    "{} rackets of {} px do not fit in width {}",
                    self.rackets, self.racket_width, self.width
                ),
            ));
        }
        for i in 1..self.rackets {
            let gap = self.initial_racket(i) - self.initial_racket(i - 1);
            if gap < self.racket_width {
                return Err(invalid(
                    "racket_width",
                    format!(
                        "initial rackets {} and {} overlap ({gap} px apart, racket_width {})",
                        i - 1,
                        i,
                        self.racket_width
                    ),
                ));
            }
        }
        for (field, range) in [("vx_range", self.vx_range), ("vy_range", self.vy_range)] {
            if range[0] > range[1] {
                return Err(invalid(
                    field,
                    format!("inverted range [{}, {}]", range[0], range[1]),
                ));
            }
        }
        if self.vy_range[0] < 1 {
            return Err(invalid(
                "vy_range",
                format!(
                    "upward speeds must be at least 1 (every ball starts moving up), got [{}, {}]",
                    self.vy_range[0], self.vy_range[1]
                ),
            ));
        }
        if r.ceil() > (self.width - r).floor() {
            return Err(invalid(
                "width",
                "leaves no integer x in [ball_radius, width − ball_radius] to start a ball at",
            ));
        }
        if r.ceil() > (self.height / 2.0).floor() {
            return Err(invalid(
                "height",
                "leaves no integer y in [ball_radius, height/2] to start a ball at",
            ));
        }
        self.validate_physics()?;
        let inner_w = self.width - 2.0 * r;
        let inner_h = self.height - 2.0 * r;
        for (field, bound) in [
            ("vx_range", self.vx_limit()),
            ("vy_range", self.max_abs_vy()),
        ] {
            if bound >= inner_w || bound >= inner_h {
                return Err(invalid(
                    field,
                    format!(
                        "speed bound {bound} must be below width − 2·ball_radius = {inner_w} \
                         and height − 2·ball_radius = {inner_h}"
                    ),
                ));
            }
        }
        Ok(())
    }

    /// The rules of docs/game.md §1.8 for the physics options.
    fn validate_physics(&self) -> Result<(), ConfigError> {
        let share = |field: &'static str, v: f64, top_open: bool| -> Result<(), ConfigError> {
            let ok = v.is_finite() && v >= 0.0 && if top_open { v < 1.0 } else { v <= 1.0 };
            if ok {
                Ok(())
            } else {
                let range = if top_open { "[0, 1)" } else { "[0, 1]" };
                Err(invalid(field, format!("must be in {range}, got {v}")))
            }
        };
        share("friction", self.friction, false)?;
        share("air_resistance", self.air_resistance, true)?;
        for (field, v) in [("wind", self.wind), ("wind_vertical", self.wind_vertical)] {
            if !v.is_finite() || v < 0.0 {
                return Err(invalid(field, format!("must be finite and ≥ 0, got {v}")));
            }
        }
        if !(self.wind_change.is_finite() && self.wind_change > 0.0 && self.wind_change <= 1.0) {
            return Err(invalid(
                "wind_change",
                format!("must be in (0, 1], got {}", self.wind_change),
            ));
        }
        Ok(())
    }
}

pub(crate) fn path_error<E: fmt::Display>(e: serde_path_to_error::Error<E>) -> ConfigError {
    let path = fold_line(&e.path().to_string());
    let inner = one_line(e.inner());
    if path == "?" || path == "." {
        ConfigError::Parse(inner)
    } else {
        ConfigError::Parse(format!("{path}: {inner}"))
    }
}

/// A parser's error text on one line (the `toml` crate's messages span several, and quote the
/// offending line, which may be very long: each quoted line is cut to [`QUOTE`] characters).
pub(crate) fn one_line(e: &impl fmt::Display) -> String {
    let cut: Vec<String> = e
        .to_string()
        .lines()
        .map(|l| match l.char_indices().nth(QUOTE) {
            Some((i, _)) => format!("{}…", &l[..i]),
            None => l.to_string(),
        })
        .collect();
    fold_line(&cut.join("\n"))
}

/// Text folded onto one line: its lines trimmed and joined by spaces (blank ones and the `|`
/// gutters of parser messages dropped), and any control character left written as `\u{…}`.
/// Error messages that quote what a user gave go through it, so that they stay one line
/// whatever the input holds.
pub fn fold_line(text: &str) -> String {
    let joined = text
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && *l != "|")
        .collect::<Vec<_>>()
        .join(" ");
    let mut out = String::with_capacity(joined.len());
    for c in joined.chars() {
        if c.is_control() {
            out.extend(c.escape_unicode());
        } else {
            out.push(c);
        }
    }
    out
}

/// The most characters of one line of a parser's message that an error quotes.
const QUOTE: usize = 120;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_are_valid_and_match_spec() {
        for name in PRESETS {
            EnvConfig::preset(name).unwrap().validate().unwrap();
        }
        let d = EnvConfig::double_2ball();
        assert_eq!((d.width, d.rackets, d.balls), (480.0, 2, 2));
        assert_eq!(EnvConfig::large().racket_width, 120.0);
    }

    #[test]
    fn preset_with_overrides() {
        let c = EnvConfig::from_toml_str("preset = \"small\"\nracket_speed = 6\n").unwrap();
        assert_eq!(c.racket_speed, 6.0);
        assert_eq!(c.width, 380.0);
        let j = EnvConfig::from_json_str(r#"{"preset": "double", "balls": 3}"#).unwrap();
        assert_eq!((j.rackets, j.balls), (2, 3));
    }

    #[test]
    fn complete_document_round_trips() {
        let text = serde_json::to_string(&EnvConfig::large()).unwrap();
        assert_eq!(EnvConfig::from_json_str(&text).unwrap(), EnvConfig::large());
        let toml_text = toml::to_string(&EnvConfig::double()).unwrap();
        assert_eq!(
            EnvConfig::from_toml_str(&toml_text).unwrap(),
            EnvConfig::double()
        );
    }

    fn err_of(json: &str) -> String {
        EnvConfig::from_json_str(json).unwrap_err().to_string()
    }

    #[test]
    fn errors_name_the_field() {
        let cases = [
            (r#"{"preset":"small","width":0}"#, "width"),
            (r#"{"preset":"small","height":-1}"#, "height"),
            (r#"{"preset":"small","racket_speed":0}"#, "racket_speed"),
            (r#"{"preset":"small","ball_radius":200}"#, "width"),
            (r#"{"preset":"small","rackets":0}"#, "rackets"),
            (r#"{"preset":"small","balls":0}"#, "balls"),
            (r#"{"preset":"small","rackets":9}"#, "rackets"),
            (
                r#"{"preset":"small","rackets":4,"racket_width":100}"#,
                "racket_width",
            ),
            (r#"{"preset":"double","racket_width":170}"#, "racket_width"),
            (r#"{"preset":"small","vx_range":[3,-3]}"#, "vx_range"),
            (r#"{"preset":"small","vy_range":[5,1]}"#, "vy_range"),
            (r#"{"preset":"small","vy_range":[0,3]}"#, "vy_range"),
            (r#"{"preset":"small","vx_range":[-170,5]}"#, "vx_range"),
            (r#"{"preset":"small","vy_range":[1,170]}"#, "vy_range"),
            (r#"{"preset":"small","hit_cap":0}"#, "hit_cap"),
            (r#"{"preset":"small","wdth":3}"#, "wdth"),
            (r#"{"preset":"small","width":"wide"}"#, "width"),
            (r#"{"preset":"small","vx_range":[1]}"#, "vx_range"),
            (r#"{"preset":"tiny"}"#, "tiny"),
            (r#"{"width":380}"#, "height"),
        ];
        for (json, field) in cases {
            let msg = err_of(json);
            assert!(msg.contains(field), "{json}: `{msg}` does not name {field}");
            assert!(!msg.contains('\n'), "{json}: message spans lines: {msg}");
        }
    }

    #[test]
    fn toml_nan_and_inf_are_rejected() {
        for (doc, field) in [
            ("preset = 'small'\nwidth = nan\n", "width"),
            ("preset = 'small'\nracket_speed = inf\n", "racket_speed"),
        ] {
            let msg = EnvConfig::from_toml_str(doc).unwrap_err().to_string();
            assert!(msg.contains(field) && msg.contains("finite"), "{msg}");
        }
        let msg = EnvConfig::from_toml_str("width = = 3")
            .unwrap_err()
            .to_string();
        assert!(!msg.contains('\n'), "{msg}");
        // A parser killer: deep nesting fails cleanly, its quoted line cut short.
        let deep = format!("preset = 'small'\nwidth = {}", "[".repeat(20_000));
        let msg = EnvConfig::from_toml_str(&deep).unwrap_err().to_string();
        assert!(msg.len() < 1000 && !msg.contains('\n'), "{}", msg.len());
        let deep = format!("{{\"preset\": \"small\", \"width\": {}", "[".repeat(20_000));
        assert!(EnvConfig::from_json_str(&deep).is_err());
        // Names with line breaks in them (escaped in JSON and TOML) are quoted on one line.
        for doc in [
            r#"{"preset": "a\nb"}"#,
            r#"{"preset": "small", "wi\ndth": 1}"#,
        ] {
            let msg = EnvConfig::from_json_str(doc).unwrap_err().to_string();
            assert!(!msg.contains('\n'), "{msg}");
        }
        let msg = EnvConfig::from_toml_str("preset = 'small'\n\"wi\\ndth\" = 1\n")
            .unwrap_err()
            .to_string();
        assert!(!msg.contains('\n'), "{msg}");
    }
}
