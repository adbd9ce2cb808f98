//! `pongsearch render` (SPEC §6): a few hundred frames of an agent's play as an animated GIF.
//!
//! Each frame is drawn straight into an indexed image with a fixed palette (no colour
//! quantisation): the box, the red floor zone where a ball that reaches it is lost, the
//! rackets, the balls, and a hit counter in a small bitmap font. When an episode ends before the
//! last frame, the next one starts (seed + 1) and the counter shows which episode is playing.

use crate::cli::{bad, load_env, RenderArgs};
use pong_agents::io::write_atomic;
use pong_agents::{Agent, AgentSpec};
use pong_env::{Game, State};
use std::path::Path;

const BACKGROUND: u8 = 0;
const WALL: u8 = 1;
const FLOOR: u8 = 2;
const RACKET: u8 = 3;
const BALL: u8 = 4;
const TEXT: u8 = 5;
const PALETTE: [u8; 18] = [
    245, 245, 240, // background
    90, 90, 90, // walls
    214, 39, 40, // red floor zone
    31, 119, 180, // rackets
    20, 20, 20, // balls
    60, 60, 60, // text
];

/// Widest picture drawn; larger boxes are scaled down.
const MAX_WIDTH: f64 = 480.0;
/// Height of the red floor zone and of a racket, in pixels of the picture.
const FLOOR_PX: usize = 4;
const RACKET_PX: usize = 6;

/// 3×5 glyphs, one row per `u8` (the low 3 bits, most significant bit on the left).
fn glyph(c: char) -> [u8; 5] {
    match c {
        '0' => [7, 5, 5, 5, 7],
        '1' => [2, 6, 2, 2, 7],
        '2' => [7, 1, 7, 4, 7],
        '3' => [7, 1, 7, 1, 7],
        '4' => [5, 5, 7, 1, 1],
        '5' => [7, 4, 7, 1, 7],
        '6' => [7, 4, 7, 5, 7],
        '7' => [7, 1, 1, 1, 1],
        '8' => [7, 5, 7, 5, 7],
        '9' => [7, 5, 7, 1, 7],
        'H' => [5, 5, 7, 5, 5],
        'I' => [7, 2, 2, 2, 7],
        'T' => [7, 2, 2, 2, 2],
        'S' => [7, 4, 7, 1, 7],
        'E' => [7, 4, 7, 4, 7],
        'P' => [7, 5, 7, 4, 4],
        ':' => [0, 2, 0, 2, 0],
        _ => [0; 5],
    }
}

/// One picture of the game, in palette indices.
struct Canvas {
    width: usize,
    height: usize,
    scale: f64,
    pixels: Vec<u8>,
}

impl Canvas {
    fn new(game: &Game) -> Self {
        let cfg = game.config();
        let scale = (MAX_WIDTH / cfg.width).min(1.0);
        let width = (cfg.width * scale).round().max(8.0) as usize;
        let height = (cfg.height * scale).round().max(8.0) as usize + FLOOR_PX;
        Canvas {
            width,
            height,
            scale,
            pixels: vec![BACKGROUND; width * height],
        }
    }

    fn rect(&mut self, x0: f64, y0: f64, x1: f64, y1: f64, color: u8) {
        let clamp = |v: f64, hi: usize| (v.max(0.0) as usize).min(hi);
        let (x0, x1) = (clamp(x0, self.width), clamp(x1.ceil(), self.width));
        let (y0, y1) = (clamp(y0, self.height), clamp(y1.ceil(), self.height));
        for y in y0..y1 {
            self.pixels[y * self.width + x0..y * self.width + x1].fill(color);
        }
    }

    fn disc(&mut self, cx: f64, cy: f64, r: f64, color: u8) {
        let r = r.max(1.5);
        let y0 = (cy - r).floor().max(0.0) as usize;
        let y1 = ((cy + r).ceil() as usize).min(self.height);
        for y in y0..y1 {
            let dy = y as f64 + 0.5 - cy;
            let half = (r * r - dy * dy).max(0.0).sqrt();
            self.rect(cx - half, y as f64, cx + half, y as f64 + 1.0, color);
        }
    }

    fn text(&mut self, x: usize, y: usize, text: &str, size: usize) {
        for (i, c) in text.chars().enumerate() {
            let rows = glyph(c);
            for (r, bits) in rows.iter().enumerate() {
                for col in 0..3 {
                    if bits >> (2 - col) & 1 == 1 {
                        let px = (x + (i * 4 + col) * size) as f64;
                        let py = (y + r * size) as f64;
                        self.rect(px, py, px + size as f64, py + size as f64, TEXT);
                    }
                }
            }
        }
    }

    fn draw(&mut self, game: &Game, s: &State, episode: u64) {
        let cfg = game.config();
        let k = self.scale;
        let floor = cfg.height * k;
        self.pixels.fill(BACKGROUND);
        let (w, h) = (self.width as f64, self.height as f64);
        self.rect(0.0, 0.0, w, 1.0, WALL);
        self.rect(0.0, 0.0, 1.0, h, WALL);
        self.rect(w - 1.0, 0.0, w, h, WALL);
        self.rect(0.0, floor, w, h, FLOOR);
        for &c in &s.rackets[..game.n_rackets()] {
            let half = cfg.racket_width / 2.0 * k;
            self.rect(
                c * k - half,
                floor - RACKET_PX as f64,
                c * k + half,
                floor,
                RACKET,
            );
        }
        for b in &s.balls[..game.n_balls()] {
            self.disc(b.x * k, b.y * k, cfg.ball_radius * k, BALL);
        }
        let size = if self.width >= 300 { 2 } else { 1 };
        self.text(4, 4, &format!("HITS:{}", s.hits), size);
        let ep = format!("EP:{episode}");
        let x = self.width.saturating_sub(4 + ep.len() * 4 * size);
        self.text(x, 4, &ep, size);
    }
}

/// Plays `frames` frames of `agent` from episode seed `seed` (then `seed + 1`, … when an episode
/// ends) and writes them as an animated GIF at `out`, atomically.
pub fn render_gif(
    game: &Game,
    agent: &mut dyn Agent,
    seed: u64,
    frames: usize,
    out: &Path,
) -> anyhow::Result<()> {
    let mut canvas = Canvas::new(game);
    let mut bytes = Vec::new();
    {
        let (w, h) = (canvas.width as u16, canvas.height as u16);
        let mut enc = gif::Encoder::new(&mut bytes, w, h, &PALETTE)?;
        enc.set_repeat(gif::Repeat::Infinite)?;
        let mut episode = 0u64;
        let mut s = game.reset(seed);
        agent.reset(game, seed);
        for _ in 0..frames {
            canvas.draw(game, &s, episode + 1);
            let frame = gif::Frame {
                width: w,
                height: h,
                buffer: std::borrow::Cow::Borrowed(&canvas.pixels),
                delay: 3, // hundredths of a second: ≈ 33 frames a second
                ..gif::Frame::default()
            };
            enc.write_frame(&frame)?;
            let a = agent.act(game, &s);
            if game.step(&mut s, a).done() {
                episode += 1;
                s = game.reset(seed + episode);
                agent.reset(game, seed + episode);
            }
        }
    }
    write_atomic(out, &bytes)?;
    Ok(())
}

pub fn run(args: RenderArgs) -> anyhow::Result<()> {
    let spec = AgentSpec::parse(&args.agent).map_err(|e| bad(format!("--agent: {e}")))?;
    let game = Game::new(load_env(&args.env)?).map_err(bad)?;
    if args.frames == 0 {
        return Err(bad("--frames must be at least 1"));
    }
    let loaded = crate::eval::Loaded::load(args.model.as_deref(), args.fnet.as_deref())?;
    let factory = spec
        .factory(&game, &loaded.inputs())
        .map_err(|e| bad(format!("--agent {spec}: {e}")))?;
    let out = Path::new(&args.out);
    render_gif(&game, factory().as_mut(), args.seed, args.frames, out)
        .map_err(|e| anyhow::anyhow!("writing {}: {e}", out.display()))?;
    println!(
        "wrote {} ({} frames of {spec} on {}, seed {})",
        out.display(),
        args.frames,
        args.env,
        args.seed
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use pong_env::EnvConfig;

    #[test]
    fn draws_the_racket_ball_and_floor_where_they_are() {
        let game = Game::new(EnvConfig::small()).unwrap();
        let mut s = game.reset(3);
        s.rackets[0] = 100.0;
        s.balls[0].x = 300.0;
        s.balls[0].y = 50.0;
        let mut c = Canvas::new(&game);
        c.draw(&game, &s, 1);
        let at = |x: usize, y: usize| c.pixels[y * c.width + x];
        assert_eq!((c.width, c.height), (380, 180 + FLOOR_PX));
        assert_eq!(at(300, 50), BALL);
        assert_eq!(at(100, 178), RACKET);
        assert_eq!(at(200, 178), BACKGROUND);
        assert_eq!(at(200, 182), FLOOR);
        assert_eq!(at(300, 60), BACKGROUND);
    }

    #[test]
    fn writes_an_animated_gif() {
        let game = Game::new(EnvConfig::small()).unwrap();
        let path =
            std::env::temp_dir().join(format!("pongsearch-render-{}.gif", std::process::id()));
        let mut agent = pong_agents::OracleAgent::default();
        render_gif(&game, &mut agent, 0, 20, &path).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        let _ = std::fs::remove_file(&path);
        assert_eq!(&bytes[..6], b"GIF89a");
        let mut decoder = gif::DecodeOptions::new()
            .read_info(bytes.as_slice())
            .unwrap();
        let mut n = 0;
        while decoder.read_next_frame().unwrap().is_some() {
            n += 1;
        }
        assert_eq!(n, 20);
    }
}
