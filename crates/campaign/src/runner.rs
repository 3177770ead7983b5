//! The campaign runner: trials in parallel (rayon), rows streamed in order to
//! Parquet parts, the result directory renamed into place only when complete.
//!
//! Trials are processed in *waves* of [`WAVE_TRIALS`] consecutive indices.
//! Within a wave rayon runs groups of trials on any thread in any order, and
//! the indexed `collect` restores trial order; a writer thread turns each
//! finished wave into a part file (see [`crate::parts`]) while the next wave
//! computes. Memory is bounded by two waves, whatever the trial count, and
//! the bytes written do not depend on the thread count.
//!
//! A single-process run works in `.NAME.partial/` beside the result and, when
//! every wave is done, merges the parts into `trials.parquet` and renames the
//! folder into place. Interrupted (Ctrl-C, SIGTERM, a kill), it keeps every
//! finished wave; `--resume` verifies them and runs only the rest. A shard
//! run (`--shard K/N`) does the same for its trial block and finishes as
//! `DIR/shard=K/part.parquet` with its manifest; `crosswind merge` joins them.

use crate::error::{CliError, InputError};
use crate::output::summary::{self, LawSummary};
use crate::output::trials::TableBuilder;
use crate::parts::{self, PartSource, WAVE_TRIALS, campaign_hash, finish_part, verify_part, write_merged};
use crate::shard::ShardSpec;
use crate::spec::Campaign;
use crate::trial::{LANES, TrialResult, run_trial_group};
use anyhow::{Context, anyhow};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::sync_channel;
use std::time::Instant;

/// How to run.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// Result directory; default `results/<name>`.
    pub out: Option<PathBuf>,
    /// Worker threads; default: all cores.
    pub threads: Option<usize>,
    /// Replace an existing result.
    pub force: bool,
    /// Continue an interrupted run (or skip finished shards).
    pub resume: bool,
    /// Run only this shard.
    pub shard: Option<ShardSpec>,
    /// Draw a progress bar (only when stderr is a terminal anyway).
    pub progress: bool,
}

/// What a finished run reports.
#[derive(Debug, Clone)]
pub struct RunReport {
    pub out_dir: PathBuf,
    /// Trials of the campaign, or of the shard.
    pub trials: u64,
    /// Trials found finished and skipped by `--resume`.
    pub resumed_trials: u64,
    pub laws: usize,
    pub rows: u64,
    pub wall_s: f64,
    pub threads: usize,
    /// Empty for a shard run (summaries come with the merge).
    pub summary: Vec<LawSummary>,
}

impl RunReport {
    pub fn trials_per_s(&self) -> f64 {
        (self.trials - self.resumed_trials) as f64 / self.wall_s.max(1e-9)
    }
}

pub const TRIALS_FILE: &str = "trials.parquet";
pub const SUMMARY_FILE: &str = "summary.parquet";
pub const CAMPAIGN_FILE: &str = "campaign.toml";
/// The campaign of a sharded result, at its root.
pub const SHARDED_CAMPAIGN_FILE: &str = "_campaign.toml";
/// Effective trial count and hash of a sharded result or a partial run.
pub const RUN_FILE: &str = "_run.json";
pub const SHARD_PART_FILE: &str = "part.parquet";

/// Set by the Ctrl-C / SIGTERM handler; checked between waves.
static INTERRUPTED: AtomicBool = AtomicBool::new(false);

/// Installs the handler that turns Ctrl-C and SIGTERM into a clean stop
/// after the wave in flight. Call once, from the binary.
pub fn install_interrupt_handler() {
    let _ = ctrlc::set_handler(|| {
        if INTERRUPTED.swap(true, Ordering::SeqCst) {
            // Second signal: the user insists.
            std::process::exit(130);
        }
    });
}

fn io(e: impl Into<anyhow::Error>) -> CliError {
    CliError::Runtime(e.into())
}

#[derive(serde::Serialize, serde::Deserialize, PartialEq, Eq, Debug)]
struct RunInfo {
    campaign_hash: String,
    trials: u64,
}

/// Runs a campaign (or one shard of it) into its result directory.
pub fn run(campaign: &Campaign, opts: &RunOptions) -> Result<RunReport, CliError> {
    if let Some(0) = opts.threads {
        return Err(InputError::Argument("--threads: must be at least 1".into()).into());
    }
    let out_dir = opts.out.clone().unwrap_or_else(|| Path::new("results").join(&campaign.name));
    match opts.shard {
        None => run_whole(campaign, opts, out_dir),
        Some(shard) => run_shard(campaign, opts, out_dir, shard),
    }
}

fn run_whole(campaign: &Campaign, opts: &RunOptions, out_dir: PathBuf) -> Result<RunReport, CliError> {
    if out_dir.exists() && !opts.force {
        let hint = if opts.resume { "it is already complete (nothing to resume); " } else { "" };
        return Err(InputError::Argument(format!(
            "{}: a result already exists; {hint}pass --force to replace it, or --out DIR to write elsewhere",
            out_dir.display()
        ))
        .into());
    }
    let partial = partial_dir(&out_dir, None)?;
    let start = Instant::now();
    let (rows, threads, resumed) = run_range(campaign, opts, &partial, 0..campaign.trials, None)?;
    let law_order: Vec<String> = campaign.laws.iter().map(|l| l.label.clone()).collect();
    let summary = summary::summarize(&partial.join(TRIALS_FILE), &law_order).map_err(io)?;
    summary::write_summary(&partial.join(SUMMARY_FILE), &summary).map_err(io)?;
    let _ = std::fs::remove_file(partial.join(RUN_FILE));
    replace_dir(&partial, &out_dir).map_err(io)?;
    Ok(RunReport {
        out_dir,
        trials: campaign.trials,
        resumed_trials: resumed,
        laws: campaign.laws.len(),
        rows,
        wall_s: start.elapsed().as_secs_f64(),
        threads,
        summary,
    })
}

fn run_shard(
    campaign: &Campaign,
    opts: &RunOptions,
    out_dir: PathBuf,
    shard: ShardSpec,
) -> Result<RunReport, CliError> {
    std::fs::create_dir_all(&out_dir).with_context(|| format!("creating {}", out_dir.display())).map_err(io)?;
    // The campaign of a sharded result is fixed by the first shard that starts.
    let info = RunInfo { campaign_hash: campaign_hash(campaign), trials: campaign.trials };
    let info_path = out_dir.join(RUN_FILE);
    match std::fs::read_to_string(&info_path) {
        Ok(text) => {
            let existing: RunInfo =
                serde_json::from_str(&text).map_err(|e| io(anyhow!("{}: unreadable: {e}", info_path.display())))?;
            if existing != info && !opts.force {
                return Err(InputError::Argument(format!(
                    "{}: holds shards of another campaign (or another --trials); use another --out",
                    out_dir.display()
                ))
                .into());
            }
        }
        Err(_) => {
            parts::write_atomic(&out_dir.join(SHARDED_CAMPAIGN_FILE), campaign.source_text.as_bytes()).map_err(io)?;
            parts::write_atomic(&info_path, serde_json::to_string_pretty(&info).map_err(io)?.as_bytes()).map_err(io)?;
        }
    }
    let range = shard.trial_range(campaign.trials);
    let shard_dir = out_dir.join(shard.dir_name());
    if shard_dir.exists() {
        if opts.resume && verify_part(campaign, &shard_dir.join(SHARD_PART_FILE), range.clone()).is_ok() {
            return Ok(RunReport {
                out_dir: shard_dir,
                trials: range.end - range.start,
                resumed_trials: range.end - range.start,
                laws: campaign.laws.len(),
                rows: (range.end - range.start) * campaign.laws.len() as u64,
                wall_s: 0.0,
                threads: 0,
                summary: vec![],
            });
        }
        if !opts.force && !opts.resume {
            return Err(InputError::Argument(format!(
                "{}: shard {} already exists; pass --resume to skip finished shards or --force to redo it",
                shard_dir.display(),
                shard
            ))
            .into());
        }
    }
    let partial = partial_dir(&shard_dir, Some(shard))?;
    let start = Instant::now();
    let (rows, threads, resumed) = run_range(campaign, opts, &partial, range.clone(), Some(shard))?;
    // The shard's single file: the merged parts, renamed to part.parquet.
    std::fs::rename(partial.join(TRIALS_FILE), partial.join(SHARD_PART_FILE)).map_err(io)?;
    finish_part(campaign, &partial.join(SHARD_PART_FILE), range.clone(), rows, Some((shard.index, shard.count)))
        .map_err(io)?;
    let _ = std::fs::remove_file(partial.join(RUN_FILE));
    let _ = std::fs::remove_file(partial.join(CAMPAIGN_FILE));
    // A merged table no longer describes the shards once one is rewritten:
    // remove it first, so that the analysis commands read the shards until
    // `merge` is run again (a run can never leave a stale merge behind).
    for merged in [TRIALS_FILE, SUMMARY_FILE] {
        match std::fs::remove_file(out_dir.join(merged)) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => return Err(io(e)),
            _ => {}
        }
    }
    replace_dir(&partial, &shard_dir).map_err(io)?;
    Ok(RunReport {
        out_dir: shard_dir,
        trials: range.end - range.start,
        resumed_trials: resumed,
        laws: campaign.laws.len(),
        rows,
        wall_s: start.elapsed().as_secs_f64(),
        threads,
        summary: vec![],
    })
}

/// `.NAME.partial` beside `target` (created if absent).
fn partial_dir(target: &Path, shard: Option<ShardSpec>) -> Result<PathBuf, CliError> {
    let parent = target.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    std::fs::create_dir_all(parent).with_context(|| format!("creating {}", parent.display())).map_err(io)?;
    let name = match shard {
        Some(s) => s.dir_name(),
        None => target
            .file_name()
            .ok_or_else(|| InputError::Argument(format!("--out {}: not a directory name", target.display())))?
            .to_string_lossy()
            .into_owned(),
    };
    Ok(parent.join(format!(".{name}.partial")))
}

/// Runs `range` into `dir`: waves as parts, then `dir/trials.parquet`.
/// Returns (rows, threads, trials skipped as already finished).
fn run_range(
    campaign: &Campaign,
    opts: &RunOptions,
    dir: &Path,
    range: Range<u64>,
    shard: Option<ShardSpec>,
) -> Result<(u64, usize, u64), CliError> {
    let info = RunInfo { campaign_hash: campaign_hash(campaign), trials: campaign.trials };
    if dir.exists() {
        let same = std::fs::read_to_string(dir.join(RUN_FILE))
            .ok()
            .and_then(|t| serde_json::from_str::<RunInfo>(&t).ok())
            .is_some_and(|i| i == info);
        if !(opts.resume && same) {
            // A fresh start (or a partial run of something else): discard it.
            std::fs::remove_dir_all(dir).with_context(|| format!("removing {}", dir.display())).map_err(io)?;
        }
    }
    let parts_dir = dir.join("parts");
    std::fs::create_dir_all(&parts_dir).with_context(|| format!("creating {}", parts_dir.display())).map_err(io)?;
    parts::write_atomic(&dir.join(RUN_FILE), serde_json::to_string_pretty(&info).map_err(io)?.as_bytes())
        .map_err(io)?;
    parts::write_atomic(&dir.join(CAMPAIGN_FILE), campaign.source_text.as_bytes()).map_err(io)?;

    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(n) = opts.threads {
        builder = builder.num_threads(n);
    }
    let pool = builder.build().map_err(io)?;
    let threads = pool.current_num_threads();

    // Waves: absolute trial blocks [w·WAVE, (w+1)·WAVE) cut to the range.
    let waves: Vec<Range<u64>> = (range.start / WAVE_TRIALS..range.end.div_ceil(WAVE_TRIALS))
        .map(|w| (w * WAVE_TRIALS).max(range.start)..((w + 1) * WAVE_TRIALS).min(range.end))
        .filter(|r| !r.is_empty())
        .collect();
    let part_path = |r: &Range<u64>| parts_dir.join(format!("wave-{:010}.parquet", r.start));
    let mut todo = Vec::new();
    let mut resumed = 0;
    for r in &waves {
        if opts.resume && verify_part(campaign, &part_path(r), r.clone()).is_ok() {
            resumed += r.end - r.start;
        } else {
            todo.push(r.clone());
        }
    }

    let bar = progress_bar(range.end - range.start, opts.progress);
    bar.inc(resumed);
    let written = std::thread::scope(|scope| -> anyhow::Result<()> {
        let (tx, rx) = sync_channel::<(Range<u64>, Vec<TrialResult>)>(1);
        let writer_thread = scope.spawn(move || -> anyhow::Result<()> {
            let mut table = TableBuilder::new(campaign);
            for (r, wave) in rx {
                for t in &wave {
                    table.push(campaign, t);
                }
                let mut frame = table.take_frame()?;
                let path = part_path(&r);
                crate::output::write_frame_atomic(&path, &mut frame)?;
                finish_part(campaign, &path, r.clone(), frame.height() as u64, shard.map(|s| (s.index, s.count)))?;
            }
            Ok(())
        });
        for r in &todo {
            if INTERRUPTED.load(Ordering::SeqCst) {
                break;
            }
            let groups = (r.end - r.start).div_ceil(LANES as u64);
            let wave: Vec<TrialResult> = pool.install(|| {
                let nested: Result<Vec<Vec<TrialResult>>, _> = (0..groups)
                    .into_par_iter()
                    .map(|g| {
                        let start = r.start + g * LANES as u64;
                        let count = (r.end - start).min(LANES as u64);
                        let out = run_trial_group(campaign, start, count);
                        bar.inc(count);
                        out
                    })
                    .collect();
                nested.map(|n| n.into_iter().flatten().collect())
            })?;
            if tx.send((r.clone(), wave)).is_err() {
                break; // the writer failed; its error is reported below
            }
        }
        drop(tx);
        writer_thread.join().map_err(|_| anyhow!("the Parquet writer thread panicked"))?
    });
    bar.finish_and_clear();
    written.map_err(io)?;
    if INTERRUPTED.load(Ordering::SeqCst) {
        let done = waves.iter().filter(|r| verify_part(campaign, &part_path(r), (*r).clone()).is_ok()).count();
        return Err(CliError::Interrupted(format!(
            "interrupted: {done} of {} waves of {WAVE_TRIALS} trials are saved in {}; run the same command with --resume to continue",
            waves.len(),
            dir.display()
        )));
    }

    let sources: Vec<PartSource> = waves.iter().map(|r| PartSource { path: part_path(r), trials: r.clone() }).collect();
    let rows = write_merged(campaign, &sources, range, &dir.join(TRIALS_FILE)).map_err(io)?;
    std::fs::remove_dir_all(&parts_dir).map_err(io)?;
    Ok((rows, threads, resumed))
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

/// What `crosswind merge` reports.
#[derive(Debug, Clone)]
pub struct MergeReport {
    pub shards: u64,
    pub rows: u64,
    pub summary: Vec<LawSummary>,
}

/// A sharded result whose every shard has been checked: see [`verify_shards`].
#[derive(Debug, Clone)]
pub struct VerifiedShards {
    /// The campaign of `_campaign.toml`, with the trial count of `_run.json`.
    pub campaign: Campaign,
    /// The text of `_campaign.toml` (written as `campaign.toml` by a merge).
    pub text: String,
    /// Every shard's part, in shard order 0..N-1 — which is trial order,
    /// since shard K holds the K-th contiguous block of trials.
    pub parts: Vec<PartSource>,
}

/// Checks that every shard of a sharded result is present, complete and of
/// the same campaign: `_campaign.toml` must match the hash in `_run.json`,
/// shards 0..N-1 (N from the first shard's manifest) must all be there with
/// the trial range, row count and checksum their manifests claim, and no
/// `shard=K` folder may lie outside N. Any problem is an input error (exit
/// status 2) naming the shard. `crosswind merge` and the analysis commands
/// (which read an unmerged sharded directory directly) both go through here,
/// so they accept and refuse exactly the same directories.
pub fn verify_shards(dir: &Path) -> Result<VerifiedShards, CliError> {
    let bad = |msg: String| CliError::Input(InputError::Argument(msg));
    let campaign_path = dir.join(SHARDED_CAMPAIGN_FILE);
    let text = std::fs::read_to_string(&campaign_path)
        .map_err(|_| bad(format!("{}: not a sharded result (no {SHARDED_CAMPAIGN_FILE})", dir.display())))?;
    let info: RunInfo = std::fs::read_to_string(dir.join(RUN_FILE))
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok())
        .ok_or_else(|| bad(format!("{}: missing or unreadable {RUN_FILE}", dir.display())))?;
    let campaign = Campaign::from_text(&text, &campaign_path)?.with_trials(info.trials);
    if campaign_hash(&campaign) != info.campaign_hash {
        return Err(bad(format!("{}: {SHARDED_CAMPAIGN_FILE} does not match {RUN_FILE}", dir.display())));
    }
    // Every shard folder, with the count its manifest claims.
    let mut found: Vec<(u64, PathBuf)> = Vec::new();
    for entry in std::fs::read_dir(dir).map_err(io)? {
        let entry = entry.map_err(io)?;
        let name = entry.file_name().to_string_lossy().into_owned();
        if let Some(k) = name.strip_prefix("shard=") {
            let k: u64 = k.parse().map_err(|_| bad(format!("{}: not a shard folder name", entry.path().display())))?;
            found.push((k, entry.path()));
        }
    }
    if found.is_empty() {
        return Err(bad(format!("{}: no shard=K folders", dir.display())));
    }
    found.sort();
    let first = &found[0].1;
    let m0 = std::fs::read_to_string(parts::manifest_path(&first.join(SHARD_PART_FILE)))
        .ok()
        .and_then(|t| serde_json::from_str::<parts::Manifest>(&t).ok())
        .ok_or_else(|| bad(format!("{}: shard has no readable manifest (interrupted?)", first.display())))?;
    let count = m0.shard_count.ok_or_else(|| bad(format!("{}: manifest has no shard count", first.display())))?;
    let mut sources = Vec::new();
    for k in 0..count {
        let spec = ShardSpec { index: k, count };
        let part = dir.join(spec.dir_name()).join(SHARD_PART_FILE);
        let range = spec.trial_range(campaign.trials);
        match verify_part(&campaign, &part, range.clone()) {
            Ok(m) if m.shard_count == Some(count) && m.shard == Some(k) => {}
            Ok(_) => return Err(bad(format!("{}: manifest names another shard or shard count", part.display()))),
            Err(p) => return Err(bad(format!("shard {k} of {count} ({}) {p}", part.display()))),
        }
        sources.push(PartSource { path: part, trials: range });
    }
    if let Some((k, p)) = found.iter().find(|(k, _)| *k >= count) {
        return Err(bad(format!("{}: shard {k} is outside the shard count {count}", p.display())));
    }
    Ok(VerifiedShards { campaign, text, parts: sources })
}

/// Checks a sharded result ([`verify_shards`]) and writes `trials.parquet`,
/// `summary.parquet` and `campaign.toml` beside the shards (atomically).
pub fn merge(dir: &Path) -> Result<MergeReport, CliError> {
    let VerifiedShards { campaign, text, parts: sources } = verify_shards(dir)?;
    let count = sources.len() as u64;
    // campaign.toml first: once trials.parquet exists, replay and report
    // read the result as a single run and need it beside the table.
    parts::write_atomic(&dir.join(CAMPAIGN_FILE), text.as_bytes()).map_err(io)?;
    let rows = write_merged(&campaign, &sources, 0..campaign.trials, &dir.join(TRIALS_FILE)).map_err(io)?;
    let law_order: Vec<String> = campaign.laws.iter().map(|l| l.label.clone()).collect();
    let summary = summary::summarize(&dir.join(TRIALS_FILE), &law_order).map_err(io)?;
    summary::write_summary(&dir.join(SUMMARY_FILE), &summary).map_err(io)?;
    Ok(MergeReport { shards: count, rows, summary })
}

fn progress_bar(total: u64, enabled: bool) -> ProgressBar {
    // indicatif hides itself when stderr is not a terminal; CI may still give
    // a pty, so honour `CI` and the caller's --no-progress as well.
    if !enabled || std::env::var_os("CI").is_some() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr());
    let style = ProgressStyle::with_template(
        // Fits an 80-column terminal: a wrapped bar redraws as two lines.
        "{bar:30.cyan/blue} {pos}/{len} trials {trials_per_s} ETA {eta}",
    )
    .unwrap_or_else(|_| ProgressStyle::default_bar())
    .with_key("trials_per_s", |s: &indicatif::ProgressState, w: &mut dyn std::fmt::Write| {
        let _ = write!(w, "{:.0} trials/s", s.per_sec());
    });
    bar.set_style(style);
    bar
}
