//! Which machine produced a run, and the command line it was started with: recorded beside the
//! git revision in experiment records and reports.

use serde::{Deserialize, Serialize};

/// The machine a run ran on, and the compiler that built the binary.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default)]
pub struct Machine {
    /// The CPU's model name (`/proc/cpuinfo`), or `unknown`.
    pub cpu: String,
    /// Logical cores available to the process.
    pub cores: usize,
    /// `rustc --version` of the compiler that built the binary.
    pub rustc: String,
    /// The operating system (`linux`, `macos`, …).
    pub os: String,
    /// The architecture (`x86_64`, `aarch64`, …).
    pub arch: String,
}

impl Machine {
    /// CPU model and cores, for a table cell: `AMD EPYC 7B13, 2 cores`; `unknown` for a record
    /// written before machines were recorded.
    pub fn short(&self) -> String {
        if self.cpu.is_empty() && self.cores == 0 {
            return "unknown".to_string();
        }
        let cpu = if self.cpu.is_empty() {
            "unknown"
        } else {
            &self.cpu
        };
        format!("{cpu}, {} cores", self.cores)
    }

    /// Everything: `AMD EPYC 7B13, 2 cores, linux/x86_64, rustc 1.86.0 (…)`.
    pub fn long(&self) -> String {
        if *self == Machine::default() {
            return "unknown (not recorded)".to_string();
        }
        format!(
            "{}, {}/{}, {}",
            self.short(),
            self.os,
            self.arch,
            if self.rustc.is_empty() {
                "rustc unknown"
            } else {
                &self.rustc
            }
        )
    }
}

/// The CPU model name in `/proc/cpuinfo`'s text, if it names one.
fn cpu_model(cpuinfo: &str) -> Option<String> {
    cpuinfo
        .lines()
        .find(|l| l.starts_with("model name"))
        .and_then(|l| l.split_once(':'))
        .map(|(_, s)| s.trim().to_string())
        .filter(|s| !s.is_empty())
}

/// This machine, and the rustc that built this binary.
pub fn machine() -> Machine {
    Machine {
        cpu: std::fs::read_to_string("/proc/cpuinfo")
            .ok()
            .and_then(|t| cpu_model(&t))
            .unwrap_or_else(|| "unknown".to_string()),
        cores: std::thread::available_parallelism().map_or(1, |n| n.get()),
        rustc: env!("PONG_RUSTC_VERSION").to_string(),
        os: std::env::consts::OS.to_string(),
        arch: std::env::consts::ARCH.to_string(),
    }
}

/// `arg` as a POSIX shell word: unchanged if it needs no quoting, else in single quotes.
pub fn shell_quote(arg: &str) -> String {
    let plain = !arg.is_empty()
        && arg
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_./=:,+@%^".contains(c));
    if plain {
        arg.to_string()
    } else {
        format!("'{}'", arg.replace('\'', r"'\''"))
    }
}

/// The whole command line this process was started with, each word shell-quoted where needed
/// (so that it can be pasted back into a shell).
pub fn command_line() -> String {
    std::env::args_os()
        .map(|a| shell_quote(&a.to_string_lossy()))
        .collect::<Vec<_>>()
        .join(" ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_cpu_model_comes_from_cpuinfo() {
        let text = "processor\t: 0\nvendor_id\t: X\nmodel name\t: Fast CPU @ 3.0GHz\nflags\t: a\n";
        assert_eq!(cpu_model(text).as_deref(), Some("Fast CPU @ 3.0GHz"));
        assert_eq!(cpu_model("processor : 0\n"), None);
    }

    #[test]
    fn this_machine_is_described() {
        let m = machine();
        assert!(m.cores >= 1 && !m.cpu.is_empty() && !m.os.is_empty());
        assert!(m.rustc.starts_with("rustc "), "{}", m.rustc);
        assert!(m.short().contains("cores") && m.long().contains("rustc"));
        assert_eq!(Machine::default().short(), "unknown");
    }

    #[test]
    fn shell_words_are_quoted_only_where_needed() {
        assert_eq!(shell_quote("--out"), "--out");
        assert_eq!(shell_quote("/tmp/a.b"), "/tmp/a.b");
        assert_eq!(shell_quote("a b"), "'a b'");
        assert_eq!(shell_quote(""), "''");
        assert_eq!(shell_quote("it's"), r"'it'\''s'");
        assert_eq!(shell_quote("$HOME"), "'$HOME'");
    }
}
