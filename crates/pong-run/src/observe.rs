//! What a player sees, frame by frame: an agent's play from an episode seed on
//! ([`play_frames`]), and the pixel observations of that play as a NumPy `.npy` array
//! ([`pixels_npy`]), the same bytes the Gymnasium env hands out.

use crate::files::write_atomic;
use crate::Error;
use pong_agents::Agent;
use pong_env::pixels::{PixelConfig, PixelRenderer};
use pong_env::{Game, Noise, State};
use std::path::Path;

/// Plays `frames` frames of `agent` from episode seed `seed` (then `seed + 1`, … when an
/// episode ends), showing `see` each state before the agent acts on it, with its episode's
/// index from 0.
pub fn play_frames(
    game: &Game,
    agent: &mut dyn Agent,
    seed: u64,
    frames: usize,
    see: &mut dyn FnMut(&State, u64) -> Result<(), Error>,
) -> Result<(), Error> {
    let mut episode = 0u64;
    let mut s = game.reset(seed);
    let mut noise = Noise::of_episode(seed);
    agent.reset(game, seed);
    agent.foresee(&noise);
    for _ in 0..frames {
        see(&s, episode)?;
        let a = agent.act(game, &s);
        if game.step_noisy(&mut s, a, &noise).done() {
            episode += 1;
            s = game.reset(seed + episode);
            noise = Noise::of_episode(seed + episode);
            agent.reset(game, seed + episode);
            agent.foresee(&noise);
        }
    }
    Ok(())
}

/// The `.npy` file (format 1.0) of `data`, a C-order `uint8` array of `shape`.
pub fn npy_u8(shape: &[usize], data: &[u8]) -> Vec<u8> {
    let dims: Vec<String> = shape.iter().map(|d| d.to_string()).collect();
    let tuple = match dims.len() {
        1 => format!("({},)", dims[0]),
        _ => format!("({})", dims.join(", ")),
    };
    let mut header = format!("{{'descr': '|u1', 'fortran_order': False, 'shape': {tuple}, }}");
    // Magic (6) + version (2) + length (2) + header + newline, padded to a multiple of 64.
    let pad = (64 - (10 + header.len() + 1) % 64) % 64;
    header.push_str(&" ".repeat(pad));
    header.push('\n');
    let mut out = b"\x93NUMPY\x01\x00".to_vec();
    out.extend((header.len() as u16).to_le_bytes());
    out.extend(header.as_bytes());
    out.extend(data);
    out
}

/// The pixel observations of `frames` frames of `agent`'s play from `seed` on, as the env
/// hands them out (a new episode's stack starts from its first state): a `.npy` array of
/// `(frames, stack, height, width)` bytes.
pub fn pixels_npy(
    game: &Game,
    agent: &mut dyn Agent,
    seed: u64,
    frames: usize,
    cfg: PixelConfig,
) -> Result<Vec<u8>, Error> {
    let mut r = PixelRenderer::new(game, cfg).map_err(|e| Error::Input(e.0))?;
    let len = r.len();
    let mut data = vec![0u8; frames * len];
    let mut obs = vec![0u8; len];
    let (mut k, mut last) = (0, None);
    play_frames(game, agent, seed, frames, &mut |s, episode| {
        if last == Some(episode) {
            r.push(game, s, &mut obs);
        } else {
            r.reset(game, s, &mut obs);
            last = Some(episode);
        }
        data[k * len..(k + 1) * len].copy_from_slice(&obs);
        k += 1;
        Ok(())
    })?;
    let [c, h, w] = r.shape();
    Ok(npy_u8(&[frames, c, h, w], &data))
}

/// Writes [`pixels_npy`] to `out`, atomically.
pub fn render_pixels(
    game: &Game,
    agent: &mut dyn Agent,
    seed: u64,
    frames: usize,
    cfg: PixelConfig,
    out: &Path,
) -> Result<(), Error> {
    write_atomic(out, &pixels_npy(game, agent, seed, frames, cfg)?)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_npy_header_is_padded_to_64_bytes_and_names_the_shape() {
        let b = npy_u8(&[2, 3], &[1, 2, 3, 4, 5, 6]);
        assert_eq!(&b[..8], b"\x93NUMPY\x01\x00");
        let n = u16::from_le_bytes([b[8], b[9]]) as usize;
        assert_eq!((10 + n) % 64, 0);
        let header = std::str::from_utf8(&b[10..10 + n]).unwrap();
        assert!(header.contains("'shape': (2, 3)"), "{header}");
        assert!(header.ends_with('\n'));
        assert_eq!(&b[10 + n..], &[1, 2, 3, 4, 5, 6]);
    }
}
