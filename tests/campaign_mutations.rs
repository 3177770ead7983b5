//! End-to-end: a corpus of campaign files mutated programmatically from
//! every shipped campaign — each leaf of every table given a wrong type, an
//! unknown name, or a number out of range — must each be refused with exit
//! status 2 and one message that names the mutated key (its innermost
//! part) and a line, speaks no serde internals, prints no 300-digit
//! number, does not panic, and creates no output.

mod common;

use common::*;
use crosswind_campaign::spec::Campaign;
use toml::{Table, Value};

/// A key path as crosswind prints it (`law[2].q22`) and the mutated file.
struct Mutation {
    key: String,
    /// The part of the key the message must name.
    leaf: String,
    what: &'static str,
    text: String,
}

/// Free-text keys: any string is valid there.
const FREE_TEXT: [&str; 3] = ["description", "label", "name"];

/// Every leaf of `table` (recursing through tables and arrays), as
/// (key path, leaf name, value).
fn leaves(prefix: &str, v: &Value, leaf: &str, out: &mut Vec<(String, String, Value)>) {
    match v {
        Value::Table(t) => {
            for (k, x) in t {
                let p = if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") };
                leaves(&p, x, k, out);
            }
        }
        Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                leaves(&format!("{prefix}[{i}]"), x, leaf, out);
            }
        }
        _ => out.push((prefix.to_string(), leaf.to_string(), v.clone())),
    }
}

/// `root` with the leaf at `key` replaced by `new`.
fn replaced(root: &Table, key: &str, new: Value) -> Table {
    fn go(v: &mut Value, path: &[&str], new: Value) {
        let (head, rest) = (path[0], &path[1..]);
        let (name, index) = match head.split_once('[') {
            Some((n, i)) => (n, Some(i.trim_end_matches(']').parse::<usize>().unwrap())),
            None => (head, None),
        };
        let mut slot = v.as_table_mut().unwrap().get_mut(name).unwrap();
        if let Some(i) = index {
            slot = &mut slot.as_array_mut().unwrap()[i];
        }
        if rest.is_empty() { *slot = new } else { go(slot, rest, new) }
    }
    let mut v = Value::Table(root.clone());
    let path: Vec<&str> = key.split('.').collect();
    go(&mut v, &path, new);
    match v {
        Value::Table(t) => t,
        _ => unreachable!(),
    }
}

fn corpus() -> Vec<Mutation> {
    let mut out = Vec::new();
    let mut files: Vec<_> = std::fs::read_dir(root().join("campaigns"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml") && !p.to_string_lossy().ends_with(".thresholds.toml"))
        .collect();
    files.sort();
    assert!(files.len() >= 8, "{files:?}");
    for f in files {
        let text = std::fs::read_to_string(&f).unwrap();
        let table: Table = toml::from_str(&text).unwrap();
        // The base is valid, as written and as re-serialised: every refusal
        // below is the mutation's doing.
        for t in [text.clone(), toml::to_string(&table).unwrap()] {
            if let Err(e) = Campaign::from_text(&t, &f) {
                panic!("{}: the unmutated campaign is refused: {e}", f.display());
            }
        }
        let mut all = Vec::new();
        leaves("", &Value::Table(table.clone()), "", &mut all);
        for (key, leaf, v) in all {
            let mut muts: Vec<(&'static str, Value)> = Vec::new();
            match &v {
                Value::Integer(_) | Value::Float(_) => {
                    muts.push(("wrong type (string)", Value::String("abc".into())));
                    muts.push(("wrong type (boolean)", Value::Boolean(true)));
                    muts.push(("out of range (nan)", Value::Float(f64::NAN)));
                    muts.push(("out of range (-1e308)", Value::Float(-1e308)));
                }
                Value::String(_) if FREE_TEXT.contains(&leaf.as_str()) => {
                    muts.push(("wrong type (number)", Value::Float(1.5)));
                }
                Value::String(_) => {
                    muts.push(("wrong type (boolean)", Value::Boolean(false)));
                    muts.push(("unknown name", Value::String("widdershins".into())));
                }
                Value::Boolean(_) => muts.push(("wrong type (string)", Value::String("yes".into()))),
                _ => {}
            }
            for (what, new) in muts {
                let text = toml::to_string(&replaced(&table, &key, new)).unwrap();
                out.push(Mutation {
                    key: format!("{}: {key}", f.file_name().unwrap().to_string_lossy()),
                    leaf: leaf.clone(),
                    what,
                    text,
                });
            }
        }
    }
    out
}

#[test]
fn every_mutation_of_every_shipped_campaign_is_refused_clearly() {
    let corpus = corpus();
    assert!(corpus.len() > 500, "only {} mutations", corpus.len());
    let tmp = TempDir::new("mutations");
    let file = tmp.path().join("m.toml");
    let out = tmp.path().join("out");
    let mut failures = Vec::new();
    for m in &corpus {
        std::fs::write(&file, &m.text).unwrap();
        let o = crosswind(&["run", file.to_str().unwrap(), "--out", out.to_str().unwrap(), "--no-progress"]);
        let err = stderr(&o);
        let mut problems = Vec::new();
        if o.status.code() != Some(2) {
            problems.push(format!("exit {:?}", o.status.code()));
        }
        if err.trim().lines().count() != 1 {
            problems.push("not one line".into());
        }
        if !err.contains(&m.leaf) {
            problems.push(format!("does not name `{}`", m.leaf));
        }
        if !err.contains("(line ") {
            problems.push("no line".into());
        }
        for leak in ["untagged", "internally tagged", "variant of", "panicked", "00000000000000000000"] {
            if err.contains(leak) {
                problems.push(format!("says {leak:?}"));
            }
        }
        if out.exists() || std::fs::read_dir(tmp.path()).unwrap().count() != 1 {
            problems.push("wrote output".into());
            let _ = std::fs::remove_dir_all(&out);
        }
        if !problems.is_empty() {
            failures.push(format!("{} ({}): {}\n    {}", m.key, m.what, problems.join(", "), err.trim()));
        }
    }
    assert!(failures.is_empty(), "{} of {} mutations:\n{}", failures.len(), corpus.len(), failures.join("\n"));
}
