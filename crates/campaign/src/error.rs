//! Errors of the campaign layer: bad input (exit status 2) versus failures
//! while running (exit status 1). The CLI formats them; libraries return them.

use std::path::{Path, PathBuf};
use thiserror::Error;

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
        InputError::Invalid { file: file.to_path_buf(), key: key.to_string(), message: message.into(), line: None }
    }

    /// A TOML syntax error (before any key could be read).
    pub fn syntax(file: &Path, text: &str, e: &toml::de::Error) -> Self {
        Self::toml(file, text, String::new(), e)
    }

    /// A TOML error at a key path.
    pub fn toml(file: &Path, text: &str, key: String, e: &toml::de::Error) -> Self {
        let line = e.span().map(|s| line_col(text, s.start));
        let message = e.message().trim().replace('\n', " ");
        InputError::Invalid { file: file.to_path_buf(), key, message, line }
    }

    /// The key path, if any (for tests).
    pub fn key(&self) -> Option<&str> {
        match self {
            InputError::Invalid { key, .. } => Some(key),
            _ => None,
        }
    }
}

fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let col = before.rfind('\n').map(|i| before.len() - i).unwrap_or(before.len() + 1);
    (line, col)
}

/// Anything that stops a command.
#[derive(Debug, Error)]
pub enum CliError {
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

impl CliError {
    pub fn exit_code(&self) -> i32 {
        match self {
            CliError::Input(_) => 2,
            CliError::Runtime(_) | CliError::Failed(_) => 1,
            CliError::Interrupted(_) => 130,
        }
    }
}
