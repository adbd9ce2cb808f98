//! The CSV tables experiments write, read back by column name (the verdict check, and the
//! curves that compare with another curve's `metrics.csv`), and the per-episode tables the
//! paired verdicts are recomputed from.

use anyhow::Context as _;
use std::path::{Path, PathBuf};

/// A CSV file: its header and rows of text fields.
pub struct Table {
    path: PathBuf,
    header: Vec<String>,
    rows: Vec<Vec<String>>,
}

impl Table {
    /// Reads `path`.
    pub fn read(path: &Path) -> anyhow::Result<Table> {
        let text =
            std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
        Table::parse(&text, path)
    }

    /// Parses `text`, named `path` in errors.
    pub fn parse(text: &str, path: &Path) -> anyhow::Result<Table> {
        let mut r = csv::ReaderBuilder::new().from_reader(text.as_bytes());
        let header = r
            .headers()
            .with_context(|| format!("{}: no header", path.display()))?
            .iter()
            .map(String::from)
            .collect();
        let rows = r
            .records()
            .map(|rec| rec.map(|rec| rec.iter().map(String::from).collect()))
            .collect::<Result<Vec<Vec<String>>, _>>()
            .with_context(|| format!("{}: a malformed row", path.display()))?;
        Ok(Table {
            path: path.to_path_buf(),
            header,
            rows,
        })
    }

    /// The header's names.
    pub fn header(&self) -> &[String] {
        &self.header
    }

    fn column(&self, name: &str) -> anyhow::Result<usize> {
        self.header
            .iter()
            .position(|h| h == name)
            .with_context(|| format!("{}: no column `{name}`", self.path.display()))
    }

    /// The text of column `name`, row by row.
    pub fn strings(&self, name: &str) -> anyhow::Result<Vec<&str>> {
        let k = self.column(name)?;
        Ok(self.rows.iter().map(|r| r[k].as_str()).collect())
    }

    /// Column `name` as numbers.
    pub fn floats(&self, name: &str) -> anyhow::Result<Vec<f64>> {
        let k = self.column(name)?;
        self.rows
            .iter()
            .enumerate()
            .map(|(i, r)| {
                r[k].parse::<f64>().with_context(|| {
                    format!(
                        "{}: row {}, column `{name}`: not a number: `{}`",
                        self.path.display(),
                        i + 2,
                        r[k]
                    )
                })
            })
            .collect()
    }
}

/// The distinct values of `keys` in order of first appearance.
pub fn distinct<'a>(keys: &[&'a str]) -> Vec<&'a str> {
    let mut seen: Vec<&str> = Vec::new();
    for &k in keys {
        if !seen.contains(&k) {
            seen.push(k);
        }
    }
    seen
}

/// A per-episode table: the key columns `keys`, then `episode` and `hits`, one row an episode
/// of every series (`(key values, hits per episode)`), fields quoted.
pub fn episodes_csv<'a>(
    keys: &[&str],
    series: impl IntoIterator<Item = (Vec<String>, &'a [f64])>,
) -> anyhow::Result<String> {
    let mut w = csv::WriterBuilder::new()
        .quote_style(csv::QuoteStyle::NonNumeric)
        .terminator(csv::Terminator::Any(b'\n'))
        .from_writer(Vec::new());
    let mut head: Vec<&str> = keys.to_vec();
    head.extend(["episode", "hits"]);
    w.write_record(&head)?;
    for (values, hits) in series {
        anyhow::ensure!(values.len() == keys.len(), "one value a key column");
        for (i, h) in hits.iter().enumerate() {
            let mut row = values.clone();
            row.push(i.to_string());
            row.push(h.to_string());
            w.write_record(&row)?;
        }
    }
    Ok(String::from_utf8(w.into_inner()?)?)
}

/// Writes [`episodes_csv`] to `DIR/<file>` and returns `file`, for the outcome's files.
pub fn write_episodes<'a>(
    io: &crate::experiment::Io,
    file: &str,
    keys: &[&str],
    series: impl IntoIterator<Item = (Vec<String>, &'a [f64])>,
) -> anyhow::Result<String> {
    pong_run::files::write_text(&io.path(file), &episodes_csv(keys, series)?)?;
    Ok(file.to_string())
}

/// The hits of a per-episode table grouped by the values of `keys`, groups in order of first
/// appearance: `(key values, hits)`.
pub fn episodes_by(t: &Table, keys: &[&str]) -> anyhow::Result<Vec<(Vec<String>, Vec<f64>)>> {
    let cols: Vec<Vec<&str>> = keys
        .iter()
        .map(|k| t.strings(k))
        .collect::<anyhow::Result<_>>()?;
    let hits = t.floats("hits")?;
    let mut groups: Vec<(Vec<String>, Vec<f64>)> = Vec::new();
    for (i, h) in hits.into_iter().enumerate() {
        let key: Vec<String> = cols.iter().map(|c| c[i].to_string()).collect();
        match groups.iter_mut().find(|(k, _)| *k == key) {
            Some((_, v)) => v.push(h),
            None => groups.push((key, vec![h])),
        }
    }
    Ok(groups)
}

/// The hits of the group of [`episodes_by`] whose key values are `key`.
pub fn group<'a>(groups: &'a [(Vec<String>, Vec<f64>)], key: &[&str]) -> Option<&'a [f64]> {
    groups
        .iter()
        .find(|(k, _)| k.iter().map(String::as_str).eq(key.iter().copied()))
        .map(|(_, v)| v.as_slice())
}

/// The distinct values of key column `col` of [`episodes_by`]'s groups, in order of first
/// appearance.
pub fn keys(groups: &[(Vec<String>, Vec<f64>)], col: usize) -> Vec<&str> {
    distinct(
        &groups
            .iter()
            .map(|(k, _)| k[col].as_str())
            .collect::<Vec<_>>(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn episodes_round_trip_with_commas_in_names() {
        let a = [1.0, 2.0, 15.0];
        let b = [0.0, 3.0];
        let text = episodes_csv(
            &["budget", "line"],
            [
                (vec!["1 ms".into(), "DVN + search, D = 20".into()], &a[..]),
                (vec!["1 ms".into(), "greedy".into()], &b[..]),
            ],
        )
        .unwrap();
        let t = Table::parse(&text, Path::new("x.csv")).unwrap();
        assert_eq!(t.header(), ["budget", "line", "episode", "hits"]);
        let g = episodes_by(&t, &["line"]).unwrap();
        assert_eq!(g[0].0, vec!["DVN + search, D = 20".to_string()]);
        assert_eq!(g[0].1, a);
        assert_eq!(g[1].1, b);
        assert_eq!(group(&g, &["greedy"]), Some(&b[..]));
        assert_eq!(group(&g, &["none"]), None);
        assert_eq!(keys(&g, 0), ["DVN + search, D = 20", "greedy"]);
        assert!(t.floats("line").unwrap_err().to_string().contains("row 2"));
        assert!(t.strings("nope").is_err());
        assert_eq!(distinct(&["a", "b", "a", "c"]), ["a", "b", "c"]);
    }
}
