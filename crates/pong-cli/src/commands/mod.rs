//! One module a subcommand: each turns its parsed arguments into library calls and prints the
//! result (a human summary; with `--json`, one JSON object on the last line of stdout).

pub mod bench;
pub mod eval;
pub mod render;
pub mod reproduce;
pub mod simulate;
pub mod tabular;
pub mod train;
