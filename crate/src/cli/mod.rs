//! Argument parsing and dispatch. Invalid input exits with status 2 and a message naming the
//! field or flag; a failure after input was accepted exits with 1.

mod analyze;
mod check;
mod fit;
mod pilot;
mod plan;
mod power;
mod prereg;
mod serve;
mod simulate;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "trustaware",
    version,
    about = "Trust-aware robot agent: plan, simulate, collect, analyze"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Read one planning problem as JSON on stdin, print the recommendation as JSON.
    Plan,
    /// Run simulated missions over a grid and print one row per cell.
    Simulate(simulate::SimulateArgs),
    /// Serve the study page and the collection API (SQLite); prints the URL.
    Serve(serve::ServeArgs),
    /// Play simulated participants through a study's missions as the page would; print the
    /// collector's JSON export of their sessions.
    Pilot(pilot::PilotArgs),
    /// Turn the collector's JSON export into the paper's measures and statistics.
    Analyze(analyze::AnalyzeArgs),
    /// Estimate the power of the study's tests by replicating the in-silico pilot; print it
    /// per measure, test and number of participants.
    Power(power::PowerArgs),
    /// Check a study's design by simulation before any money is spent: the break-even weights,
    /// each agent's recommendations, each hypothesis's simulated direction and power.
    Check(check::CheckArgs),
    /// Draft a preregistration of the study: AsPredicted's nine questions answered as
    /// Markdown from the config, the analysis `analyze` runs and the power `power` gives.
    Prereg(prereg::PreregArgs),
    /// Fit each participant's trust parameters from the export's ratings; print them as a
    /// population file for `simulate --participants`.
    Fit(fit::FitArgs),
    /// Print the codebook of the export's CSV tables: every column's type, unit, allowed values
    /// and meaning (docs/codebook.md is its Markdown).
    Codebook {
        /// `md` (Markdown) or `csv`.
        #[arg(long, default_value = "md", value_parser = ["md", "csv"])]
        format: String,
    },
    /// Print the TypeScript declarations of the records, configs and views (scripts/build
    /// writes them to web/pkg/types.d.ts).
    Schema,
}

/// What went wrong, and so which exit status.
pub enum CliError {
    /// The input was invalid (exit 2).
    Input(String),
    /// Something failed after the input was accepted (exit 1).
    Runtime(String),
}

pub fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Plan => plan::run(),
        Command::Simulate(args) => simulate::run(args),
        Command::Serve(args) => serve::run(args),
        Command::Analyze(args) => analyze::run(args),
        Command::Fit(args) => fit::run(args),
        Command::Pilot(args) => pilot::run(args),
        Command::Power(args) => power::run(args),
        Command::Check(args) => check::run(args),
        Command::Prereg(args) => prereg::run(args),
        Command::Codebook { format } => {
            use trustaware::collector::columns;
            match format.as_str() {
                "csv" => print!("{}", columns::codebook_csv()),
                _ => print!("{}", columns::codebook_markdown()),
            }
            Ok(())
        }
        Command::Schema => {
            print!("{}", trustaware::schema::typescript());
            Ok(())
        }
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(CliError::Input(msg)) => {
            eprintln!("trustaware: error: {msg}");
            ExitCode::from(2)
        }
        Err(CliError::Runtime(msg)) => {
            eprintln!("trustaware: error: {msg}");
            ExitCode::from(1)
        }
    }
}

/// Parses JSON into `T`, naming the path of the offending field on error
/// ([`trustaware::error::deserialize_at`]).
pub fn parse_json<T: serde::de::DeserializeOwned>(text: &str) -> Result<T, String> {
    let de = &mut serde_json::Deserializer::from_str(text);
    let value = trustaware::error::deserialize_at(&mut *de, "").map_err(|e| {
        if e.field.is_empty() {
            format!("invalid JSON input: {}", e.reason)
        } else {
            e.message()
        }
    })?;
    // One value only: trailing text (a second object, garbage) is an error, not ignored.
    de.end()
        .map_err(|e| format!("invalid JSON input: expected one JSON value, then {e}"))?;
    Ok(value)
}

/// The page's study config at `path` (`--study`); an error names the file and the field.
pub fn parse_study(path: &str) -> Result<trustaware::sim::pilot::PilotStudy, CliError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| CliError::Input(format!("cannot read --study `{path}`: {e}")))?;
    trustaware::sim::pilot::PilotStudy::parse(&text)
        .map_err(|e| CliError::Input(format!("invalid --study `{path}`: {}", e.message())))
}

/// [`parse_study`], telling on stderr what in the study works against its design (a decision
/// scale set apart from the score's, [`trustaware::study::StudyMissions::warnings`]): the run
/// goes on, as the setting may be on purpose.
pub fn read_study(path: &str) -> Result<trustaware::sim::pilot::PilotStudy, CliError> {
    let study = parse_study(path)?;
    for w in study.missions.warnings() {
        eprintln!(
            "trustaware: warning: --study `{path}`: {}: {}",
            w.field, w.message
        );
    }
    Ok(study)
}

/// The hypotheses of repeated `--hypothesis` flags; an error quotes the flag's text.
pub fn hypothesis_flags(
    texts: &[String],
) -> Result<Vec<trustaware::hypothesis::Hypothesis>, CliError> {
    trustaware::hypothesis::parse_list("hypothesis", texts).map_err(|e| {
        CliError::Input(format!(
            "invalid --hypothesis `{}`: {}",
            e.field
                .strip_prefix("hypothesis[")
                .and_then(|i| i.strip_suffix(']'))
                .and_then(|i| i.parse::<usize>().ok())
                .and_then(|i| texts.get(i))
                .map_or("", String::as_str),
            e.reason
        ))
    })
}

/// The members of `--participants-file`, if given, checked to have been fitted with outcomes
/// judged as `study` judges them.
pub fn members(
    path: Option<&str>,
    study: &trustaware::sim::pilot::PilotStudy,
) -> Result<Option<std::sync::Arc<[trustaware::trust::TrustParams]>>, CliError> {
    path.map(|p| {
        simulate::population("--participants-file", p, Some(&study.missions)).map(Into::into)
    })
    .transpose()
}

/// A rayon pool of `--threads` workers (default: one per core).
pub fn thread_pool(threads: Option<usize>) -> Result<rayon::ThreadPool, CliError> {
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(n) = threads {
        if n == 0 {
            return Err(CliError::Input(
                "invalid --threads: must be at least 1".into(),
            ));
        }
        pool = pool.num_threads(n);
    }
    pool.build().map_err(|e| CliError::Runtime(e.to_string()))
}
