//! `trustaware check`: the design check of a study ([`trustaware::sim::check`],
//! docs/planning.md, "The design check"). Text (plain words and a table) or JSON.

use clap::{Args, ValueEnum};
use trustaware::sim::check::{CheckSpec, DesignCheck, WEIGHT_BANDS, check, defaults};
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
        pilot_participants: args.pilot_participants,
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
        Format::Text => print!("{}", text_report(&args.study, &result)),
    }
    Ok(())
}

fn pct(x: f64) -> String {
    format!("{:.0}%", 100.0 * x)
}

/// The check in plain words.
fn text_report(path: &str, c: &DesignCheck) -> String {
    let mut out = format!(
        "Design check of {path} (health weights {}):\n\n",
        c.health_weight
    );
    out += &format!(
        "Break-even health weight: score {:.3}, agent and simulated person {:.3}{}.\n",
        c.scale.score,
        c.scale.decisions,
        if c.scale.disagrees() {
            " (they differ)"
        } else {
            ""
        }
    );
    out += &format!(
        "Drone (concentration {}): a reading falls on the wrong side of 0.5 at {:.2e} of sites.\n",
        c.drone_concentration, c.drone_wrong_side_rate
    );
    out += &format!("Robot's own health weight: {}.\n\n", c.robot_health_weight);
    out += "Recommendations (RARV at threat / clear sites; wrong after the fact by true weight ";
    out += &WEIGHT_BANDS
        .iter()
        .map(|(lo, hi)| format!("{lo}-{hi}"))
        .collect::<Vec<_>>()
        .join(", ");
    out += "):\n";
    for r in &c.conditions {
        out += &format!(
            "  {:<22} {} / {}; wrong {}\n",
            r.strategy.label(),
            pct(r.use_at_threats),
            pct(r.use_at_clear),
            r.wrong_after_the_fact
                .iter()
                .map(|w| w.map_or("-".into(), pct))
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    out += &format!(
        "\nHypotheses (adaptive ahead of both; {} simulated studies per N; power at N = {}, N for {}):\n",
        c.replications, c.planned, c.target
    );
    for h in &c.hypotheses {
        let means = h
            .means
            .iter()
            .map(|m| m.map_or("-".into(), |v| format!("{v:.3}")))
            .collect::<Vec<_>>()
            .join(" / ");
        let reach = if !h.in_direction {
            "the simulated effect runs the other way".to_string()
        } else {
            h.n_for_target.map_or_else(
                || format!("not reached by N = {}", h.power.last().map_or(0, |p| p.0)),
                |n| format!("N = {n}"),
            )
        };
        out += &format!(
            "  {:<14} means {means}; power {:.2}; {reach}\n",
            h.measure, h.power_at_planned
        );
    }
    if c.warnings.is_empty() {
        out += "\nNo problem found.\n";
    } else {
        out += &format!("\n{} problem(s):\n", c.warnings.len());
        for w in &c.warnings {
            out += &format!("  {}: {}\n", w.field, w.message);
        }
    }
    out
}
