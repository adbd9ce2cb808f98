//! The crate's modules are layers and every arrow points one way: a module uses only the
//! layers below it (`nn` → `value` → `policy` → `eval` → `search` → `learn` → `spec`).
//!
//! Read from the source: every `crate::<module>` path in code (comments aside) of every file
//! under `src/<module>…` must name a lower layer, the module itself, or the private `io`
//! helper; and no `super::` may climb out of a top-level module.

use std::path::{Path, PathBuf};

/// The layers, lowest first.
const LAYERS: [&str; 7] = ["nn", "value", "policy", "eval", "search", "learn", "spec"];

/// Shared helpers any layer may use.
const HELPERS: [&str; 1] = ["io"];

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).expect("src is readable") {
        let path = entry.expect("dir entry").path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The top-level module a file belongs to, and how deep below `src/<module>` it sits.
fn module_of(src: &Path, file: &Path) -> (String, usize) {
    let rel = file.strip_prefix(src).expect("under src");
    let parts: Vec<String> = rel
        .iter()
        .map(|p| p.to_string_lossy().trim_end_matches(".rs").to_string())
        .collect();
    // `src/a.rs` and `src/a/mod.rs` are module `a` at depth 0; `src/a/b.rs` is depth 1.
    let depth = parts.len() - 1 - usize::from(parts.last().is_some_and(|p| p == "mod"));
    (parts[0].clone(), depth)
}

/// The modules named by `crate::…` paths in a line of code (`crate::a::x`, `crate::{a, b::c}`).
fn crate_paths(line: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = line;
    while let Some(i) = rest.find("crate::") {
        let after = &rest[i + "crate::".len()..];
        if let Some(group) = after.strip_prefix('{') {
            let inner = &group[..group.find('}').unwrap_or(group.len())];
            for item in inner.split(',') {
                let name: String = item
                    .trim()
                    .chars()
                    .take_while(|c| c.is_alphanumeric() || *c == '_')
                    .collect();
                if !name.is_empty() {
                    out.push(name);
                }
            }
        } else {
            let name: String = after
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_')
                .collect();
            out.push(name);
        }
        rest = after;
    }
    out
}

/// Every arrow that breaks the layering, as `file: line`.
fn violations(src: &Path) -> Vec<String> {
    let mut files = Vec::new();
    rust_files(src, &mut files);
    files.sort();
    let rank = |m: &str| LAYERS.iter().position(|l| *l == m);
    let mut bad = Vec::new();
    for file in files {
        let (module, depth) = module_of(src, &file);
        if module == "lib" {
            continue;
        }
        let Some(own) = rank(&module) else {
            if !HELPERS.contains(&module.as_str()) {
                bad.push(format!(
                    "{}: module `{module}` is in no layer",
                    file.display()
                ));
            }
            continue;
        };
        let text = std::fs::read_to_string(&file).expect("source is readable");
        for (n, line) in text.lines().enumerate() {
            let code = line.split("//").next().unwrap_or("");
            for used in crate_paths(code) {
                let ok = used == module
                    || HELPERS.contains(&used.as_str())
                    || rank(&used).is_some_and(|r| r < own);
                if !ok {
                    bad.push(format!(
                        "{}:{}: `{module}` uses `crate::{used}`",
                        file.display(),
                        n + 1
                    ));
                }
            }
            let climbs = code.matches("super::").count();
            let chained = code.matches("super::super::").count();
            if climbs > 0 && depth == 0 && !code.contains("use super::*") {
                bad.push(format!(
                    "{}:{}: `super::` climbs out of `{module}`",
                    file.display(),
                    n + 1
                ));
            } else if chained > 0 && depth < 2 {
                bad.push(format!(
                    "{}:{}: `super::super::` climbs out of `{module}`",
                    file.display(),
                    n + 1
                ));
            }
        }
    }
    bad
}

#[test]
fn modules_form_one_way_layers() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let bad = violations(&src);
    assert!(bad.is_empty(), "layering broken:\n{}", bad.join("\n"));
}

/// The checker itself: an arrow back, a helper, a grouped path and a climb out are seen.
#[test]
fn the_checker_sees_arrows_back() {
    assert_eq!(crate_paths("use crate::value::{ValueNet};"), vec!["value"]);
    assert_eq!(
        crate_paths("use crate::{nn::Mlp, policy::Agent};"),
        vec!["nn", "policy"]
    );
    let dir = std::env::temp_dir().join(format!("pong-layers-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("value")).unwrap();
    std::fs::write(
        dir.join("value/mod.rs"),
        "use crate::io::x;\nuse crate::nn::Mlp;\n",
    )
    .unwrap();
    std::fs::write(dir.join("nn.rs"), "fn f() { crate::search::Leaf::Zero; }\n").unwrap();
    std::fs::write(dir.join("eval.rs"), "use super::policy::Agent;\n").unwrap();
    let bad = violations(&dir);
    let _ = std::fs::remove_dir_all(&dir);
    assert_eq!(bad.len(), 2, "{bad:?}");
    assert!(
        bad[0].contains("`eval`") && bad[0].contains("super::"),
        "{bad:?}"
    );
    assert!(bad[1].contains("`nn` uses `crate::search`"), "{bad:?}");
}
