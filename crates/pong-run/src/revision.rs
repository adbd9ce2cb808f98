//! Which code produced a run: the git revision recorded in run directories and reports.

/// The trimmed output of `git ARGS` in the working directory, or None if git is missing or
/// the command fails (a `--is-ancestor` that does not hold, say).
pub fn git(args: &[&str]) -> Option<String> {
    std::process::Command::new("git")
        .args(args)
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
}

/// The git revision of the working tree the binary runs in (`+dirty` with local changes).
pub fn revision() -> String {
    match git(&["rev-parse", "--short=12", "HEAD"]) {
        Some(rev) => {
            let dirty = git(&["status", "--porcelain", "--untracked-files=no"])
                .is_some_and(|s| !s.is_empty());
            if dirty {
                format!("{rev}+dirty")
            } else {
                rev
            }
        }
        None => format!("unknown (pongsearch {})", env!("CARGO_PKG_VERSION")),
    }
}
