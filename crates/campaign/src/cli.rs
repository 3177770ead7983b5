//! The `crosswind` command line: flags parsed by clap, then handed to the
//! library functions; errors come back typed and `main` formats them.

use crate::error::{CliError, InputError};
use crate::output::summary::format_table;
use crate::runner::{self, RunOptions};
use crate::spec::Campaign;
use clap::{Parser, Subcommand};
use std::io::IsTerminal;
use std::path::PathBuf;

#[derive(Debug, Parser)]
#[command(
    name = "crosswind",
    version,
    about = "Monte Carlo robustness analysis of fixed-wing path-following guidance in high winds"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Reproduce the seed paper's eight scenarios (Ratnoo, Sujit & Kothari 2011) and its table.
    Paper {
        /// Also write the rows as a JSON array to FILE.
        #[arg(long, value_name = "FILE")]
        json: Option<PathBuf>,
        /// Folder for the SVG figures and README.md.
        #[arg(long, value_name = "DIR", default_value = "reports/paper")]
        out_dir: PathBuf,
        /// Print the table only; write no figures.
        #[arg(long)]
        no_figures: bool,
    },
    /// List every guidance law with its parameters, units, defaults and source.
    Laws {
        /// Print JSON for tools instead of text.
        #[arg(long)]
        json: bool,
    },
    /// Run a Monte Carlo campaign file and write Parquet tables.
    Run {
        /// Campaign file (TOML).
        file: PathBuf,
        /// Result directory (default: results/<name>).
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// Worker threads (default: all cores).
        #[arg(long, value_name = "N")]
        threads: Option<usize>,
        /// Run this many trials instead of the file's `trials` (the first N trials of the campaign).
        #[arg(long, value_name = "N")]
        trials: Option<u64>,
        /// Replace an existing result directory.
        #[arg(long)]
        force: bool,
        /// Never draw the progress bar.
        #[arg(long)]
        no_progress: bool,
    },
}

/// Parses the process arguments and runs the command.
pub fn main() -> Result<(), CliError> {
    let cli = Cli::parse();
    match cli.command {
        Command::Paper { json, out_dir, no_figures } => {
            let rows = crate::paper_cmd::run(if no_figures { None } else { Some(&out_dir) }, json.as_deref())?;
            print!("{}", crate::paper_cmd::format_rows(&rows));
            let bad: Vec<_> = rows.iter().filter(|r| !r.within_tolerance).collect();
            let strict = rows.iter().filter(|r| r.within_five_percent).count();
            println!(
                "{strict} of {} rows within ±5 % of the paper; {} outside the accepted range",
                rows.len(),
                bad.len()
            );
            if !no_figures {
                println!("figures and report: {}", out_dir.join("README.md").display());
            }
            if !bad.is_empty() {
                return Err(CliError::Failed(format!("{} rows out of tolerance", bad.len())));
            }
            Ok(())
        }
        Command::Laws { json } => {
            let docs = crate::law_catalog::catalog();
            if json {
                println!("{}", serde_json::to_string_pretty(&docs).map_err(|e| CliError::Runtime(e.into()))?);
            } else {
                print!("{}", crate::law_catalog::format_text(&docs));
            }
            Ok(())
        }
        Command::Run { file, out, threads, trials, force, no_progress } => {
            let mut campaign = Campaign::load(&file)?;
            if let Some(n) = trials {
                if n == 0 {
                    return Err(InputError::Argument("--trials: must be at least 1".into()).into());
                }
                campaign = campaign.with_trials(n);
            }
            for w in &campaign.warnings {
                eprintln!("warning: {w}");
            }
            let opts = RunOptions { out, threads, force, progress: !no_progress && std::io::stderr().is_terminal() };
            let report = runner::run(&campaign, &opts)?;
            print!("{}", format_table(&report.summary));
            eprintln!(
                "crosswind: {} trials × {} laws in {:.2} s ({:.0} trials/s, {} threads) → {}",
                report.trials,
                report.laws,
                report.wall_s,
                report.trials_per_s(),
                report.threads,
                report.out_dir.display()
            );
            Ok(())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    #[test]
    fn cli_definition_is_consistent() {
        Cli::command().debug_assert();
    }
}
