//! Pictures of the game: a state drawn into a small indexed image with a fixed palette (no
//! colour quantisation) — the box, the red floor zone where a ball that reaches it is lost, the
//! rackets, the balls, and the hit and episode counters in a 3×5 bitmap font. `pongsearch
//! render` makes GIFs of it; the Python env's `rgb_array` is the same picture.

use crate::{Game, State};

/// Palette index of the background.
pub const BACKGROUND: u8 = 0;
/// Palette index of the walls.
pub const WALL: u8 = 1;
/// Palette index of the red floor zone, where a ball that reaches it is lost.
pub const FLOOR: u8 = 2;
/// Palette index of the rackets.
pub const RACKET: u8 = 3;
/// Palette index of the balls.
pub const BALL: u8 = 4;
/// Palette index of the text.
pub const TEXT: u8 = 5;
/// The palette, RGB for each index above.
pub const PALETTE: [u8; 18] = [
    245, 245, 240, // background
    90, 90, 90, // walls
    214, 39, 40, // red floor zone
    31, 119, 180, // rackets
    20, 20, 20, // balls
    60, 60, 60, // text
];

/// Widest picture drawn, px; larger boxes are scaled down.
pub const MAX_WIDTH: f64 = 480.0;
/// Height of the red floor zone, in pixels of the picture.
pub const FLOOR_PX: usize = 4;
/// Height of a racket, in pixels of the picture.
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

/// The pixels `[x0, x1) × [y0, y1)` of a picture.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PixelBox {
    /// First column.
    pub x0: usize,
    /// First row.
    pub y0: usize,
    /// One past the last column.
    pub x1: usize,
    /// One past the last row.
    pub y1: usize,
}

/// One picture of the game, in palette indices, reused frame after frame.
#[derive(Clone, Debug)]
pub struct Canvas {
    width: usize,
    height: usize,
    scale: f64,
    pixels: Vec<u8>,
}

impl Canvas {
    /// A canvas for `game`: the box at one pixel a px (scaled down to at most [`MAX_WIDTH`]),
    /// the floor zone below it.
    pub fn new(game: &Game) -> Self {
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

    /// The pixels `[x0, x1) × [y0, y1)` a rectangle covers, clipped to the picture.
    fn rect_box(&self, x0: f64, y0: f64, x1: f64, y1: f64) -> PixelBox {
        let clamp = |v: f64, hi: usize| (v.max(0.0) as usize).min(hi);
        let (x0, x1) = (clamp(x0, self.width), clamp(x1.ceil(), self.width));
        let (y0, y1) = (clamp(y0, self.height), clamp(y1.ceil(), self.height));
        PixelBox { x0, y0, x1, y1 }
    }

    fn rect(&mut self, x0: f64, y0: f64, x1: f64, y1: f64, color: u8) {
        let b = self.rect_box(x0, y0, x1, y1);
        for y in b.y0..b.y1 {
            self.pixels[y * self.width + b.x0..y * self.width + b.x1].fill(color);
        }
    }

    /// A box holding every pixel [`Canvas::disc`] may cover.
    fn disc_box(&self, cx: f64, cy: f64, r: f64) -> PixelBox {
        let r = r.max(1.5);
        self.rect_box(cx - r, (cy - r).floor(), cx + r, cy + r)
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

    /// Width of the picture, pixels.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Height of the picture, pixels.
    pub fn height(&self) -> usize {
        self.height
    }

    /// The picture, one palette index a pixel, row by row.
    pub fn pixels(&self) -> &[u8] {
        &self.pixels
    }

    /// The picture as RGB bytes (`height × width × 3`), into `out`.
    pub fn rgb(&self, out: &mut [u8]) {
        for (px, &i) in out.chunks_exact_mut(3).zip(&self.pixels) {
            let c = 3 * i as usize;
            px.copy_from_slice(&PALETTE[c..c + 3]);
        }
    }

    /// Draws state `s` of `game`: the box, the floor zone, the rackets, the balls, the hits and
    /// the episode number.
    pub fn draw(&mut self, game: &Game, s: &State, episode: u64) {
        self.draw_scene(game, s);
        let size = if self.width >= 300 { 2 } else { 1 };
        self.text(4, 4, &format!("HITS:{}", s.hits), size);
        let ep = format!("EP:{episode}");
        let x = self.width.saturating_sub(4 + ep.len() * 4 * size);
        self.text(x, 4, &ep, size);
    }

    /// Draws state `s` of `game` without the counters: the box, the floor zone, the rackets and
    /// the balls (what a pixel observation sees, [`crate::pixels`]). Allocates nothing.
    pub fn draw_scene(&mut self, game: &Game, s: &State) {
        self.draw_still(game);
        self.draw_moving(game, s, &mut |_| {});
    }

    /// Draws what never moves: the background, the walls and the floor zone.
    pub fn draw_still(&mut self, game: &Game) {
        let floor = game.config().height * self.scale;
        self.pixels.fill(BACKGROUND);
        let (w, h) = (self.width as f64, self.height as f64);
        self.rect(0.0, 0.0, w, 1.0, WALL);
        self.rect(0.0, 0.0, 1.0, h, WALL);
        self.rect(w - 1.0, 0.0, w, h, WALL);
        self.rect(0.0, floor, w, h, FLOOR);
    }

    /// Draws the rackets, then the balls, of `s` over what is there, telling `covered` a box
    /// around each (every pixel drawn lies in one).
    pub fn draw_moving(&mut self, game: &Game, s: &State, covered: &mut dyn FnMut(PixelBox)) {
        let cfg = game.config();
        let k = self.scale;
        let floor = cfg.height * k;
        for &c in &s.rackets[..game.n_rackets()] {
            let half = cfg.racket_width / 2.0 * k;
            let (x0, y0, x1) = (c * k - half, floor - RACKET_PX as f64, c * k + half);
            covered(self.rect_box(x0, y0, x1, floor));
            self.rect(x0, y0, x1, floor, RACKET);
        }
        for b in &s.balls[..game.n_balls()] {
            let (x, y, r) = (b.x * k, b.y * k, cfg.ball_radius * k);
            covered(self.disc_box(x, y, r));
            self.disc(x, y, r, BALL);
        }
    }

    /// Copies the pixels of `b` from `from` (a canvas of the same game).
    pub fn restore(&mut self, from: &Canvas, b: PixelBox) {
        for y in b.y0..b.y1 {
            let row = y * self.width;
            self.pixels[row + b.x0..row + b.x1]
                .copy_from_slice(&from.pixels[row + b.x0..row + b.x1]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::EnvConfig;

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
        let mut rgb = vec![0; c.width() * c.height() * 3];
        c.rgb(&mut rgb);
        let i = 3 * (50 * c.width() + 300);
        assert_eq!(
            &rgb[i..i + 3],
            &PALETTE[3 * BALL as usize..3 * BALL as usize + 3]
        );
    }
}
