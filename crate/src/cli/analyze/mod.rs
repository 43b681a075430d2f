//! `trustaware analyze`: the collector's JSON export in, the paper's measures and statistics
//! out (docs/analysis.md).
//!
//! | module | concern |
//! |---|---|
//! | [`input`] | the export's model; each session's records typed, validated and through [`trustaware::session::missions`], the pipeline the export's `missions` table runs too |
//! | [`report`] | which sessions and participants are analyzed; per measure mean ± SD, the repeated-measures ANOVA with Mauchly and Greenhouse-Geisser, Bonferroni-corrected paired t-tests ([`trustaware::stats`]) |
//! | [`render`] | the report as text (a results section) or CSV (one row per measure); JSON is the report serialized |
//!
//! Per session (one participant) and strategy: average trust, end-of-mission trust,
//! agreements and performance of the missions the pipeline kept. A mission it excluded is
//! listed with its reason, and its participant, then missing that strategy, is excluded
//! listwise like a participant missing a strategy (`--strict` refuses the export instead).

pub(super) mod input;
mod render;
mod report;

use std::io::Read;

use clap::{Args, ValueEnum};

use super::CliError;

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Format {
    /// A results section: descriptives table, then each measure's tests.
    Text,
    /// Everything, including each participant's measures.
    Json,
    /// One row per measure.
    Csv,
}

#[derive(Args)]
pub struct AnalyzeArgs {
    /// The collector's JSON export (GET /api/v1/export?format=json), or `-` for stdin.
    export: String,
    /// Output format.
    #[arg(long, value_enum, default_value = "text")]
    format: Format,
    /// Include sessions a simulated participant drove (`?simulate=1`).
    #[arg(long)]
    include_simulated: bool,
    /// Include sessions not marked completed.
    #[arg(long)]
    include_incomplete: bool,
    /// Analyze only this study_id (required when the export holds more than one).
    #[arg(long)]
    study: Option<String>,
    /// Refuse (exit 2) if an analyzed session has an excluded mission, instead of excluding
    /// it and reporting it.
    #[arg(long)]
    strict: bool,
}

pub(super) fn read_input(path: &str) -> Result<String, CliError> {
    let mut text = String::new();
    if path == "-" {
        std::io::stdin()
            .read_to_string(&mut text)
            .map_err(|e| CliError::Input(format!("cannot read stdin: {e}")))?;
    } else {
        text = std::fs::read_to_string(path)
            .map_err(|e| CliError::Input(format!("cannot read `{path}`: {e}")))?;
    }
    Ok(text)
}

pub fn run(args: AnalyzeArgs) -> Result<(), CliError> {
    let text = read_input(&args.export)?;
    let sessions = input::parse(&text).map_err(|e| CliError::Input(e.message()))?;
    let report = report::build(&sessions, &args)?;
    let out = match args.format {
        Format::Text => render::text(&report),
        Format::Json => {
            let mut s = serde_json::to_string_pretty(&report)
                .map_err(|e| CliError::Runtime(e.to_string()))?;
            s.push('\n');
            s
        }
        Format::Csv => render::csv(&report)?,
    };
    use std::io::Write;
    std::io::stdout()
        .write_all(out.as_bytes())
        .map_err(|e| CliError::Runtime(e.to_string()))
}
