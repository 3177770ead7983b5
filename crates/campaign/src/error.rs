//! Errors of the campaign layer: bad input (exit status 2) versus failures
//! while running (exit status 1). The CLI formats them; libraries return them.

use crate::spec::limits::shorten_numbers;
use std::ops::Range;
use std::path::{Path, PathBuf};
use thiserror::Error;
use toml::de::{DeTable, DeValue};

/// Input the user must fix: a campaign or thresholds file, or an argument.
/// Displayed as one line: `FILE: KEY: problem`.
#[derive(Debug, Error)]
pub enum InputError {
    #[error("{file}: cannot read: {source}")]
    Read { file: PathBuf, source: std::io::Error },
    #[error("{file}: {}{message}{}", key_prefix(.key), location(*.line))]
    Invalid { file: PathBuf, key: String, message: String, line: Option<(usize, usize)> },
    #[error("{0}")]
    Argument(String),
}

fn key_prefix(key: &str) -> String {
    if key.is_empty() { String::new() } else { format!("{key}: ") }
}

fn location(line: Option<(usize, usize)>) -> String {
    match line {
        Some((l, c)) => format!(" (line {l}, column {c})"),
        None => String::new(),
    }
}

impl InputError {
    pub fn read(file: &Path, source: std::io::Error) -> Self {
        InputError::Read { file: file.to_path_buf(), source }
    }

    pub fn invalid(file: &Path, key: &str, message: impl Into<String>) -> Self {
        let message = shorten_numbers(&message.into());
        InputError::Invalid { file: file.to_path_buf(), key: key.to_string(), message, line: None }
    }

    /// A TOML syntax error (before any key could be read).
    pub fn syntax(file: &Path, text: &str, e: &toml::de::Error) -> Self {
        Self::toml(file, text, String::new(), e)
    }

    /// A TOML error at a key path.
    pub fn toml(file: &Path, text: &str, key: String, e: &toml::de::Error) -> Self {
        Self::toml_at(file, text, key, e.message(), e.span())
    }

    /// An error at key path `key`: the line is that of the innermost part of
    /// the key found in `text` (for an unknown field, the field itself),
    /// else that of `span`. Numbers of more than 15 digits are shortened.
    pub fn toml_at(file: &Path, text: &str, key: String, message: &str, span: Option<Range<usize>>) -> Self {
        let message = shorten_numbers(message.trim()).replace('\n', " ");
        let unknown = message
            .strip_prefix("unknown field `")
            .and_then(|r| r.split_once('`'))
            .map(|(f, _)| crate::spec::tagged::join_path(&key, f));
        let line = unknown
            .and_then(|k| locate(text, &k))
            .or_else(|| if key.is_empty() { None } else { locate(text, &key) })
            .or_else(|| span.map(|s| line_col(text, s.start)));
        InputError::Invalid { file: file.to_path_buf(), key, message, line }
    }

    /// Adds the line of the key to an error that has none (validation
    /// errors are found after parsing, from the key path alone).
    pub fn with_line_from(self, text: &str) -> Self {
        match self {
            InputError::Invalid { file, key, message, line: None } => {
                let line = locate(text, &key);
                InputError::Invalid { file, key, message, line }
            }
            other => other,
        }
    }

    /// The key path, if any (for tests).
    pub fn key(&self) -> Option<&str> {
        match self {
            InputError::Invalid { key, .. } => Some(key),
            _ => None,
        }
    }
}

/// The (line, column) of the innermost part of key path `key`
/// (`law[2].q2`, `sample.offset_cross_m.mean`) that `text` holds.
pub fn locate(text: &str, key: &str) -> Option<(usize, usize)> {
    let doc = DeTable::parse(text).ok()?;
    let mut span: Option<Range<usize>> = None;
    let mut table: Option<&DeTable<'_>> = Some(doc.get_ref());
    let mut value: Option<&DeValue<'_>> = None;
    for seg in segments(key) {
        match seg {
            Seg::Key(k) => {
                let Some(t) = table.or_else(|| value.and_then(|v| v.as_table())) else { break };
                let Some((kk, v)) = t.iter().find(|(kk, _)| kk.get_ref().as_ref() == k) else { break };
                span = Some(kk.span());
                value = Some(v.get_ref());
                table = None;
            }
            Seg::Index(i) => {
                let Some(item) = value.and_then(|v| v.as_array()).and_then(|a| a.get(i)) else { break };
                span = Some(item.span());
                value = Some(item.get_ref());
            }
        }
    }
    span.map(|s| line_col(text, s.start))
}

enum Seg<'a> {
    Key(&'a str),
    Index(usize),
}

fn segments(key: &str) -> Vec<Seg<'_>> {
    let mut out = Vec::new();
    for part in key.split('.').filter(|p| !p.is_empty()) {
        let (name, rest) = part.split_once('[').map(|(n, r)| (n, Some(r))).unwrap_or((part, None));
        if !name.is_empty() {
            out.push(Seg::Key(name));
        }
        if let Some(rest) = rest {
            for idx in rest.split('[') {
                if let Ok(i) = idx.trim_end_matches(']').parse() {
                    out.push(Seg::Index(i));
                }
            }
        }
    }
    out
}

/// 1-based line and column of byte `offset` of `text`.
pub fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let mut offset = offset.min(text.len());
    while !text.is_char_boundary(offset) {
        offset -= 1;
    }
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let col = before.rfind('\n').map(|i| before.len() - i).unwrap_or(before.len() + 1);
    (line, col)
}

/// Anything that stops a command (`run`, `merge`, `summarize`, ...): the
/// library functions behind the commands return it, `main` prints it and
/// exits with [`CommandError::exit_code`]. Not tied to the CLI: the same
/// functions are called from tests and could be from another front end.
#[derive(Debug, Error)]
pub enum CommandError {
    /// Exit status 2.
    #[error(transparent)]
    Input(#[from] InputError),
    /// Exit status 1 (I/O, Parquet, ...).
    #[error(transparent)]
    Runtime(#[from] anyhow::Error),
    /// Exit status 1 with a message already printed (e.g. a failed gate).
    #[error("{0}")]
    Failed(String),
    /// Stopped by Ctrl-C or SIGTERM; exit status 130. Says how to resume.
    #[error("{0}")]
    Interrupted(String),
}

impl CommandError {
    pub fn exit_code(&self) -> i32 {
        match self {
            CommandError::Input(_) => 2,
            CommandError::Runtime(_) | CommandError::Failed(_) => 1,
            CommandError::Interrupted(_) => 130,
        }
    }
}
