//! `trustaware analyze`: the collector's JSON export in, the paper's measures and statistics
//! out (docs/analysis.md). The report is the library's ([`trustaware::report`]: parsing, the
//! filters, the questionnaire scores, the tests); this module parses the flags into its
//! [`Options`] and renders it ([`render`]: text, a results section, or CSV, one row per
//! measure; JSON is the report serialized; HTML is the library's [`report::html`]).

mod render;

use std::io::Read;

use clap::{Args, ValueEnum};
use trustaware::report::{self, Options, ReportError};
use trustaware::scoring::{DEFAULT_MIN_ANSWERED, MissingRule};

use super::CliError;

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Format {
    /// A results section: descriptives table, then each measure's tests.
    Text,
    /// Everything, including each participant's measures.
    Json,
    /// One row per measure.
    Csv,
    /// One self-contained page: the results table, a chart per measure, trust and agreement
    /// per site, each participant's ratings, who was excluded.
    Html,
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
    /// A questionnaire score is the mean of its answered items when at least this share of
    /// them is answered, else missing.
    #[arg(long, default_value_t = DEFAULT_MIN_ANSWERED, value_name = "SHARE")]
    min_answered: f64,
}

impl AnalyzeArgs {
    fn options(&self) -> Result<Options, CliError> {
        let missing = MissingRule::new(self.min_answered)
            .map_err(|e| CliError::Input(format!("invalid --min-answered: {}", e.reason)))?;
        Ok(Options {
            include_simulated: self.include_simulated,
            include_incomplete: self.include_incomplete,
            study: self.study.clone(),
            strict: self.strict,
            missing,
        })
    }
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
    let report = report::analyze(&text, &args.options()?).map_err(|e| match e {
        ReportError::Input(m) => CliError::Input(m),
        e @ ReportError::Stats { .. } => CliError::Runtime(e.to_string()),
    })?;
    let out = match args.format {
        Format::Text => render::text(&report),
        Format::Json => {
            let mut s = serde_json::to_string_pretty(&report)
                .map_err(|e| CliError::Runtime(e.to_string()))?;
            s.push('\n');
            s
        }
        Format::Csv => render::csv(&report)?,
        Format::Html => report::html::html(&report),
    };
    use std::io::Write;
    std::io::stdout()
        .write_all(out.as_bytes())
        .map_err(|e| CliError::Runtime(e.to_string()))
}
