//! `reproduce --verify DIR`: every verdict of a finished report recomputed from the files its
//! experiment wrote — the CSVs, the per-episode tables, the curves' `metrics.csv` — by the rule
//! the record prints, and compared with the record. A verdict that the printed rule does not
//! reproduce from the data beside it is a bug (or a report older than its rules).

use crate::record::Record;
use crate::rules::{self, HorizonPoint, Judged};
use crate::table::{distinct, episodes_by, group, keys, Table};
use anyhow::Context as _;
use serde::Serialize;
use std::path::Path;

/// One experiment's check.
#[derive(Clone, Debug, Serialize)]
pub struct Check {
    /// The experiment's id.
    pub id: String,
    /// `ok`, `differs`, or `not judged by a rule` (a target of ours, or a measurement).
    pub status: &'static str,
    /// What differs, or the rule that was recomputed.
    pub message: String,
}

impl Check {
    /// The verdict was recomputed and differs from the record.
    pub fn failed(&self) -> bool {
        self.status == "differs"
    }
}

/// Checks every experiment's record in `dir` (those without a record are left out).
pub fn verify(dir: &Path) -> anyhow::Result<Vec<Check>> {
    anyhow::ensure!(dir.is_dir(), "{}: not a directory", dir.display());
    let mut checks = Vec::new();
    for exp in crate::all() {
        let id = exp.id();
        let Some(rec) = Record::read(dir, id) else {
            continue;
        };
        let check = match rejudge(id, dir, &rec)
            .with_context(|| format!("{id}: recomputing its verdict"))?
        {
            None => Check {
                id: id.into(),
                status: "not judged by a rule",
                message: format!("rule `{}`", rec.rule),
            },
            Some(j) => compare(&rec, &j),
        };
        checks.push(check);
    }
    Ok(checks)
}

/// The record against the verdict recomputed.
fn compare(rec: &Record, j: &Judged) -> Check {
    let mut wrong = Vec::new();
    if rec.rule != j.rule.id {
        wrong.push(format!("rule `{}` recorded, `{}` now", rec.rule, j.rule.id));
    }
    if rec.rule_statistic != j.rule.text() {
        wrong.push("the printed rule is not the rule's current text".to_string());
    }
    if rec.agrees != j.agrees {
        wrong.push(format!(
            "verdict `{}` recorded, `{}` from the data",
            rec.agrees.word(),
            j.agrees.word()
        ));
    }
    if !rec.verdict.contains(&j.detail) {
        wrong.push(format!(
            "the recorded figures are not the recomputed ones: `{}`",
            j.detail
        ));
    }
    Check {
        id: rec.id.clone(),
        status: if wrong.is_empty() { "ok" } else { "differs" },
        message: if wrong.is_empty() {
            format!("`{}` reproduces {}", j.rule.id, j.agrees.word())
        } else {
            wrong.join("; ")
        },
    }
}

/// Each seed's hits per episode from a curve CSV (its `hits_s<seed>` columns).
fn seed_hits(t: &Table) -> anyhow::Result<Vec<Vec<f64>>> {
    t.header()
        .iter()
        .filter(|h| h.starts_with("hits_s"))
        .map(|h| t.floats(h))
        .collect()
}

/// A field of the experiment's own config in the record.
fn field<'a>(rec: &'a Record, name: &str) -> anyhow::Result<&'a serde_json::Value> {
    rec.config
        .get("experiment")
        .and_then(|c| c.get(name))
        .with_context(|| format!("its config has no `experiment.{name}`"))
}

fn seed_of(rec: &Record) -> anyhow::Result<u64> {
    field(rec, "seed")?
        .as_u64()
        .context("its config's `seed` is not a number")
}

fn cap_of(rec: &Record) -> anyhow::Result<f64> {
    let env = field(rec, "env")?
        .as_str()
        .context("its config's `env` is not a string")?;
    Ok(crate::common::env(env)?.hit_cap as f64)
}

/// The verdict of experiment `id` recomputed from `dir` (None: no rule to recompute).
fn rejudge(id: &str, dir: &Path, rec: &Record) -> anyhow::Result<Option<Judged>> {
    let table = |name: &str| Table::read(&dir.join(name));
    let own = || table(&format!("{id}.csv"));
    let j = match id {
        "fig4.1" => rules::learns(&seed_hits(&own()?)?),
        "fig4.2" => rules::steady_limited(&seed_hits(&own()?)?, cap_of(rec)?),
        "fig4.5" | "fig4.5-epsilon" => {
            let without = field(rec, "baseline")?
                .as_array()
                .context("its config's `baseline` is not a list")?
                .iter()
                .map(|m| {
                    let rel = m.as_str().context("a baseline is not a path")?;
                    table(rel)?.floats("hits")
                })
                .collect::<anyhow::Result<Vec<_>>>()?;
            rules::search_helps_training(&seed_hits(&own()?)?, &without)
        }
        "fig4.6" | "fig4.6-epsilon" => {
            rules::optimum_forget_recover(&seed_hits(&own()?)?, cap_of(rec)?)
        }
        "fig4.9" => {
            let t = own()?;
            rules::trend_and_forgetting(&seed_hits(&t)?, &t.floats("epsilon")?)
        }
        "fig4.3" => rules::flat_about_one(&own()?.floats("hits")?, seed_of(rec)?),
        "fig4.4" => rules::similar_average(
            &own()?.floats("hits")?,
            &table(crate::rr_alone::REFERENCE_FILE)?.floats("hits")?,
            seed_of(rec)?,
        ),
        "fig4.7" => {
            let groups = episodes_by(&table("fig4.7-episodes.csv")?, &["horizon", "agent"])?;
            let of = |h: &str, agent: &str| {
                group(&groups, &[h, agent])
                    .with_context(|| format!("no episodes of {agent} at D = {h}"))
            };
            let points = keys(&groups, 0)
                .into_iter()
                .map(|h| {
                    Ok(HorizonPoint {
                        horizon: h.parse().context("a horizon is not a number")?,
                        rr: of(h, "rollout")?,
                        dvn: of(h, "rollout-dvn")?,
                    })
                })
                .collect::<anyhow::Result<Vec<_>>>()?;
            rules::dvn_shortens_horizon(&points, seed_of(rec)?)
        }
        "fig4.8" => {
            let t = table("fig4.8-episodes.csv")?;
            let groups = episodes_by(&t, &["role", "line", "budget"])?;
            let budgets = distinct(&t.strings("budget")?);
            // Each line of `role` with its hits at every budget.
            let lines = |role: &str| -> Vec<(String, Vec<Vec<f64>>)> {
                let mine: Vec<_> = groups
                    .iter()
                    .filter(|(k, _)| k[0] == role)
                    .cloned()
                    .collect();
                keys(&mine, 1)
                    .into_iter()
                    .map(|l| {
                        let at = |b: &&str| group(&mine, &[role, l, b]).unwrap_or(&[]).to_vec();
                        (l.to_string(), budgets.iter().map(at).collect())
                    })
                    .collect()
            };
            let target = lines("target");
            anyhow::ensure!(target.len() == 1, "one target line, not {}", target.len());
            let labels: Vec<String> = budgets.iter().map(|b| b.to_string()).collect();
            rules::best_at_every_budget(&labels, &target[0].1, &lines("other"), seed_of(rec)?)
        }
        "fnet" => {
            let groups = episodes_by(&table("fnet-episodes.csv")?, &["agent", "arm"])?;
            let arm = |agent: &str, which: &str| {
                group(&groups, &[agent, which])
                    .map(<[f64]>::to_vec)
                    .with_context(|| format!("no {which} episodes of {agent}"))
            };
            let paired = keys(&groups, 0)
                .into_iter()
                .map(|a| Ok((a.to_string(), arm(a, "pruned")?, arm(a, "unpruned")?)))
                .collect::<anyhow::Result<Vec<_>>>()?;
            rules::no_impact(&paired)
        }
        "appA" => {
            let t = own()?;
            let lr = t
                .strings("lr")?
                .iter()
                .map(|v| v.parse::<f32>().with_context(|| format!("lr `{v}`")))
                .collect::<anyhow::Result<Vec<f32>>>()?;
            let (batch, hidden, hits) = (
                t.floats("batch")?,
                t.floats("hidden")?,
                t.floats("total_hits")?,
            );
            let cells: Vec<rules::Cell> = (0..hits.len())
                .map(|i| (lr[i], batch[i] as usize, hidden[i] as usize, hits[i]))
                .collect();
            rules::hyperparameters(&cells)
        }
        _ => return Ok(None),
    };
    Ok(Some(j))
}
