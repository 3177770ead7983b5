//! The `crosswind` command line: flags parsed by clap, then handed to the
//! library functions; errors come back typed and `main` formats them.

use crate::analysis::summarize::{self, BinSpec};
use crate::error::CliError;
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
    /// Join the shards of a sharded result (DIR/shard=K/) into DIR/trials.parquet and summary.parquet.
    Merge {
        /// The sharded result directory.
        dir: PathBuf,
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
        /// Continue an interrupted run: keep the finished waves (or shards) and run the rest.
        #[arg(long)]
        resume: bool,
        /// Run only shard K of N (0-based; contiguous blocks of trials) into DIR/shard=K/.
        /// Without it, SLURM_ARRAY_TASK_ID (or JOB_COMPLETION_INDEX with --shards) selects the shard.
        #[arg(long, value_name = "K/N")]
        shard: Option<String>,
        /// Number of shards, with JOB_COMPLETION_INDEX or SLURM_ARRAY_TASK_ID.
        #[arg(long, value_name = "N")]
        shards: Option<u64>,
        /// Never draw the progress bar.
        #[arg(long)]
        no_progress: bool,
    },
    /// Summarise a result: per-law statistics with confidence intervals and paired comparisons.
    Summarize {
        /// Result directory written by `crosswind run`.
        dir: PathBuf,
        /// Also per bin of an input column: COLUMN:EDGE,EDGE,... (repeatable), e.g. wind_speed_mps:0,5,10,15.
        #[arg(long, value_name = "COLUMN:EDGES")]
        by: Vec<String>,
        /// Also write the summary as JSON to FILE.
        #[arg(long, value_name = "FILE")]
        json: Option<PathBuf>,
    },
    /// Re-fly one trial of a result; writes DIR/replay/trial-N.parquet and SVG figures.
    Replay {
        /// Result directory written by `crosswind run`.
        dir: PathBuf,
        /// Trial index (0-based, the `trial` column).
        #[arg(long, value_name = "N")]
        trial: u64,
        /// Only this law (default: every law).
        #[arg(long, value_name = "LABEL")]
        law: Option<String>,
    },
    /// Check a result against gates in a thresholds file; exit 1 if any fails.
    Check {
        /// Result directory written by `crosswind run`.
        dir: PathBuf,
        /// Thresholds file (TOML, [[gate]] tables).
        #[arg(long, value_name = "FILE")]
        thresholds: PathBuf,
    },
    /// Write a Markdown report with SVG figures for a result.
    Report {
        /// Result directory written by `crosswind run`.
        dir: PathBuf,
        /// Output folder (default: reports/<result folder name>).
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
    },
}

/// Parses the process arguments and runs the command.
pub fn main() -> Result<(), CliError> {
    let cli = Cli::parse();
    match cli.command {
        Command::Paper { json, out_dir, no_figures } => {
            let rows = crate::paper_cmd::run(if no_figures { None } else { Some(&out_dir) }, json.as_deref())?;
            print!("{}", crate::paper_cmd::table(&rows).plain());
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
        Command::Merge { dir } => {
            let report = runner::merge(&dir)?;
            print!("{}", format_table(&report.summary));
            eprintln!(
                "crosswind: merged {}, {} → {}",
                count(report.shards, "shard"),
                count(report.rows, "row"),
                dir.join(runner::TRIALS_FILE).display()
            );
            Ok(())
        }
        Command::Run { file, out, threads, trials, force, resume, shard, shards, no_progress } => {
            let shard = match shard {
                Some(s) => Some(crate::shard::ShardSpec::parse(&s)?),
                None => crate::shard::ShardSpec::from_env(shards, |k| std::env::var(k).ok())?,
            };
            let mut campaign = Campaign::load(&file)?;
            if let Some(n) = trials {
                campaign = campaign.with_trial_argument(n)?;
            }
            for w in &campaign.warnings {
                eprintln!("warning: {w}");
            }
            let opts = RunOptions {
                out,
                threads,
                force,
                resume,
                shard,
                progress: !no_progress && std::io::stderr().is_terminal(),
            };
            let report = runner::run(&campaign, &opts)?;
            if report.resumed_trials > 0 {
                eprintln!("crosswind: resumed: {} already done and verified", count(report.resumed_trials, "trial"));
            }
            if let Some(s) = opts.shard {
                eprintln!(
                    "crosswind: shard {s}: {} × {} in {:.2} s → {} (join the shards with `crosswind merge`)",
                    count(report.trials, "trial"),
                    count(report.laws as u64, "law"),
                    report.wall_s,
                    report.out_dir.display()
                );
                return Ok(());
            }
            print!("{}", format_table(&report.summary));
            eprintln!(
                "crosswind: {} × {} in {:.2} s ({:.0} trials/s, {}) → {}",
                count(report.trials, "trial"),
                count(report.laws as u64, "law"),
                report.wall_s,
                report.trials_per_s(),
                count(report.threads as u64, "thread"),
                report.out_dir.display()
            );
            Ok(())
        }
        Command::Summarize { dir, by, json } => {
            let by = by.iter().map(|b| BinSpec::parse(b)).collect::<Result<Vec<_>, _>>()?;
            let s = summarize::run(&dir, &by, json.as_deref())?;
            print!("{}", summarize::format_tables(&s));
            Ok(())
        }
        Command::Replay { dir, trial, law } => {
            let (replays, files) = crate::analysis::replay::run(&dir, trial, law.as_deref())?;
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
                return Err(CliError::Failed(format!(
                    "replay of trial {trial} differs from trials.parquet for {}",
                    differ.join(", ")
                )));
            }
            Ok(())
        }
        Command::Report { dir, out } => {
            let files = crate::analysis::report::run(&dir, out.as_deref())?;
            println!("report: {} ({} figures)", files.markdown.display(), files.figures.len());
            Ok(())
        }
        Command::Check { dir, thresholds } => {
            let results = crate::analysis::check::run(&dir, &thresholds)?;
            for r in &results {
                println!("{}", r.line());
            }
            let failed = results.iter().filter(|r| !r.pass).count();
            println!("{} of {} gates passed", results.len() - failed, results.len());
            if failed > 0 {
                return Err(CliError::Failed(format!("{failed} of {} gates failed", results.len())));
            }
            Ok(())
        }
    }
}

/// "1 law", "2 laws".
fn count(n: u64, noun: &str) -> String {
    if n == 1 { format!("1 {noun}") } else { format!("{n} {noun}s") }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    #[test]
    fn cli_definition_is_consistent() {
        Cli::command().debug_assert();
    }

    #[test]
    fn counts_agree_in_number() {
        assert_eq!(count(1, "thread"), "1 thread");
        assert_eq!(count(2, "law"), "2 laws");
        assert_eq!(count(0, "trial"), "0 trials");
    }
}
