//! What a run writes: `trials.parquet` (one row per trial and law, streamed
//! in row groups) and `summary.parquet` (per law, computed with polars from
//! the trials table). Both are written with polars' Parquet writer (zstd);
//! the file is the interface to every other tool (pandas, pyarrow, DuckDB).

pub mod summary;
pub mod trials;

/// Footer metadata keys of `trials.parquet`.
pub mod meta {
    pub const CAMPAIGN_TOML: &str = "crosswind.campaign_toml";
    pub const SEED: &str = "crosswind.seed";
    pub const VERSION: &str = "crosswind.version";
    pub const TRIALS: &str = "crosswind.trials";
    pub const DT_S: &str = "crosswind.dt_s";
    pub const LAWS: &str = "crosswind.laws";
}

/// crosswind's version, as written into every result.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");
