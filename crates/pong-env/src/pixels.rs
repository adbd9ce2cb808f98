//! Pixel observations (docs/game.md §1.9): the picture of [`crate::render`] without its
//! counters, in grey levels, shrunk by an integer factor and stacked over the last frames
//! (velocity is not visible in one frame), channels first: `[stack, height, width]` bytes, as
//! PyTorch and Stable-Baselines3 expect. Rendering reuses one canvas and writes into the
//! caller's buffer, so stepping allocates nothing; only the blocks that the rackets and balls
//! touch are computed afresh each frame, the rest is the still picture's, shrunk once.

use crate::render::{Canvas, PixelBox, BACKGROUND, BALL, FLOOR, RACKET, TEXT, WALL};
use crate::{Game, State, MAX_BALLS, MAX_RACKETS};
use std::fmt;

/// The grey level of each palette index of [`crate::render`]: far apart, so that a shrunk
/// picture still tells the ball, the rackets, the walls and the floor zone apart.
pub const GREY: [u8; 6] = {
    let mut g = [0u8; 6];
    g[BACKGROUND as usize] = 0;
    g[WALL as usize] = 64;
    g[FLOOR as usize] = 96;
    g[RACKET as usize] = 160;
    g[BALL as usize] = 255;
    g[TEXT as usize] = 0;
    g
};

/// The largest shrink factor and stack depth accepted.
pub const MAX_SCALE: usize = 16;
/// See [`MAX_SCALE`].
pub const MAX_STACK: usize = 16;

/// How pixel observations are made: `scale` (each observation pixel is the rounded mean of a
/// `scale × scale` block of the picture) and `stack` (frames, oldest first).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PixelConfig {
    /// The shrink factor (≥ 1).
    pub scale: usize,
    /// Frames stacked (≥ 1).
    pub stack: usize,
}

impl Default for PixelConfig {
    /// Shrunk by 4, the last 4 frames (as Atari agents see the screen).
    fn default() -> Self {
        PixelConfig { scale: 4, stack: 4 }
    }
}

/// A bad [`PixelConfig`], or a bad `pixels[:scale=S,stack=K]` text.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PixelError(pub String);

impl fmt::Display for PixelError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for PixelError {}

impl PixelConfig {
    /// Checks both settings.
    pub fn validate(&self) -> Result<(), PixelError> {
        for (name, v, max) in [
            ("scale", self.scale, MAX_SCALE),
            ("stack", self.stack, MAX_STACK),
        ] {
            if v == 0 || v > max {
                return Err(PixelError(format!(
                    "pixels: {name} must be between 1 and {max}, got {v}"
                )));
            }
        }
        Ok(())
    }

    /// Reads `pixels`, `pixels:scale=S`, `pixels:stack=K` or `pixels:scale=S,stack=K`.
    pub fn parse(text: &str) -> Result<Self, PixelError> {
        let bad = |why: String| PixelError(format!("`{}`: {why}", crate::fold_line(text)));
        let (name, rest) = match text.split_once(':') {
            Some((n, r)) => (n.trim(), Some(r)),
            None => (text.trim(), None),
        };
        if name != "pixels" {
            return Err(bad("expected pixels[:scale=S,stack=K]".into()));
        }
        let mut c = PixelConfig::default();
        let mut seen = [false; 2];
        for item in rest.into_iter().flat_map(|r| r.split(',')) {
            let (k, v) = item
                .split_once('=')
                .ok_or_else(|| bad(format!("option `{item}` is not key=value")))?;
            let (slot, i) = match k.trim() {
                "scale" => (&mut c.scale, 0),
                "stack" => (&mut c.stack, 1),
                other => {
                    return Err(bad(format!(
                        "unknown option `{other}` (expected scale, stack)"
                    )))
                }
            };
            if std::mem::replace(&mut seen[i], true) {
                return Err(bad(format!("option `{}` given twice", k.trim())));
            }
            *slot = v
                .trim()
                .parse()
                .map_err(|_| bad(format!("`{}`: expected a whole number", item.trim())))?;
        }
        c.validate().map_err(|e| bad(e.0))?;
        Ok(c)
    }
}

impl fmt::Display for PixelConfig {
    /// `pixels:scale=S,stack=K`, which [`PixelConfig::parse`] reads back.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "pixels:scale={},stack={}", self.scale, self.stack)
    }
}

/// Renders pixel observations of one game: one frame into a slice, or a frame pushed onto a
/// stack held in the caller's buffer.
#[derive(Clone, Debug)]
pub struct PixelRenderer {
    /// The still picture with the moving things drawn over it, then wiped off again.
    canvas: Canvas,
    /// The still picture (background, walls, floor zone).
    still: Canvas,
    /// The still picture shrunk: every frame starts from it.
    base: Vec<u8>,
    cfg: PixelConfig,
    height: usize,
    width: usize,
}

impl PixelRenderer {
    /// A renderer for `game` (checks `cfg`).
    pub fn new(game: &Game, cfg: PixelConfig) -> Result<Self, PixelError> {
        cfg.validate()?;
        let mut canvas = Canvas::new(game);
        canvas.draw_still(game);
        let (height, width) = (canvas.height() / cfg.scale, canvas.width() / cfg.scale);
        if height == 0 || width == 0 {
            return Err(PixelError(format!(
                "pixels: scale {} leaves nothing of a {}×{} picture",
                cfg.scale,
                canvas.width(),
                canvas.height()
            )));
        }
        let mut r = PixelRenderer {
            still: canvas.clone(),
            canvas,
            base: vec![0; height * width],
            cfg,
            height,
            width,
        };
        let mut base = vec![0; height * width];
        for (y, row) in base.chunks_exact_mut(width).enumerate() {
            for (x, o) in row.iter_mut().enumerate() {
                *o = r.block(y, x);
            }
        }
        r.base = base;
        Ok(r)
    }

    /// Observation pixel `(y, x)` of what the canvas holds: its block's rounded mean grey.
    #[inline]
    fn block(&self, y: usize, x: usize) -> u8 {
        let (k, w) = (self.cfg.scale, self.canvas.width());
        let (n, pixels) = ((k * k) as u32, self.canvas.pixels());
        let mut sum = 0u32;
        for yy in y * k..(y + 1) * k {
            let line = &pixels[yy * w + x * k..yy * w + (x + 1) * k];
            sum += line.iter().map(|&i| GREY[i as usize] as u32).sum::<u32>();
        }
        ((sum + n / 2) / n) as u8
    }

    /// Its settings.
    pub fn config(&self) -> PixelConfig {
        self.cfg
    }

    /// The observation's shape, `[stack, height, width]`.
    pub fn shape(&self) -> [usize; 3] {
        [self.cfg.stack, self.height, self.width]
    }

    /// Bytes of one frame, `height · width`.
    pub fn frame_len(&self) -> usize {
        self.height * self.width
    }

    /// Bytes of one observation, `stack · height · width`.
    pub fn len(&self) -> usize {
        self.cfg.stack * self.frame_len()
    }

    /// Never: an observation has at least one pixel.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// One frame of `s` into `out` (length [`PixelRenderer::frame_len`]): every pixel the
    /// rounded mean grey level of its `scale × scale` block of the picture.
    pub fn frame(&mut self, game: &Game, s: &State, out: &mut [u8]) {
        out.copy_from_slice(&self.base);
        let mut boxes = [PixelBox::default(); MAX_RACKETS + MAX_BALLS];
        let mut n = 0;
        self.canvas.draw_moving(game, s, &mut |b| {
            boxes[n] = b;
            n += 1;
        });
        let k = self.cfg.scale;
        for b in &boxes[..n] {
            let rows = b.y0 / k..b.y1.div_ceil(k).min(self.height);
            let cols = b.x0 / k..b.x1.div_ceil(k).min(self.width);
            for y in rows {
                for x in cols.clone() {
                    out[y * self.width + x] = self.block(y, x);
                }
            }
        }
        for b in &boxes[..n] {
            self.canvas.restore(&self.still, *b);
        }
    }

    /// Starts a stack in `obs` (length [`PixelRenderer::len`]) from `s`: every frame of it is
    /// `s`'s (what came before an episode's start is not known).
    pub fn reset(&mut self, game: &Game, s: &State, obs: &mut [u8]) {
        let f = self.frame_len();
        self.frame(game, s, &mut obs[..f]);
        for k in 1..self.cfg.stack {
            obs.copy_within(..f, k * f);
        }
    }

    /// Pushes `s`'s frame onto the stack in `obs`: the oldest frame leaves, the newest is last.
    pub fn push(&mut self, game: &Game, s: &State, obs: &mut [u8]) {
        let f = self.frame_len();
        obs.copy_within(f.., 0);
        let last = obs.len() - f;
        self.frame(game, s, &mut obs[last..]);
    }

    /// The stack of a lone state `s` into `obs`, for a value net that values states (a search's
    /// leaves have no screen history): frame `K − 1 − j` shows the balls `j` frames back along
    /// their present velocities (held inside the box), the rackets where they are. Over frames
    /// without a bounce, hit or gust this is the stack the screen showed (docs/game.md §1.9).
    pub fn state_stack(&mut self, game: &Game, s: &State, obs: &mut [u8]) {
        let (f, k) = (self.frame_len(), self.cfg.stack);
        let cfg = game.config();
        let mut back = *s;
        for j in 0..k {
            for (b, now) in back.balls[..game.n_balls()]
                .iter_mut()
                .zip(&s.balls[..game.n_balls()])
            {
                b.x = (now.x - j as f64 * now.vx).clamp(0.0, cfg.width);
                b.y = (now.y - j as f64 * now.vy).clamp(0.0, cfg.height);
            }
            let at = (k - 1 - j) * f;
            self.frame(game, &back, &mut obs[at..at + f]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{EnvConfig, PRESETS};
    use rand::{RngExt, SeedableRng};

    /// The picture [`Canvas::draw_scene`] draws, in grey levels and shrunk block by block the
    /// plain way: what a pixel observation must equal.
    fn shrunk_by_hand(game: &Game, s: &State, scale: usize) -> Vec<u8> {
        let mut c = Canvas::new(game);
        c.draw_scene(game, s);
        let (w, h) = (c.width() / scale, c.height() / scale);
        let mut out = Vec::new();
        for y in 0..h {
            for x in 0..w {
                let mut sum = 0.0f64;
                for dy in 0..scale {
                    for dx in 0..scale {
                        let i = c.pixels()[(y * scale + dy) * c.width() + x * scale + dx];
                        sum += GREY[i as usize] as f64;
                    }
                }
                out.push((sum / (scale * scale) as f64 + 0.5).floor() as u8);
            }
        }
        out
    }

    #[test]
    fn frames_equal_the_drawing_shrunk_on_random_states_of_every_preset() {
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(3);
        for name in PRESETS {
            let game = Game::new(EnvConfig::preset(name).unwrap()).unwrap();
            let (lo, hi) = game.racket_bounds();
            let cfg = game.config().clone();
            for scale in [1, 2, 3, 4, 5] {
                let mut r = PixelRenderer::new(&game, PixelConfig { scale, stack: 1 }).unwrap();
                let mut out = vec![0u8; r.frame_len()];
                for seed in 0..8 {
                    let mut s = game.reset(seed);
                    for c in s.rackets[..game.n_rackets()].iter_mut() {
                        *c = rng.random_range(lo..=hi);
                    }
                    for b in s.balls[..game.n_balls()].iter_mut() {
                        b.x = rng.random_range(0.0..cfg.width);
                        b.y = rng.random_range(0.0..cfg.height + 8.0);
                    }
                    r.frame(&game, &s, &mut out);
                    assert_eq!(
                        out,
                        shrunk_by_hand(&game, &s, scale),
                        "{name} scale {scale}"
                    );
                }
            }
        }
    }

    #[test]
    fn the_ball_shows_and_the_counters_do_not() {
        let game = Game::new(EnvConfig::small()).unwrap();
        let mut r = PixelRenderer::new(&game, PixelConfig { scale: 1, stack: 1 }).unwrap();
        assert_eq!(r.shape(), [1, 184, 380]);
        let mut s = game.reset(0);
        s.balls[0].x = 300.0;
        s.balls[0].y = 50.0;
        s.hits = 88;
        let mut out = vec![0u8; r.len()];
        r.frame(&game, &s, &mut out);
        assert_eq!(out[50 * 380 + 300], GREY[BALL as usize]);
        // The hit counter's place, top left inside the walls, stays background.
        assert!(out[4 * 380 + 4..4 * 380 + 40].iter().all(|&p| p == 0));
    }

    #[test]
    fn a_stack_keeps_the_last_frames_oldest_first() {
        let game = Game::new(EnvConfig::small()).unwrap();
        let mut r = PixelRenderer::new(&game, PixelConfig { scale: 4, stack: 3 }).unwrap();
        assert_eq!(r.shape(), [3, 46, 95]);
        let f = r.frame_len();
        let mut env = crate::Env::new(EnvConfig::small()).unwrap();
        let mut obs = vec![0u8; r.len()];
        let mut frames = Vec::new();
        let s = *env.reset(5);
        r.reset(&game, &s, &mut obs);
        let mut one = vec![0u8; f];
        r.frame(&game, &s, &mut one);
        frames.push(one.clone());
        assert!(obs.chunks(f).all(|c| c == one));
        for _ in 0..5 {
            env.step(0);
            r.push(&game, &env.state, &mut obs);
            r.frame(&game, &env.state, &mut one);
            frames.push(one.clone());
        }
        let n = frames.len();
        for k in 0..3 {
            assert_eq!(
                &obs[k * f..(k + 1) * f],
                &frames[n - 3 + k][..],
                "frame {k}"
            );
        }
        assert_ne!(frames[n - 1], frames[n - 2], "the ball moved");
    }

    #[test]
    fn a_lone_states_stack_is_the_screens_while_the_ball_flies_straight() {
        let game = Game::new(EnvConfig::small()).unwrap();
        let mut r = PixelRenderer::new(&game, PixelConfig { scale: 4, stack: 4 }).unwrap();
        let mut env = crate::Env::new(EnvConfig::small()).unwrap();
        let mut seen = vec![0u8; r.len()];
        let mut lone = vec![0u8; r.len()];
        let s = *env.reset(11);
        r.reset(&game, &s, &mut seen);
        let (mut straight, mut checked) = (0, 0);
        for _ in 0..60 {
            let before = env.state.balls[0];
            env.step(1);
            r.push(&game, &env.state, &mut seen);
            let b = env.state.balls[0];
            // Equal only while the last frames were a straight flight at one velocity.
            if (b.vx, b.vy) == (before.vx, before.vy) {
                straight += 1;
            } else {
                straight = 0;
            }
            r.state_stack(&game, &env.state, &mut lone);
            if straight >= 3 {
                assert_eq!(lone, seen, "step {}", env.state.steps);
                checked += 1;
            }
        }
        assert!(checked > 30, "only {checked} straight stretches");
        r.state_stack(&game, &env.state, &mut lone);
        let f = r.frame_len();
        let mut one = vec![0u8; f];
        r.frame(&game, &env.state, &mut one);
        assert_eq!(&lone[3 * f..], &one[..], "the newest frame is the state's");
    }

    #[test]
    fn settings_read_back_and_bad_ones_say_why() {
        let c = PixelConfig::parse("pixels:scale=2,stack=3").unwrap();
        assert_eq!(c, PixelConfig { scale: 2, stack: 3 });
        assert_eq!(PixelConfig::parse(&c.to_string()).unwrap(), c);
        assert_eq!(
            PixelConfig::parse("pixels").unwrap(),
            PixelConfig::default()
        );
        for bad in [
            "pixel",
            "pixels:scale=0",
            "pixels:stack=17",
            "pixels:size=2",
            "pixels:scale=2,scale=3",
            "pixels:scale=two",
            "pixels:scale",
        ] {
            assert!(PixelConfig::parse(bad).is_err(), "{bad}");
        }
        let game = Game::new(EnvConfig::small()).unwrap();
        assert!(PixelRenderer::new(
            &game,
            PixelConfig {
                scale: 16,
                stack: 1
            }
        )
        .is_ok());
    }
}
