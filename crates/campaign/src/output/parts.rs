//! Part files: how a run survives interruption and how shards become one table.
//!
//! Every run writes its rows as *parts* — one Parquet file per wave of
//! [`WAVE_TRIALS`] consecutive trials (a single-process run), or one file per
//! shard — each renamed into place only when complete and followed by a small
//! JSON manifest (trial range, row count, FNV-1a checksum, campaign hash,
//! version). A part with a valid manifest is finished: `--resume` skips it,
//! and `crosswind merge` trusts it only after checking its checksum.
//!
//! [`write_merged`] is the one way `trials.parquet` is produced: it reads the
//! parts in trial order and writes one row group per absolute block of
//! [`row_group_trials`] trials (trials `[g·G, (g+1)·G)`, G a whole number of
//! waves), so the bytes depend only on the rows — not on how the trials were
//! split into shards or resumed.

use super::trials::TrialsWriter;
use crate::fsio::{self, FNV1A64_BASIS, file_checksum, fnv1a64_update, write_atomic};
use crate::spec::Campaign;
use anyhow::{Context, Result, anyhow, bail};
use polars::prelude::*;
use serde::{Deserialize, Serialize};
use std::fs::File;
use std::ops::Range;
use std::path::{Path, PathBuf};

/// Trials per wave: one part file (single-process run).
pub const WAVE_TRIALS: u64 = 4096;

/// Rows a row group of `trials.parquet` holds at most, unless one wave
/// already holds more: 32 768, four waves of a two-law campaign. Fewer,
/// larger row groups keep the footer small (a writer holds every row group's
/// column metadata until it closes the file, about 22 bytes per trial with
/// two laws and one row group per wave), and readers scan them in fewer
/// steps; a row group is still read, and written, in a few MB.
pub const ROW_GROUP_ROWS: u64 = 32_768;

/// Trials per row group of `trials.parquet`: whole waves, as many as fit in
/// [`ROW_GROUP_ROWS`] rows with `laws` rows per trial (at least one wave).
/// It depends only on the campaign, so shards and single runs cut the same
/// row groups.
pub fn row_group_trials(laws: u64) -> u64 {
    WAVE_TRIALS * (ROW_GROUP_ROWS / (WAVE_TRIALS * laws.max(1))).max(1)
}

/// What a finished part claims about itself.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Manifest {
    pub campaign: String,
    /// [`campaign_hash`] of the campaign that produced the part.
    pub campaign_hash: String,
    /// Total trials of the campaign (not of the part).
    pub trials: u64,
    /// Shard index and count, for shard parts.
    pub shard: Option<u64>,
    pub shard_count: Option<u64>,
    /// Half-open trial range of the part.
    pub trial_range: [u64; 2],
    pub rows: u64,
    pub file: String,
    /// FNV-1a 64 of the file's bytes, hex.
    pub checksum_fnv1a64: String,
    pub crosswind_version: String,
}

/// Identifies a campaign run: its file text and the effective trial count
/// (`--trials` changes which rows exist).
pub fn campaign_hash(campaign: &Campaign) -> String {
    let text = format!("{}\u{0}trials={}", campaign.source_text, campaign.trials);
    format!("{:016x}", fnv1a64_update(FNV1A64_BASIS, text.as_bytes()))
}

/// The manifest file that goes with a part file.
pub fn manifest_path(part: &Path) -> PathBuf {
    let stem = part.file_stem().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    part.with_file_name(format!("_{stem}.json"))
}

/// Writes the manifest of a finished part (after the part itself).
pub fn finish_part(
    campaign: &Campaign,
    part: &Path,
    range: Range<u64>,
    rows: u64,
    shard: Option<(u64, u64)>,
) -> Result<()> {
    let m = Manifest {
        campaign: campaign.name.clone(),
        campaign_hash: campaign_hash(campaign),
        trials: campaign.trials,
        shard: shard.map(|s| s.0),
        shard_count: shard.map(|s| s.1),
        trial_range: [range.start, range.end],
        rows,
        file: part.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default(),
        checksum_fnv1a64: file_checksum(part)?,
        crosswind_version: crate::output::VERSION.to_string(),
    };
    write_atomic(&manifest_path(part), (serde_json::to_string_pretty(&m)? + "\n").as_bytes())
}

/// Why a part is not usable.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum PartProblem {
    #[error("is missing")]
    Missing,
    #[error("has no manifest (it was interrupted)")]
    NoManifest,
    #[error("has an unreadable manifest: {0}")]
    BadManifest(String),
    #[error("belongs to another campaign (hash {found}, expected {expected})")]
    ForeignCampaign { found: String, expected: String },
    #[error("covers trials {found:?}, expected {expected:?}")]
    WrongRange { found: [u64; 2], expected: [u64; 2] },
    #[error("does not match its checksum (truncated or modified)")]
    Checksum,
    #[error("is not a readable Parquet file with {0} rows")]
    Unreadable(u64),
}

/// Checks a part against what the campaign expects; returns its manifest.
pub fn verify_part(campaign: &Campaign, part: &Path, range: Range<u64>) -> Result<Manifest, PartProblem> {
    if !part.exists() {
        return Err(PartProblem::Missing);
    }
    let mpath = manifest_path(part);
    let text = std::fs::read_to_string(&mpath).map_err(|_| PartProblem::NoManifest)?;
    let m: Manifest = serde_json::from_str(&text).map_err(|e| PartProblem::BadManifest(e.to_string()))?;
    let expected = campaign_hash(campaign);
    if m.campaign_hash != expected {
        return Err(PartProblem::ForeignCampaign { found: m.campaign_hash, expected });
    }
    if m.trial_range != [range.start, range.end] {
        return Err(PartProblem::WrongRange { found: m.trial_range, expected: [range.start, range.end] });
    }
    let rows = (range.end - range.start) * campaign.laws.len() as u64;
    if m.rows != rows {
        return Err(PartProblem::Unreadable(rows));
    }
    match file_checksum(part) {
        Ok(c) if c == m.checksum_fnv1a64 => {}
        _ => return Err(PartProblem::Checksum),
    }
    let readable =
        File::open(part).ok().and_then(|f| ParquetReader::new(f).num_rows().ok()).is_some_and(|n| n as u64 == rows);
    if !readable {
        return Err(PartProblem::Unreadable(rows));
    }
    Ok(m)
}

/// A finished part and the trials it holds.
#[derive(Debug, Clone)]
pub struct PartSource {
    pub path: PathBuf,
    pub trials: Range<u64>,
}

/// Writes `out` from `sources` (contiguous, in trial order, covering
/// `covering`), one row group per absolute block of [`row_group_trials`]
/// trials, with the campaign's footer
/// metadata; atomically. Returns the row count.
pub fn write_merged(campaign: &Campaign, sources: &[PartSource], covering: Range<u64>, out: &Path) -> Result<u64> {
    let laws = campaign.laws.len() as u64;
    let mut expect = covering.start;
    for s in sources {
        if s.trials.start != expect {
            bail!(
                "parts are not contiguous: {} starts at trial {}, expected {expect}",
                s.path.display(),
                s.trials.start
            );
        }
        expect = s.trials.end;
    }
    if expect != covering.end {
        bail!("parts end at trial {expect}, expected {}", covering.end);
    }
    let tmp = fsio::tmp_path(out);
    let mut writer: Option<TrialsWriter> = None;
    let group = row_group_trials(laws);
    let mut first_group = covering.start / group;
    if covering.is_empty() {
        first_group = 1;
    }
    let last_group = covering.end.div_ceil(group);
    for g in first_group..last_group {
        let lo = (g * group).max(covering.start);
        let hi = ((g + 1) * group).min(covering.end);
        let mut frame: Option<DataFrame> = None;
        for s in sources.iter().filter(|s| s.trials.start < hi && s.trials.end > lo) {
            let a = lo.max(s.trials.start);
            let b = hi.min(s.trials.end);
            let offset = ((a - s.trials.start) * laws) as usize;
            let len = ((b - a) * laws) as usize;
            let f = File::open(&s.path).with_context(|| format!("opening {}", s.path.display()))?;
            let df = ParquetReader::new(f)
                .with_slice(Some((offset, len)))
                .finish()
                .map_err(|e| anyhow!("reading {}: {e}", s.path.display()))?;
            frame = Some(match frame {
                None => df,
                Some(mut acc) => {
                    acc.vstack_mut_owned(df)?;
                    acc
                }
            });
        }
        let mut frame = frame.ok_or_else(|| anyhow!("no part holds trials {lo}..{hi}"))?;
        frame.rechunk_mut();
        if writer.is_none() {
            writer = Some(TrialsWriter::create(&tmp, campaign, frame.schema().as_ref())?);
        }
        if let Some(w) = writer.as_mut() {
            w.write(&frame)?;
        }
    }
    let writer = match writer {
        Some(w) => w,
        None => bail!("nothing to merge"),
    };
    let rows = writer.finish()?;
    fsio::commit(&tmp, out)?;
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn manifests_sit_beside_their_parts() {
        assert_eq!(manifest_path(Path::new("d/part.parquet")), Path::new("d/_part.json"));
        assert_eq!(manifest_path(Path::new("wave-0000004096.parquet")), Path::new("_wave-0000004096.json"));
    }
}
