//! Writes configs drawn from a family as TOML files that `--env FILE` reads: config `i` is
//! `family.sample(base + i)`.
//!
//!     cargo run --release -p pong-env --example family_configs -- default 1125899906842624 10 OUT_DIR

use pong_env::family::EnvFamily;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    if args.len() != 5 {
        return Err("usage: family_configs FAMILY BASE_SEED COUNT OUT_DIR".into());
    }
    let family = EnvFamily::from_arg(&args[1])?;
    let base: u64 = args[2].parse()?;
    let count: u64 = args[3].parse()?;
    let dir = std::path::Path::new(&args[4]);
    std::fs::create_dir_all(dir)?;
    for i in 0..count {
        let cfg = family.sample(base + i);
        std::fs::write(dir.join(format!("config-{i}.toml")), toml::to_string(&cfg)?)?;
    }
    Ok(())
}
