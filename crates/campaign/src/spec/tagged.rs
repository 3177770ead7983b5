//! Two-step parsing of the campaign file's tagged tables (`[[law]]` by
//! `law`, `[path]` and `[wind_schedule]` by `type`, distributions by `dist`,
//! and the severity that is a name or a list).
//!
//! serde's internally tagged and untagged enums buffer the table before
//! choosing a variant, so an error inside them loses its key path (`law[2]:
//! invalid type: boolean` instead of `law[2].q2: …`) and speaks of serde
//! itself ("internally tagged enum LawSpec", "did not match any variant of
//! untagged enum"). Here the table is first read as a [`toml::Value`], the
//! tag picks the variant, and the variant's own struct is read from the
//! rest with [`serde_path_to_error`]. The inner key path travels in the
//! error message before [`PATH_SEP`]; [`split_path`] takes it out again
//! at the top (`spec::parse_toml`), so every message names the innermost key.

use serde::de::DeserializeOwned;
use serde::{Deserialize, Deserializer};
use toml::Value;

/// Separates an inner key path from the message in a custom serde error.
pub const PATH_SEP: char = '\u{1f}';

/// Splits `inner<SEP>message` into (`inner`, `message`); no separator: ("", message).
pub fn split_path(msg: &str) -> (&str, &str) {
    match msg.split_once(PATH_SEP) {
        Some((p, m)) => (p, m),
        None => ("", msg),
    }
}

/// `a` + `b` as a key path (`a.b`, or `a[0]` when `b` is an index).
pub fn join_path(a: &str, b: &str) -> String {
    match (a.is_empty(), b.is_empty()) {
        (true, _) => b.to_string(),
        (_, true) => a.to_string(),
        _ if b.starts_with('[') => format!("{a}{b}"),
        _ => format!("{a}.{b}"),
    }
}

/// An error at inner key path `path` (relative to the value being read).
pub fn at<E: serde::de::Error>(path: &str, msg: impl std::fmt::Display) -> E {
    let (inner, m) = split_path_owned(&msg.to_string());
    E::custom(format!("{}{PATH_SEP}{m}", join_path(path, &inner)))
}

fn split_path_owned(msg: &str) -> (String, String) {
    let (p, m) = split_path(msg);
    (p.to_string(), m.to_string())
}

/// What a value is, for "expected …, got …" messages.
pub fn describe(v: &Value) -> String {
    match v {
        Value::String(s) => format!("string {s:?}"),
        Value::Integer(i) => format!("integer {i}"),
        Value::Float(f) => format!("number {}", super::limits::num(*f)),
        Value::Boolean(b) => format!("boolean {b}"),
        Value::Datetime(d) => format!("datetime {d}"),
        Value::Array(_) => "an array".into(),
        Value::Table(_) => "a table".into(),
    }
}

/// Reads `value` as `T`, keeping the key path of any error inside it.
pub fn inner<T: DeserializeOwned, E: serde::de::Error>(value: Value) -> Result<T, E> {
    serde_path_to_error::deserialize::<_, T>(value).map_err(|e| {
        let path = e.path().to_string();
        let path = if path == "." { String::new() } else { path };
        at(&path, e.into_inner().message())
    })
}

/// A tagged table: checks it is a table, takes out `tag` (which must be a
/// string among `variants`), and returns the tag and the rest of the table.
pub fn split_tag<'de, D: Deserializer<'de>>(
    d: D,
    tag: &'static str,
    variants: &'static [&'static str],
) -> Result<(String, Value), D::Error> {
    let v = Value::deserialize(d)?;
    take_tag(v, tag, variants)
}

fn one_of(variants: &[&str]) -> String {
    variants.iter().map(|v| format!("`{v}`")).collect::<Vec<_>>().join(", ")
}

pub fn take_tag<E: serde::de::Error>(
    v: Value,
    tag: &'static str,
    variants: &'static [&'static str],
) -> Result<(String, Value), E> {
    let Value::Table(mut t) = v else {
        return Err(E::custom(format!(
            "expected a table with a `{tag}` key (one of {}), got {}",
            one_of(variants),
            describe(&v)
        )));
    };
    let name = match t.remove(tag) {
        None => return Err(at(tag, format!("missing; expected one of {}", one_of(variants)))),
        Some(Value::String(s)) => s,
        Some(other) => {
            return Err(at(tag, format!("invalid type: {}, expected one of {}", describe(&other), one_of(variants))));
        }
    };
    if !variants.contains(&name.as_str()) {
        return Err(at(tag, format!("unknown variant `{name}`, expected one of {}", one_of(variants))));
    }
    Ok((name, Value::Table(t)))
}
