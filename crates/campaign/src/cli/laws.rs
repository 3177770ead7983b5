//! `crosswind laws`.

use crate::error::CommandError;
use clap::Args;

#[derive(Debug, Args)]
pub struct LawsArgs {
    /// Print JSON for tools instead of text.
    #[arg(long)]
    json: bool,
}

impl LawsArgs {
    pub fn run(self) -> Result<(), CommandError> {
        let docs = crate::law_catalog::catalog();
        if self.json {
            println!("{}", serde_json::to_string_pretty(&docs).map_err(|e| CommandError::Runtime(e.into()))?);
        } else {
            print!("{}", crate::law_catalog::format_text(&docs));
        }
        Ok(())
    }
}
