//! What a run writes: `trials.parquet` (one row per trial and law, streamed
//! in row groups), its part files on the way (`parts`), and
//! `summary.parquet` (per law, computed from the trials table) and
//! `requirements.parquet` (per law and requirement).
//! All are written with polars' Parquet writer (zstd); the file is the
//! interface to every other tool (pandas, pyarrow, DuckDB).

pub mod parts;
pub mod requirements;
pub mod summary;
pub mod trials;

use anyhow::{Context, Result};
use polars::io::parquet::write::{KeyValueMetadata, ParquetCompression, ParquetWriter};
use polars::prelude::{CompatLevel, DataFrame, Schema, SchemaExt};
use std::fs::File;
use std::path::Path;

/// Footer metadata keys of `trials.parquet`.
pub mod meta {
    pub const CAMPAIGN_TOML: &str = "crosswind.campaign_toml";
    pub const SEED: &str = "crosswind.seed";
    pub const VERSION: &str = "crosswind.version";
    pub const TRIALS: &str = "crosswind.trials";
    pub const DT_S: &str = "crosswind.dt_s";
    pub const LAWS: &str = "crosswind.laws";
    pub const TABLE_VERSION: &str = "crosswind.table_version";
}

/// Version of the numbers in `trials.parquet` (footer key
/// `crosswind.table_version`): bumped by every change that alters a value of
/// an existing campaign's table — a new random stream, a changed model, a
/// dependency bump that moves a draw — in the same commit as the re-recorded
/// golden values of `golden_tests.rs` (README, "Accepting an intended change").
pub const TABLE_VERSION: u32 = 4;

/// crosswind's version, as written into every result.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

/// polars' Parquet writer as every crosswind table uses it: zstd, `extra`
/// footer metadata, and an Arrow schema that every reader can decode.
///
/// polars 0.55 records the Arrow schema (footer key `ARROW:schema`) at its
/// newest compatibility level, where strings are `string_view`; pyarrow 14
/// and 15 (and the pandas built on them) refuse such a file with
/// "Unrecognized type: 24". The pages are plain BYTE_ARRAY/UTF8 either way,
/// so recording the schema at the oldest level (strings as `large_string`)
/// changes only what readers are told. `tests/interop.sh` reads the tables
/// with pyarrow 14 and with today's pyarrow, pandas, polars and DuckDB.
pub fn parquet_writer(file: File, schema: &Schema, extra: Vec<(String, String)>) -> ParquetWriter<File> {
    let arrow = polars_parquet::write::schema_to_metadata_key(&schema.to_arrow(CompatLevel::oldest()));
    let mut kv = vec![(arrow.key, arrow.value.unwrap_or_default())];
    kv.extend(extra);
    ParquetWriter::new(file)
        .with_compression(ParquetCompression::Zstd(None))
        .with_key_value_metadata(Some(KeyValueMetadata::from_static(kv)))
}

/// Writes a whole frame to `path` through [`parquet_writer`], durably and
/// atomically ([`crate::fsio::write_atomic_with`]): a reader never sees half
/// a file, and a crash leaves the old file or the new one.
pub fn write_frame_atomic(path: &Path, df: &mut DataFrame) -> Result<()> {
    let schema = df.schema().clone();
    crate::fsio::write_atomic_with(path, |file: File| {
        parquet_writer(file, &schema, vec![]).finish(df).map(|_| ()).context("Parquet")
    })
}
