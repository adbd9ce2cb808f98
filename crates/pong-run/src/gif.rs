//! Animated GIFs of play, drawn with [`pong_env::render::Canvas`].

use crate::files::write_atomic;
use crate::Error;
use pong_agents::Agent;
use pong_env::render::{Canvas, PALETTE};
use pong_env::Game;
use std::path::Path;

/// Hundredths of a second a frame is shown: about 33 frames a second.
const DELAY: u16 = 3;

/// The GIF of `frames` frames of `agent`'s play from episode seed `seed` (then `seed + 1`, …
/// when an episode ends).
pub fn play_gif(
    game: &Game,
    agent: &mut dyn Agent,
    seed: u64,
    frames: usize,
) -> Result<Vec<u8>, Error> {
    let draw = |e: gif::EncodingError| Error::Draw(format!("encoding a GIF: {e}"));
    let mut canvas = Canvas::new(game);
    let mut bytes = Vec::new();
    {
        let (w, h) = (canvas.width() as u16, canvas.height() as u16);
        let mut enc = gif::Encoder::new(&mut bytes, w, h, &PALETTE).map_err(draw)?;
        enc.set_repeat(gif::Repeat::Infinite).map_err(draw)?;
        crate::observe::play_frames(game, agent, seed, frames, &mut |s, episode| {
            canvas.draw(game, s, episode + 1);
            let frame = gif::Frame {
                width: w,
                height: h,
                buffer: std::borrow::Cow::Borrowed(canvas.pixels()),
                delay: DELAY,
                ..gif::Frame::default()
            };
            enc.write_frame(&frame).map_err(draw)
        })?;
    }
    Ok(bytes)
}

/// Writes [`play_gif`] to `out`, atomically.
pub fn render_gif(
    game: &Game,
    agent: &mut dyn Agent,
    seed: u64,
    frames: usize,
    out: &Path,
) -> Result<(), Error> {
    write_atomic(out, &play_gif(game, agent, seed, frames)?)
}

#[cfg(test)]
mod tests {
    use super::*;
    use pong_env::EnvConfig;

    #[test]
    fn writes_an_animated_gif() {
        let game = Game::new(EnvConfig::small()).unwrap();
        let mut agent = pong_agents::OracleAgent::default();
        let bytes = play_gif(&game, &mut agent, 0, 20).unwrap();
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
