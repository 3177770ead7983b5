//! The analysis commands: `summarize`, `replay`, `check`, `report`.

use crate::analysis::summarize::{self, BinSpec};
use crate::error::CommandError;
use clap::Args;
use std::path::PathBuf;

#[derive(Debug, Args)]
pub struct SummarizeArgs {
    /// Result directory written by `crosswind run`.
    dir: PathBuf,
    /// Also per bin of an input column: COLUMN:EDGE,EDGE,... (repeatable), e.g. wind_speed_mps:0,5,10,15.
    #[arg(long, value_name = "COLUMN:EDGES")]
    by: Vec<String>,
    /// Also write the summary as JSON to FILE.
    #[arg(long, value_name = "FILE")]
    json: Option<PathBuf>,
}

impl SummarizeArgs {
    pub fn run(self) -> Result<(), CommandError> {
        let by = self.by.iter().map(|b| BinSpec::parse(b)).collect::<Result<Vec<_>, _>>()?;
        let s = summarize::run(&self.dir, &by, self.json.as_deref())?;
        print!("{}", summarize::format_tables(&s));
        Ok(())
    }
}

#[derive(Debug, Args)]
pub struct ReplayArgs {
    /// Result directory written by `crosswind run`.
    dir: PathBuf,
    /// Trial index (0-based, the `trial` column).
    #[arg(long, value_name = "N")]
    trial: u64,
    /// Only this law (default: every law).
    #[arg(long, value_name = "LABEL")]
    law: Option<String>,
}

impl ReplayArgs {
    pub fn run(self) -> Result<(), CommandError> {
        let (replays, files) = crate::analysis::replay::run(&self.dir, self.trial, self.law.as_deref())?;
        let mut differ = Vec::new();
        for r in &replays {
            let same = r.identical();
            println!(
                "{:<16} peak |d| {:.6} m  effort {:.3}  status {}  {}",
                r.law,
                r.metrics.peak_abs_error_m,
                r.metrics.effort_u2,
                r.metrics.status.as_str(),
                if same { "identical to the table row" } else { "DIFFERS from the table row" }
            );
            if !same {
                differ.push(r.law.clone());
            }
        }
        for f in &files {
            println!("wrote {}", f.display());
        }
        if !differ.is_empty() {
            return Err(CommandError::Failed(format!(
                "replay of trial {} differs from trials.parquet for {}",
                self.trial,
                differ.join(", ")
            )));
        }
        Ok(())
    }
}

#[derive(Debug, Args)]
pub struct CheckArgs {
    /// Result directory written by `crosswind run`.
    dir: PathBuf,
    /// Thresholds file (TOML, [[gate]] tables).
    #[arg(long, value_name = "FILE")]
    thresholds: PathBuf,
}

impl CheckArgs {
    pub fn run(self) -> Result<(), CommandError> {
        let results = crate::analysis::check::run(&self.dir, &self.thresholds)?;
        for r in &results {
            println!("{}", r.line());
        }
        let failed = results.iter().filter(|r| !r.pass).count();
        println!("{} of {} gates passed", results.len() - failed, results.len());
        if failed > 0 {
            return Err(CommandError::Failed(format!("{failed} of {} gates failed", results.len())));
        }
        Ok(())
    }
}

#[derive(Debug, Args)]
pub struct ReportArgs {
    /// Result directory written by `crosswind run`.
    dir: PathBuf,
    /// Output folder (default: reports/<result folder name>).
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
}

impl ReportArgs {
    pub fn run(self) -> Result<(), CommandError> {
        let files = crate::analysis::report::run(&self.dir, self.out.as_deref())?;
        println!("report: {} ({} figures)", files.markdown.display(), files.figures.len());
        Ok(())
    }
}
