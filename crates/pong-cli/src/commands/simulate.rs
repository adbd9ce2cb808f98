//! `pongsearch simulate`: one JSON object on stdin (`{"config": …, "state": …, "actions": […]}`),
//! one JSON line per step on stdout (see `pong_env::simulate`). Bad input prints nothing on
//! stdout, one line on stderr, and exits with 2.

use crate::error::bad;
use std::io::{Read, Write};

/// Reads stdin, simulates, writes the lines to stdout.
pub fn run() -> anyhow::Result<()> {
    let mut text = String::new();
    std::io::stdin()
        .read_to_string(&mut text)
        .map_err(|e| bad(format!("cannot read stdin: {e}")))?;
    let out = pong_env::simulate::simulate_str(&text).map_err(bad)?;
    let mut stdout = std::io::stdout().lock();
    stdout.write_all(out.as_bytes())?;
    stdout.flush()?;
    Ok(())
}
