//! Writes the checkpoint target's seed corpus: valid checkpoints and damaged or lying ones.
//!
//! ```sh
//! cargo run -p pong-fuzz --example checkpoint_seeds -- fuzz/corpus/checkpoint
//! ```

use pong_agents::{Checkpoint, CheckpointKind, Features, Mlp, MlpShape, Output};
use pong_env::{EnvConfig, Game};
use std::path::Path;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = std::env::args()
        .nth(1)
        .ok_or("usage: checkpoint_seeds DIR")?;
    let dir = Path::new(&dir);
    std::fs::create_dir_all(dir)?;
    let small = Game::new(EnvConfig::small())?;
    let dvn = Checkpoint::new(
        CheckpointKind::Dvn,
        Mlp::new(MlpShape::thesis_value(5), 1),
        &small,
        "{}".into(),
    );
    let valid = dvn.to_bytes();
    std::fs::write(dir.join("dvn-small.safetensors"), &valid)?;

    let double = Game::new(EnvConfig::double())?;
    let f = Features::Landing;
    let shape = MlpShape {
        input: f.len(&double),
        hidden: vec![16, 8],
        output: 1,
        out: Output::Sigmoid,
    };
    let mut fnet = Checkpoint::new(
        CheckpointKind::Fnet,
        Mlp::new(shape, 2),
        &double,
        "{}".into(),
    );
    (fnet.obs_lo, fnet.obs_hi) = f.bounds(&double);
    fnet.extra.insert("features".into(), "landing".into());
    fnet.extra.insert("threshold".into(), "0.5".into());
    std::fs::write(dir.join("fnet-double.safetensors"), fnet.to_bytes())?;

    std::fs::write(dir.join("truncated.safetensors"), &valid[..valid.len() / 2])?;
    let mut flipped = valid.clone();
    for i in (9..flipped.len()).step_by(97) {
        flipped[i] ^= 0x10;
    }
    std::fs::write(dir.join("bitflipped.safetensors"), &flipped)?;

    // The header says 4096-wide hidden layers; the tensors are 64 wide.
    let lying = edit_header(
        &valid,
        r#"\"hidden\":[64]"#,
        r#"\"hidden\":[4096,4096,4096,4096]"#,
    );
    std::fs::write(dir.join("lying-shape.safetensors"), lying)?;

    let mut huge_header = valid.clone();
    huge_header[..8].copy_from_slice(&u64::MAX.to_le_bytes());
    std::fs::write(dir.join("huge-header.safetensors"), &huge_header)?;

    let nan = edit_header(&valid, r#""obs_lo":"[0.0"#, r#""obs_lo":"[1e999"#);
    std::fs::write(dir.join("huge-bounds.safetensors"), nan)?;
    std::fs::write(dir.join("not-a-checkpoint.safetensors"), b"GIF89a")?;
    Ok(())
}

/// A safetensors file with `from` replaced by `to` in its JSON header (the data kept).
fn edit_header(bytes: &[u8], from: &str, to: &str) -> Vec<u8> {
    let mut len = [0u8; 8];
    len.copy_from_slice(&bytes[..8]);
    let n = u64::from_le_bytes(len) as usize;
    let header = String::from_utf8_lossy(&bytes[8..8 + n]).replace(from, to);
    let mut header = header.trim_end().to_string();
    while !header.len().is_multiple_of(8) {
        header.push(' ');
    }
    let mut out = (header.len() as u64).to_le_bytes().to_vec();
    out.extend(header.as_bytes());
    out.extend(&bytes[8 + n..]);
    out
}
