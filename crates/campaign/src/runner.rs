//! The campaign runner: trials in parallel (rayon), rows streamed in order to
//! Parquet, the result directory renamed into place only when complete.
//!
//! Trials are processed in *waves* of consecutive indices. Within a wave
//! rayon runs trials on any thread in any order, and the indexed `collect`
//! restores trial order; a writer thread turns each finished wave into one
//! row group while the next wave computes. Memory is bounded by two waves,
//! whatever the trial count, and the bytes written do not depend on the
//! thread count.

use crate::error::{CliError, InputError};
use crate::output::summary::{self, LawSummary};
use crate::output::trials::{TableBuilder, TrialsWriter};
use crate::spec::Campaign;
use crate::trial::{LANES, TrialResult, run_trial_group};
use anyhow::{Context, anyhow};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::mpsc::sync_channel;
use std::time::Instant;

/// Trials per wave (one row group of `trials.parquet` per wave).
pub const WAVE_TRIALS: u64 = 4096;

/// How to run.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// Result directory; default `results/<name>`.
    pub out: Option<PathBuf>,
    /// Worker threads; default: all cores.
    pub threads: Option<usize>,
    /// Replace an existing result.
    pub force: bool,
    /// Draw a progress bar (only when stderr is a terminal anyway).
    pub progress: bool,
}

/// What a finished run reports.
#[derive(Debug, Clone)]
pub struct RunReport {
    pub out_dir: PathBuf,
    pub trials: u64,
    pub laws: usize,
    pub rows: u64,
    pub wall_s: f64,
    pub threads: usize,
    pub summary: Vec<LawSummary>,
}

impl RunReport {
    pub fn trials_per_s(&self) -> f64 {
        self.trials as f64 / self.wall_s.max(1e-9)
    }
}

pub const TRIALS_FILE: &str = "trials.parquet";
pub const SUMMARY_FILE: &str = "summary.parquet";
pub const CAMPAIGN_FILE: &str = "campaign.toml";

/// Runs a campaign into its result directory.
pub fn run(campaign: &Campaign, opts: &RunOptions) -> Result<RunReport, CliError> {
    let out_dir = opts.out.clone().unwrap_or_else(|| Path::new("results").join(&campaign.name));
    if out_dir.exists() && !opts.force {
        return Err(InputError::Argument(format!(
            "{}: a result already exists; pass --force to replace it, or --out DIR to write elsewhere",
            out_dir.display()
        ))
        .into());
    }
    if let Some(0) = opts.threads {
        return Err(InputError::Argument("--threads: must be at least 1".into()).into());
    }
    let parent = out_dir.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    std::fs::create_dir_all(parent)
        .with_context(|| format!("creating {}", parent.display()))
        .map_err(CliError::Runtime)?;
    let dir_name = out_dir
        .file_name()
        .ok_or_else(|| InputError::Argument(format!("--out {}: not a directory name", out_dir.display())))?;
    let partial = parent.join(format!(".{}.partial-{}", dir_name.to_string_lossy(), std::process::id()));
    if partial.exists() {
        std::fs::remove_dir_all(&partial).map_err(|e| CliError::Runtime(e.into()))?;
    }
    std::fs::create_dir_all(&partial)
        .with_context(|| format!("creating {}", partial.display()))
        .map_err(CliError::Runtime)?;

    let result = run_into(campaign, opts, &partial);
    match result {
        Ok((rows, wall_s, threads, summary)) => {
            replace_dir(&partial, &out_dir).map_err(CliError::Runtime)?;
            Ok(RunReport {
                out_dir,
                trials: campaign.trials,
                laws: campaign.laws.len(),
                rows,
                wall_s,
                threads,
                summary,
            })
        }
        Err(e) => {
            let _ = std::fs::remove_dir_all(&partial);
            Err(e)
        }
    }
}

/// Moves a finished directory into place, replacing an older result only
/// after the new one is complete.
fn replace_dir(partial: &Path, out_dir: &Path) -> anyhow::Result<()> {
    if out_dir.exists() {
        let old = out_dir.with_file_name(format!(
            ".{}.old-{}",
            out_dir.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default(),
            std::process::id()
        ));
        std::fs::rename(out_dir, &old).with_context(|| format!("moving the old {} aside", out_dir.display()))?;
        std::fs::rename(partial, out_dir).with_context(|| format!("moving the result to {}", out_dir.display()))?;
        std::fs::remove_dir_all(&old).with_context(|| format!("removing {}", old.display()))?;
    } else {
        std::fs::rename(partial, out_dir).with_context(|| format!("moving the result to {}", out_dir.display()))?;
    }
    Ok(())
}

fn run_into(
    campaign: &Campaign,
    opts: &RunOptions,
    dir: &Path,
) -> Result<(u64, f64, usize, Vec<LawSummary>), CliError> {
    let start = Instant::now();
    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(n) = opts.threads {
        builder = builder.num_threads(n);
    }
    let pool = builder.build().map_err(|e| CliError::Runtime(e.into()))?;
    let threads = pool.current_num_threads();

    std::fs::write(dir.join(CAMPAIGN_FILE), &campaign.source_text).map_err(|e| CliError::Runtime(e.into()))?;

    let bar = progress_bar(campaign.trials, opts.progress);
    let trials_path = dir.join(TRIALS_FILE);
    // Schema from an empty frame, so the writer exists before the first wave.
    let schema = TableBuilder::new(campaign).take_frame().map_err(CliError::Runtime)?.schema().as_ref().clone();
    let mut writer = TrialsWriter::create(&trials_path, campaign, &schema).map_err(CliError::Runtime)?;

    let rows = std::thread::scope(|scope| -> anyhow::Result<u64> {
        let (tx, rx) = sync_channel::<Vec<TrialResult>>(1);
        let writer_thread = scope.spawn(move || -> anyhow::Result<u64> {
            let mut table = TableBuilder::new(campaign);
            for wave in rx {
                for r in &wave {
                    table.push(campaign, r);
                }
                let frame = table.take_frame()?;
                writer.write(&frame)?;
            }
            writer.finish()
        });
        let mut first = 0;
        while first < campaign.trials {
            let last = (first + WAVE_TRIALS).min(campaign.trials);
            let groups = (last - first).div_ceil(LANES as u64);
            let wave: Vec<TrialResult> = pool.install(|| {
                let nested: Vec<Vec<TrialResult>> = (0..groups)
                    .into_par_iter()
                    .map(|g| {
                        let start = first + g * LANES as u64;
                        let count = (last - start).min(LANES as u64);
                        let r = run_trial_group(campaign, start, count);
                        bar.inc(count);
                        r
                    })
                    .collect();
                nested.into_iter().flatten().collect()
            });
            if tx.send(wave).is_err() {
                break; // the writer failed; its error is reported below
            }
            first = last;
        }
        drop(tx);
        writer_thread.join().map_err(|_| anyhow!("the Parquet writer thread panicked"))?
    })
    .map_err(CliError::Runtime)?;
    bar.finish_and_clear();

    let law_order: Vec<String> = campaign.laws.iter().map(|l| l.label.clone()).collect();
    let summary = summary::summarize(&trials_path, &law_order).map_err(CliError::Runtime)?;
    summary::write_summary(&dir.join(SUMMARY_FILE), &summary).map_err(CliError::Runtime)?;
    Ok((rows, start.elapsed().as_secs_f64(), threads, summary))
}

fn progress_bar(total: u64, enabled: bool) -> ProgressBar {
    // indicatif hides itself when stderr is not a terminal; CI may still give
    // a pty, so honour `CI` and the caller's --no-progress as well.
    if !enabled || std::env::var_os("CI").is_some() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr());
    let style = ProgressStyle::with_template(
        "{bar:40.cyan/blue} {pos}/{len} trials  {trials_per_s}  ETA {eta}  {elapsed_precise}",
    )
    .unwrap_or_else(|_| ProgressStyle::default_bar())
    .with_key("trials_per_s", |s: &indicatif::ProgressState, w: &mut dyn std::fmt::Write| {
        let _ = write!(w, "{:.0} trials/s", s.per_sec());
    });
    bar.set_style(style);
    bar
}
