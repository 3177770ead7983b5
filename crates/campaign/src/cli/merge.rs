//! `crosswind merge`.

use super::count;
use crate::error::CliError;
use crate::output::summary::format_table;
use crate::runner;
use clap::Args;
use std::path::PathBuf;

#[derive(Debug, Args)]
pub struct MergeArgs {
    /// The sharded result directory.
    dir: PathBuf,
}

impl MergeArgs {
    pub fn run(self) -> Result<(), CliError> {
        let report = runner::merge(&self.dir)?;
        print!("{}", format_table(&report.summary));
        eprintln!(
            "crosswind: merged {}, {} → {}",
            count(report.shards, "shard"),
            count(report.rows, "row"),
            self.dir.join(runner::TRIALS_FILE).display()
        );
        Ok(())
    }
}
