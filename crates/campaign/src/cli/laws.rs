//! `crosswind laws`.

use crate::error::CliError;
use clap::Args;

#[derive(Debug, Args)]
pub struct LawsArgs {
    /// Print JSON for tools instead of text.
    #[arg(long)]
    json: bool,
}

impl LawsArgs {
    pub fn run(self) -> Result<(), CliError> {
        let docs = crate::law_catalog::catalog();
        if self.json {
            println!("{}", serde_json::to_string_pretty(&docs).map_err(|e| CliError::Runtime(e.into()))?);
        } else {
            print!("{}", crate::law_catalog::format_text(&docs));
        }
        Ok(())
    }
}
