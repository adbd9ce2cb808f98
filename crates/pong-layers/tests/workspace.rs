//! Every crate of the workspace, read from its source: no import circle between its files, and
//! pong-agents' top-level modules in one-way layers.

use pong_layers::{analyse, circles, layer_violations, read_sources, Analysis};
use std::path::Path;

/// pong-agents' layers, lowest first: `nn` → `value` → `policy` → `eval` → `search` → `learn`
/// → `spec`.
const AGENT_LAYERS: [&str; 7] = ["nn", "value", "policy", "eval", "search", "learn", "spec"];

/// pong-agents' helpers: below every layer, using only each other.
const AGENT_HELPERS: [&str; 2] = ["io", "seeds"];

fn crates() -> Vec<(String, Analysis)> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut out = Vec::new();
    for entry in std::fs::read_dir(&root).expect("crates/ is readable") {
        let dir = entry.expect("dir entry").path();
        let src = dir.join("src");
        if src.is_dir() {
            let name = dir.file_name().unwrap().to_string_lossy().into_owned();
            out.push((
                name,
                analyse(&read_sources(&src).expect("sources are readable")),
            ));
        }
    }
    out.sort_by(|a, b| a.0.cmp(&b.0));
    out
}

#[test]
fn no_crate_has_an_import_circle() {
    let crates = crates();
    let names: Vec<&str> = crates.iter().map(|c| c.0.as_str()).collect();
    for expected in [
        "pong-agents",
        "pong-cli",
        "pong-env",
        "pong-experiments",
        "pong-run",
    ] {
        assert!(
            names.contains(&expected),
            "{expected} not found in {names:?}"
        );
    }
    let mut bad = Vec::new();
    for (name, a) in &crates {
        assert!(
            !a.references.is_empty() || a.files.len() < 3,
            "{name}: no path was read"
        );
        bad.extend(a.errors.iter().map(|e| format!("{name}/src/{e}")));
        bad.extend(circles(a).iter().map(|c| format!("{name}: {c}")));
    }
    assert!(bad.is_empty(), "import circles:\n{}", bad.join("\n"));
}

#[test]
fn pong_agents_modules_form_one_way_layers() {
    let crates = crates();
    let (_, a) = crates
        .iter()
        .find(|c| c.0 == "pong-agents")
        .expect("pong-agents");
    let bad = layer_violations(a, &AGENT_LAYERS, &AGENT_HELPERS);
    assert!(bad.is_empty(), "layering broken:\n{}", bad.join("\n"));
}
