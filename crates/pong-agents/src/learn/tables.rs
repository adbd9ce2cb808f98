//! The thesis's hyperparameter tables, 3.2 (`small`) and 3.3 (`large`), and which one a game
//! gets: the one of the preset it equals, whatever file, dict or name it came from, and the
//! documented default (table 3.2's values) for any other game.

use pong_env::{EnvConfig, PRESETS};

/// A table of DVN and DQN hyperparameters.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Table {
    /// Thesis table 3.2, the `small` field's (and the default for games without a table).
    Small,
    /// Thesis table 3.3, the `large` field's: lr 1e-4, C = 8, ε₀ = 0.8, 500 episodes.
    Large,
}

/// The table a game gets, and why.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TableChoice {
    /// The table.
    pub table: Table,
    /// Which and why, in one line (a run's `config.toml` records it as `hyperparameters_from`).
    pub note: String,
}

impl TableChoice {
    /// The table of the preset `env` equals (its hit cap aside: a trainer plays at its own),
    /// else the default.
    pub fn for_env(env: &EnvConfig) -> Self {
        let preset = PRESETS.iter().find(|name| {
            EnvConfig::preset(name).is_ok_and(|p| {
                p == EnvConfig {
                    hit_cap: p.hit_cap,
                    ..env.clone()
                }
            })
        });
        let (table, note) = match preset {
            Some(&"small") => (
                Table::Small,
                "small preset (thesis table 3.2): the env equals preset `small`".to_string(),
            ),
            Some(&"large") => (
                Table::Large,
                "large preset (thesis table 3.3): the env equals preset `large`".to_string(),
            ),
            Some(other) => (
                Table::Small,
                format!(
                    "default (the values of thesis table 3.2): the env equals preset `{other}`, \
                     which has no table of its own"
                ),
            ),
            None => (
                Table::Small,
                "default (the values of thesis table 3.2): the env equals no preset".to_string(),
            ),
        };
        TableChoice { table, note }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_preset_gets_its_table_whatever_its_hit_cap() {
        let large = EnvConfig {
            hit_cap: 7,
            ..EnvConfig::large()
        };
        let c = TableChoice::for_env(&large);
        assert_eq!(c.table, Table::Large);
        assert!(
            c.note.contains("3.3") && c.note.contains("`large`"),
            "{}",
            c.note
        );
        assert_eq!(
            TableChoice::for_env(&EnvConfig::small()).table,
            Table::Small
        );
        let double = TableChoice::for_env(&EnvConfig::double());
        assert_eq!(double.table, Table::Small);
        assert!(double.note.starts_with("default") && double.note.contains("`double`"));
        let wider = EnvConfig {
            width: 1001.0,
            ..EnvConfig::large()
        };
        let c = TableChoice::for_env(&wider);
        assert_eq!(c.table, Table::Small);
        assert!(c.note.contains("no preset"), "{}", c.note);
    }
}
