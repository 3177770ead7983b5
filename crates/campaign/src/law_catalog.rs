//! `crosswind laws`: every law with its parameters, units, defaults and source.
//!
//! The catalogue is made by the law registry ([`crate::laws::docs`]) from
//! each law's file, whose defaults are core's constants, so this listing
//! cannot drift from what a campaign actually runs (tested: writing a
//! documented default gives the law built without the key).

use serde::Serialize;
use std::fmt::Write as _;

/// What a documented default is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DefaultKind {
    /// A number or boolean, written as is in a campaign file.
    Literal,
    /// A name (an enum value), written quoted in a campaign file.
    Text,
    /// A description of where the value comes from (another key, the preset, ...).
    Derived,
}

#[derive(Debug, Clone, Serialize)]
pub struct ParamDoc {
    pub key: &'static str,
    pub unit: &'static str,
    pub default: String,
    pub meaning: &'static str,
    #[serde(skip)]
    pub kind: DefaultKind,
}

impl ParamDoc {
    /// A number key with a numeric default.
    pub fn number(key: &'static str, unit: &'static str, default: f64, meaning: &'static str) -> Self {
        Self { key, unit, default: default.to_string(), meaning, kind: DefaultKind::Literal }
    }

    /// A boolean key.
    pub fn flag(key: &'static str, default: bool, meaning: &'static str) -> Self {
        Self { key, unit: "", default: default.to_string(), meaning, kind: DefaultKind::Literal }
    }

    /// A key taking a name; `default` is core's default value, named as the
    /// campaign file writes it (its serde name).
    pub fn choice<T: Serialize>(key: &'static str, default: T, meaning: &'static str) -> Self {
        let name = match serde_json::to_value(default) {
            Ok(serde_json::Value::String(s)) => s,
            other => format!("{other:?}"),
        };
        Self::text(key, name, meaning)
    }

    /// A key taking a string, with the given default.
    pub fn text(key: &'static str, default: impl Into<String>, meaning: &'static str) -> Self {
        Self { key, unit: "", default: default.into(), meaning, kind: DefaultKind::Text }
    }

    /// A key whose default is not a fixed value (`default` says where it comes from).
    pub fn derived(key: &'static str, unit: &'static str, default: impl Into<String>, meaning: &'static str) -> Self {
        Self { key, unit, default: default.into(), meaning, kind: DefaultKind::Derived }
    }
}

#[derive(Debug, Clone, Serialize)]
pub struct LawDoc {
    /// Value of `law = "..."` in a campaign file (set by the registry).
    pub law: &'static str,
    pub title: &'static str,
    pub source: &'static str,
    pub law_equation: &'static str,
    pub parameters: Vec<ParamDoc>,
}

/// The catalogue, in the order `crosswind laws` prints it (the registry's).
pub fn catalog() -> Vec<LawDoc> {
    crate::laws::docs()
}

/// One block per law, for people.
pub fn format_text(docs: &[LawDoc]) -> String {
    let mut out = String::new();
    for d in docs {
        let _ = writeln!(out, "{} — {}", d.law, d.title);
        let _ = writeln!(out, "  source:   {}", d.source);
        let _ = writeln!(out, "  law:      {}", d.law_equation);
        let _ = writeln!(out, "  parameters:");
        for p in &d.parameters {
            let unit = if p.unit.is_empty() { String::new() } else { format!(" [{}]", p.unit) };
            let _ = writeln!(out, "    {:<36} default {:<24} {}", format!("{}{unit}", p.key), p.default, p.meaning);
        }
        out.push('\n');
    }
    out
}
