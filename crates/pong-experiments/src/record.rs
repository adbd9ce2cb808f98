//! `DIR/<id>.json`: what a finished experiment ran with and found. The runner writes it and
//! skips the experiment while it matches; the report is built from these records.

use crate::experiment::Agreement;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The record `DIR/<id>.json` of a finished experiment.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Record {
    /// The experiment's id.
    pub id: String,
    /// What it shows.
    pub title: String,
    /// The thesis's claim.
    pub thesis: String,
    /// Hash of `config`.
    pub config_hash: String,
    /// Everything it was run with.
    pub config: serde_json::Value,
    /// The files it wrote, relative to DIR.
    pub files: Vec<String>,
    /// Key figures.
    pub facts: Vec<(String, String)>,
    /// The verdict.
    pub agrees: Agreement,
    /// Why.
    pub verdict: String,
    /// The id of the rule that decided the verdict (`rules.rs`).
    #[serde(default)]
    pub rule: String,
    /// The claim it tests and its statistic.
    #[serde(default)]
    pub rule_statistic: String,
    /// Remarks.
    pub notes: Vec<String>,
    /// Wall-clock seconds.
    pub wall_s: f64,
    /// The git revision it ran at (`+dirty` with local changes).
    pub revision: String,
    /// The command line, whole and shell-quoted.
    pub command: String,
    /// The machine it ran on and the rustc that built the binary (empty in records written
    /// before machines were recorded).
    #[serde(default)]
    pub machine: pong_run::Machine,
}

impl Record {
    /// The record of experiment `id` in `dir`, if there is one that parses.
    pub fn read(dir: &Path, id: &str) -> Option<Record> {
        let text = std::fs::read_to_string(dir.join(format!("{id}.json"))).ok()?;
        serde_json::from_str(&text).ok()
    }
}
