//! `trustaware power`: the power of the study's tests by simulation, the in-silico pilot
//! replicated and each replication tested as `trustaware analyze` tests it (docs/planning.md;
//! the library's [`trustaware::sim::power`]). Output: text (a table and a
//! curve per measure), JSON (the estimate serialized), or the library's CSV (one row per
//! N x measure x test) and SVG ([`trustaware::sim::power::write`], the simulation page's too).
//!
//! Replications run in parallel (rayon), each from its own seed, so the output is identical
//! whatever the number of threads. Nothing is written to stdout before the last replication is
//! done: an interrupted run leaves no partial output.

use std::io::Write;
use std::time::Instant;

use clap::{Args, ValueEnum};
use trustaware::hypothesis;
use trustaware::sim::pilot::{Counterbalance, PilotStudy, WeightDistribution};
use trustaware::sim::power::{self, PowerEstimate, PowerSpec, defaults, parse_grid};
use trustaware::strategy::Strategy;

use super::CliError;

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Format {
    /// A table and a curve per measure.
    Text,
    /// The estimate, with the settings.
    Json,
    /// One row per N x measure x test.
    Csv,
    /// The power curves: a panel per measure, a line per test.
    Svg,
}

#[derive(Args)]
pub struct PowerArgs {
    /// The page's study config (web/studies/*.json).
    #[arg(long)]
    study: String,
    /// The designs' participant counts: `A:S:B` (A to B in steps of S), `N`, or `N1,N2,...`;
    /// each at least 3.
    #[arg(long, default_value = defaults::PARTICIPANTS)]
    participants: String,
    /// Simulated pilots per design.
    #[arg(long, default_value_t = defaults::REPLICATIONS)]
    replications: usize,
    /// The tests' significance level.
    #[arg(long, default_value_t = defaults::ALPHA, allow_negative_numbers = true)]
    alpha: f64,
    /// Target powers, comma-separated: the smallest N reaching each is reported.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = defaults::TARGETS,
        allow_negative_numbers = true
    )]
    target: Vec<f64>,
    /// Master seed.
    #[arg(long, default_value_t = defaults::SEED)]
    seed: u64,
    /// The people's true health weights: `uniform` (on [0, 1]), `beta:A,B` or a number.
    #[arg(long, value_parser = WeightDistribution::parse, default_value = defaults::HEALTH_WEIGHT)]
    health_weight: WeightDistribution,
    /// Half-width of the uniform noise on the reported preference (0-1 scale).
    #[arg(long, allow_negative_numbers = true, default_value_t = defaults::PREFERENCE_NOISE)]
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
    /// The null design: the agent plays this strategy in all three conditions (each mission
    /// keeps its condition's label), so every rejection is a Type I error.
    #[arg(long, value_name = "STRATEGY", value_parser = super::simulate::strategy)]
    null: Option<Strategy>,
    /// A hypothesis with its direction, `MEASURE: STRATEGY > STRATEGY` (or `<`), as in
    /// `average_trust: adaptive > non-learner`; repeat it for more. Replaces the study
    /// config's `hypotheses` (default: the paper's, adaptive ahead of each fixed agent, lower
    /// on workload). A pair counts only when it rejects in the hypothesis' direction.
    #[arg(long = "hypothesis", value_name = "HYPOTHESIS")]
    hypotheses: Vec<String>,
    /// People in the pilot each pair's simulated effect (d_z) comes from.
    #[arg(long, default_value_t = defaults::EFFECT_PARTICIPANTS)]
    effect_participants: usize,
    /// Output format.
    #[arg(long, value_enum, default_value = "text")]
    format: Format,
    /// Worker threads (default: one per core). The output does not depend on it.
    #[arg(long)]
    threads: Option<usize>,
    /// No progress on stderr.
    #[arg(long)]
    quiet: bool,
}

impl PowerArgs {
    fn spec(&self, study: &PilotStudy) -> Result<PowerSpec, CliError> {
        let hypotheses = if self.hypotheses.is_empty() {
            study.hypotheses.clone().unwrap_or_else(hypothesis::paper)
        } else {
            super::hypothesis_flags(&self.hypotheses)?
        };
        let participants = parse_grid(&self.participants)
            .map_err(|e| CliError::Input(format!("invalid --participants: {e}")))?;
        let spec = PowerSpec {
            participants,
            replications: self.replications,
            alpha: self.alpha,
            targets: self.target.clone(),
            seed: self.seed,
            health_weight: self.health_weight,
            preference_noise: self.preference_noise,
            trust_memory: self.trust_memory,
            population: super::members(self.participants_file.as_deref(), study)?,
            null: self.null,
            hypotheses,
            effect_participants: self.effect_participants,
        };
        spec.validate().map_err(|e| {
            let flag = match e.field.as_str() {
                "targets" => "target".to_string(),
                f => f.replace('_', "-"),
            };
            CliError::Input(format!("invalid --{flag}: {}", e.reason))
        })?;
        Ok(spec)
    }
}

/// Prints the progress about once a percent, with the time left at the rate so far.
fn progress(total: usize, quiet: bool) -> impl Fn(usize) + Sync {
    let started = Instant::now();
    let every = (total / 100).max(1);
    move |done: usize| {
        if quiet || !(done.is_multiple_of(every) || done == total) {
            return;
        }
        let elapsed = started.elapsed().as_secs_f64();
        let left = elapsed / done as f64 * (total - done) as f64;
        eprintln!(
            "power: {done}/{total} replications ({:.0}%), {elapsed:.1} s, about {left:.0} s left",
            100.0 * done as f64 / total as f64
        );
    }
}

pub fn run(args: PowerArgs) -> Result<(), CliError> {
    let study = super::read_study(&args.study)?;
    let spec = args.spec(&study)?;
    let people = match &args.participants_file {
        Some(path) => format!("the members of {path}"),
        None => "the 45 fitted participants".into(),
    };
    let pool = super::thread_pool(args.threads)?;
    let report = progress(spec.replications, args.quiet);
    let estimate = pool
        .install(|| power::run(&study, &spec, &report))
        .map_err(|e| CliError::Runtime(e.to_string()))?;
    if args.format != Format::Text {
        for h in estimate.hypotheses.iter().filter(|h| h.test.is_some()) {
            let reached = h.smallest_n.iter().all(|s| s.participants.is_some());
            if !h.in_direction || !reached {
                eprintln!("trustaware: warning: {}: {}", h.hypothesis, h.verdict);
            }
        }
    }
    let mut out = Vec::new();
    match args.format {
        Format::Text => write_text(&mut out, &study, &spec, &estimate, &people),
        Format::Json => write_json(&mut out, &study, &spec, &estimate, &people),
        Format::Csv => out.write_all(power::write::csv(&estimate).as_bytes()),
        Format::Svg => {
            out.write_all(power::write::svg(&study.study_id, &spec, &estimate).as_bytes())
        }
    }
    .map_err(|e| CliError::Runtime(format!("could not format output: {e}")))?;
    let stdout = std::io::stdout();
    let mut lock = stdout.lock();
    lock.write_all(&out)
        .and_then(|()| lock.flush())
        .map_err(|e| CliError::Runtime(format!("could not write output: {e}")))
}

fn write_json(
    out: &mut Vec<u8>,
    study: &PilotStudy,
    spec: &PowerSpec,
    estimate: &PowerEstimate,
    people: &str,
) -> std::io::Result<()> {
    let v = serde_json::json!({
        "trust_params": people,
        "study_id": study.study_id,
        "seed": spec.seed,
        "health_weight": spec.health_weight.text(),
        "preference_noise": spec.preference_noise,
        "trust_memory": spec.trust_memory,
        "counterbalancing": counterbalancing(study),
        "null": spec.null.map(Strategy::name),
        "estimate": estimate,
    });
    serde_json::to_writer_pretty(&mut *out, &v)?;
    writeln!(out)
}

/// How the rows of the Latin square are filled, in words.
fn counterbalancing(study: &PilotStudy) -> String {
    match study.counterbalance {
        Counterbalance::LatinSquare => "Latin-square rows as the collector assigns them: each \
             participant the least-used row (the lowest on a tie), so rows fill 0, 1, 2, 0, ...; \
             an N not a multiple of 3 leaves the first rows one participant larger"
            .into(),
        Counterbalance::Fixed => "the study's fixed order for everyone".into(),
    }
}

/// Participants per Latin-square row in a design of `n`, `a/b/c`.
fn rows(study: &PilotStudy, n: usize) -> String {
    let mut counts = [0; 3];
    for (row, _) in study.orders(n) {
        counts[row] += 1;
    }
    counts.map(|c| c.to_string()).join("/")
}

/// Power as a bar of eighths, one character per design.
fn curve(points: &[power::PowerPoint]) -> String {
    const BARS: [char; 9] = [' ', '▁', '▂', '▃', '▄', '▅', '▆', '▇', '█'];
    points
        .iter()
        .map(|p| BARS[(p.power * 8.0).round() as usize])
        .collect()
}

fn write_text(
    out: &mut Vec<u8>,
    study: &PilotStudy,
    spec: &PowerSpec,
    estimate: &PowerEstimate,
    people: &str,
) -> std::io::Result<()> {
    writeln!(
        out,
        "Power by simulation: study {}, {} replications per design, alpha {}, seed {}",
        study.study_id, spec.replications, spec.alpha, spec.seed
    )?;
    writeln!(
        out,
        "Hypotheses (a pair counts only when it rejects in the hypothesis' direction; the \
         effect d_z from a pilot of {} people):",
        spec.effect_participants
    )?;
    let width = estimate
        .hypotheses
        .iter()
        .map(|h| h.hypothesis.len())
        .max()
        .unwrap_or(0);
    for h in &estimate.hypotheses {
        writeln!(out, "  {:<width$}  {}", h.hypothesis, h.verdict)?;
    }
    writeln!(
        out,
        "Simulated people of the model (docs/planning.md): trust parameters \
         of {people}, health weight {}, preference noise {}, trust memory {}.",
        spec.health_weight.text(),
        spec.preference_noise,
        spec.trust_memory
    )?;
    writeln!(out, "Counterbalancing: {}.", counterbalancing(study))?;
    if let Some(s) = spec.null {
        writeln!(
            out,
            "Null design: the agent plays {} in all three conditions, so each rejection is a \
             Type I error and each power below is a test's Type I error rate.",
            s.name()
        )?;
    }
    writeln!(
        out,
        "Each cell: the share of replications in which the test's p (omnibus: as reported, \
         Greenhouse-Geisser when Mauchly rejects sphericity; pairs: Bonferroni) is below alpha, \
         +- its Monte Carlo standard error; a pair a hypothesis names counts only in its \
         direction, and the share significant the other way (sign errors) follows in brackets. \
         The omnibus and the other pairs count either direction."
    )?;
    for m in &estimate.measures {
        writeln!(out, "\n{}", m.label)?;
        write!(out, "{:>6}  {:>8}", "N", "rows")?;
        for t in &m.tests {
            write!(out, "  {:>w$}", t.test, w = t.test.len().max(23))?;
        }
        writeln!(out)?;
        for (i, &n) in estimate.participants.iter().enumerate() {
            write!(out, "{n:>6}  {:>8}", rows(study, n))?;
            for t in &m.tests {
                let p = &t.power[i];
                let cell = if t.hypothesis.is_some() {
                    format!("{:.3} +- {:.3} [{:.3}]", p.power, p.mc_se, p.sign_errors)
                } else {
                    format!("{:.3} +- {:.3}", p.power, p.mc_se)
                };
                write!(out, "  {cell:>w$}", w = t.test.len().max(23))?;
            }
            writeln!(out)?;
        }
        writeln!(
            out,
            "  power over N (a bar per N: empty 0, full 1); the smallest N reaching each target:"
        )?;
        for t in &m.tests {
            let smallest: Vec<String> = t
                .smallest_n
                .iter()
                .map(|s| match s.participants {
                    Some(n) => format!("{:.0}%: N = {n}", 100.0 * s.target),
                    None => format!("{:.0}%: not reached", 100.0 * s.target),
                })
                .collect();
            let counted = match &t.hypothesis {
                Some(h) => format!(" ({h})"),
                None => String::new(),
            };
            writeln!(
                out,
                "  {:<28} |{}|  {}{counted}",
                t.test,
                curve(&t.power),
                smallest.join(", ")
            )?;
        }
    }
    Ok(())
}
