//! `trustaware pilot`: simulated participants played through a study's missions as the page
//! plays them, printed as the collector's JSON export (docs/study.md, "Piloting in silico";
//! the library's [`trustaware::sim::pilot`]).
//!
//! Participants run in parallel (rayon), each from its own seeds, so the output is identical
//! whatever the number of threads.

use clap::Args;
use std::io::Write;
use trustaware::sim::pilot::{self, PilotOptions, WeightDistribution};

use super::CliError;

#[derive(Args)]
pub struct PilotArgs {
    /// The page's study config (web/studies/*.json).
    #[arg(long)]
    study: String,
    /// Simulated participants (1 to 100,000).
    #[arg(long, default_value_t = 24)]
    participants: usize,
    /// Master seed. With the default people, participant 0 is the study page's
    /// `?simulate=1&sim_seed=SEED` participant, draw for draw.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// The people's true health weights: `uniform` (on [0, 1]), `beta:A,B` or a number.
    #[arg(long, value_parser = WeightDistribution::parse, default_value = "uniform")]
    health_weight: WeightDistribution,
    /// Half-width of the uniform noise on the reported preference (0-1 scale).
    #[arg(long, allow_negative_numbers = true, default_value_t = trustaware::sim::PREFERENCE_NOISE)]
    preference_noise: f64,
    /// The fraction (0-1) of the trust a simulated person learned in one mission that they
    /// carry into the next: 0 forgets it, 1 keeps it all (docs/planning.md, "Memory between
    /// missions").
    #[arg(long, allow_negative_numbers = true, default_value_t = trustaware::sim::TRUST_MEMORY)]
    trust_memory: f64,
    /// Draw the people's trust parameters from this population file (`trustaware fit`'s
    /// output) instead of the 45 fitted participants, uniformly over all its members.
    #[arg(long, value_name = "FILE")]
    participants_file: Option<String>,
    /// Worker threads (default: one per core). The output does not depend on it.
    #[arg(long)]
    threads: Option<usize>,
}

pub fn run(args: PilotArgs) -> Result<(), CliError> {
    let study = super::read_study(&args.study)?;
    let options = PilotOptions {
        participants: args.participants,
        seed: args.seed,
        health_weight: args.health_weight,
        preference_noise: args.preference_noise,
        trust_memory: args.trust_memory,
        population: super::members(args.participants_file.as_deref(), &study)?,
    };
    options.validate().map_err(|e| {
        CliError::Input(format!(
            "invalid --{}: {}",
            e.field.replace('_', "-"),
            e.reason
        ))
    })?;
    let pool = super::thread_pool(args.threads)?;
    let sessions = pool
        .install(|| pilot::run(&study, &options))
        .map_err(|e| CliError::Runtime(e.message()))?;
    let rows = pilot::session_rows(&study, &options, &sessions);
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    trustaware::collector::write_json_sessions(&rows, &mut out)
        .and_then(|()| {
            writeln!(out)
                .and_then(|()| out.flush())
                .map_err(|e| e.to_string())
        })
        .map_err(|e| CliError::Runtime(format!("could not write output: {e}")))
}
