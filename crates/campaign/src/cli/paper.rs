//! `crosswind paper`.

use crate::error::CommandError;
use clap::Args;
use std::path::PathBuf;

#[derive(Debug, Args)]
pub struct PaperArgs {
    /// Also write the rows as a JSON array to FILE.
    #[arg(long, value_name = "FILE")]
    json: Option<PathBuf>,
    /// Folder for the SVG figures and README.md.
    #[arg(long, value_name = "DIR", default_value = "reports/paper")]
    out_dir: PathBuf,
    /// Print the table only; write no figures.
    #[arg(long)]
    no_figures: bool,
}

impl PaperArgs {
    pub fn run(self) -> Result<(), CommandError> {
        let figures = if self.no_figures { None } else { Some(self.out_dir.as_path()) };
        let rows = crate::paper_cmd::run(figures, self.json.as_deref())?;
        print!("{}", crate::paper_cmd::table(&rows).plain());
        let bad = rows.iter().filter(|r| !r.within_tolerance).count();
        let strict = rows.iter().filter(|r| r.within_five_percent).count();
        println!("{strict} of {} rows within ±5 % of the paper; {bad} outside the accepted range", rows.len());
        if !self.no_figures {
            println!("figures and report: {}", self.out_dir.join("README.md").display());
        }
        if bad > 0 {
            return Err(CommandError::Failed(format!("{bad} rows out of tolerance")));
        }
        Ok(())
    }
}
