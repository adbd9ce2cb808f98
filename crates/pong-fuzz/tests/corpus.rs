//! Every seed of the fuzz corpora (`fuzz/corpus/<target>/`) and every input that ever crashed a
//! target (`fuzz/regressions/<target>/`) runs through its target without a panic, on the
//! stable toolchain.

use std::path::Path;

fn replay(dir: &str) -> usize {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fuzz")
        .join(dir);
    let mut n = 0;
    for (name, target) in pong_fuzz::TARGETS {
        let Ok(entries) = std::fs::read_dir(root.join(name)) else {
            continue;
        };
        for e in entries {
            let path = e.unwrap().path();
            let data = std::fs::read(&path).unwrap();
            let outcome = std::panic::catch_unwind(|| target(&data));
            assert!(outcome.is_ok(), "{name} panics on {}", path.display());
            n += 1;
        }
    }
    n
}

#[test]
fn seed_corpora_run_clean() {
    assert!(replay("corpus") >= 40, "the seed corpora are missing");
}

#[test]
fn past_crashes_run_clean() {
    replay("regressions");
}
