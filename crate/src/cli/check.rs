//! `trustaware check`: the design check of a study ([`trustaware::sim::check`],
//! docs/planning.md, "The design check"), of the study config's `hypotheses` (else the
//! paper's). Text (plain words and a table, the library's [`DesignCheck::text`], which the plan
//! view shows too) or JSON.
//!
//! [`DesignCheck::text`]: trustaware::sim::check::DesignCheck::text

use clap::{Args, ValueEnum};
use trustaware::sim::check::{CheckSpec, check, defaults};
use trustaware::sim::pilot::WeightDistribution;
use trustaware::sim::power::parse_grid;

use super::CliError;

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Format {
    /// Plain words and tables.
    Text,
    /// The whole check.
    Json,
}

#[derive(Args)]
pub struct CheckArgs {
    /// The page's study config (web/studies/*.json).
    #[arg(long)]
    study: String,
    /// The planned number of participants.
    #[arg(long, default_value_t = defaults::PARTICIPANTS)]
    participants: usize,
    /// Where the N for the target power is looked for: `A:S:B`, `N` or `N1,N2,...`.
    #[arg(long, default_value = defaults::GRID)]
    grid: String,
    /// Simulated studies per N.
    #[arg(long, default_value_t = defaults::REPLICATIONS)]
    replications: usize,
    /// The tests' significance level.
    #[arg(long, default_value_t = defaults::ALPHA, allow_negative_numbers = true)]
    alpha: f64,
    /// The target power.
    #[arg(long, default_value_t = defaults::TARGET, allow_negative_numbers = true)]
    target: f64,
    /// Master seed.
    #[arg(long, default_value_t = defaults::SEED)]
    seed: u64,
    /// The people's true health weights: `uniform`, `beta:A,B` or a number.
    #[arg(long, value_parser = WeightDistribution::parse, default_value = "uniform")]
    health_weight: WeightDistribution,
    /// The fraction (0-1) of the trust a simulated person learned in one mission that they
    /// carry into the next: 0 forgets it, 1 keeps it all (docs/planning.md, "Memory between
    /// missions").
    #[arg(long, allow_negative_numbers = true, default_value_t = trustaware::sim::TRUST_MEMORY)]
    trust_memory: f64,
    /// A hypothesis with its direction, `MEASURE: STRATEGY > STRATEGY` (or `<`), as `power`
    /// reads it; repeat it for more. Replaces the study config's `hypotheses` (default: the
    /// paper's).
    #[arg(long = "hypothesis", value_name = "HYPOTHESIS")]
    hypotheses: Vec<String>,
    /// People in the large pilot the recommendation rates and means come from.
    #[arg(long, default_value_t = defaults::PILOT_PARTICIPANTS)]
    pilot_participants: usize,
    /// Output format.
    #[arg(long, value_enum, default_value = "text")]
    format: Format,
    /// Worker threads (default: one per core). The output does not depend on it.
    #[arg(long)]
    threads: Option<usize>,
}

pub fn run(args: CheckArgs) -> Result<(), CliError> {
    // The check reports the study's design warnings itself.
    let study = super::parse_study(&args.study)?;
    let grid =
        parse_grid(&args.grid).map_err(|e| CliError::Input(format!("invalid --grid: {e}")))?;
    let spec = CheckSpec {
        planned: args.participants,
        grid,
        replications: args.replications,
        alpha: args.alpha,
        target: args.target,
        seed: args.seed,
        health_weight: args.health_weight,
        preference_noise: trustaware::sim::PREFERENCE_NOISE,
        trust_memory: args.trust_memory,
        pilot_participants: args.pilot_participants,
        // The flags', else the study config's `hypotheses`, else the paper's.
        hypotheses: if args.hypotheses.is_empty() {
            None
        } else {
            Some(super::hypothesis_flags(&args.hypotheses)?)
        },
    };
    spec.validate().map_err(|e| {
        let flag = match e.field.as_str() {
            "pilot_participants" => "pilot-participants".to_string(),
            f => f.replace('_', "-"),
        };
        CliError::Input(format!("invalid --{flag}: {}", e.reason))
    })?;
    let pool = super::thread_pool(args.threads)?;
    let result = pool
        .install(|| check(&study, &spec))
        .map_err(|e| CliError::Runtime(e.message()))?;
    match args.format {
        Format::Json => println!(
            "{}",
            serde_json::to_string_pretty(&result).map_err(|e| CliError::Runtime(e.to_string()))?
        ),
        Format::Text => print!("{}", result.text(&args.study)),
    }
    Ok(())
}
