//! `trustaware simulate`: a grid of simulated missions, one row per cell (docs/reproduction.md).
//!
//! Missions run in parallel on every core (rayon); each is seeded from the master seed and its
//! own indices, so the output is identical whatever the number of threads.

use super::CliError;
use clap::{Args, ValueEnum};
use rayon::prelude::*;
use std::io::Write;
use std::sync::atomic::{AtomicUsize, Ordering};
use trustaware::reward::{Costs, PerformanceRule};
use trustaware::sim::population::Population;
use trustaware::sim::sweep::{CellSummary, HumanRow, SweepSpec, parse_axis, summarize};
use trustaware::sim::{HumanModel, Modelling, ParticipantGroup, RatingNoise};
use trustaware::strategy::{AgentConfig, Strategy};
use trustaware::threat::{SensorParams, ThreatBelief};
use trustaware::trust::TrustParams;

/// One axis of the grid, as typed on the command line.
#[derive(Clone)]
pub struct Axis(Vec<f64>);

fn axis(text: &str) -> Result<Axis, String> {
    parse_axis(text).map(Axis)
}

/// The strategies to compare.
#[derive(Clone)]
pub struct Strategies(Vec<Strategy>);

/// One strategy by its name (`--null` of `power` too).
pub fn strategy(text: &str) -> Result<Strategy, String> {
    Strategy::from_name(text.trim()).ok_or_else(|| {
        let names: Vec<&str> = Strategy::ALL.iter().map(|s| s.name()).collect();
        format!("`{}` is not one of {}", text.trim(), names.join(", "))
    })
}

fn strategies(text: &str) -> Result<Strategies, String> {
    text.split(',')
        .map(strategy)
        .collect::<Result<Vec<_>, _>>()
        .map(Strategies)
}

fn performance_rule(text: &str) -> Result<PerformanceRule, String> {
    PerformanceRule::ALL
        .into_iter()
        .find(|r| r.name() == text.trim())
        .ok_or_else(|| {
            let names: Vec<&str> = PerformanceRule::ALL.iter().map(|r| r.name()).collect();
            format!("`{}` is not one of {}", text.trim(), names.join(", "))
        })
}

/// A `Beta(a, b)` reading distribution, typed `a,b`.
fn beta_params(text: &str) -> Result<(f64, f64), String> {
    match parse_axis(text)?.as_slice() {
        [a, b] if *a > 0.0 && *b > 0.0 => Ok((*a, *b)),
        _ => Err(format!("`{text}` is not two positive numbers `a,b`")),
    }
}

#[derive(Clone, Copy, ValueEnum)]
pub enum Format {
    Csv,
    Json,
}

#[derive(Clone, Copy, ValueEnum)]
pub enum Group {
    All,
    BayesianDecisionMaker,
    Disbeliever,
    Oscillator,
}

#[derive(Args)]
pub struct SimulateArgs {
    /// Strategies: one or a comma list of non-learner, non-adaptive, adaptive.
    #[arg(long, value_parser = strategies, default_value = "non-adaptive")]
    strategy: Strategies,
    /// Robot health weights w^r_h: `x`, `a,b,c` or `start:step:end`.
    #[arg(long, value_parser = axis, default_value = "0.5")]
    robot_health_weight: Axis,
    /// Human health weights w^h_h: `x`, `a,b,c` or `start:step:end`.
    #[arg(long, value_parser = axis, default_value = "0.5")]
    human_health_weight: Axis,
    /// Prior threat levels d: `x`, `a,b,c` or `start:step:end`.
    #[arg(long, value_parser = axis, default_value = "0.7")]
    threat_level: Axis,
    /// Simulated humans per cell.
    #[arg(long, default_value_t = 10)]
    sims: usize,
    /// Sites per mission.
    #[arg(long, default_value_t = 40)]
    sites: usize,
    /// Master seed.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// The rationality kappa the robot assumes.
    #[arg(long, allow_negative_numbers = true, default_value_t = 0.2)]
    kappa: f64,
    /// Discount gamma.
    #[arg(long, allow_negative_numbers = true, default_value_t = 0.9)]
    discount: f64,
    /// Health cost H in reward units.
    #[arg(long, allow_negative_numbers = true, default_value_t = 10.0)]
    health_cost: f64,
    /// Time cost C in reward units.
    #[arg(long, allow_negative_numbers = true, default_value_t = 10.0)]
    time_cost: f64,
    /// How the agent models the person's judgement of its recommendations.
    #[arg(long, value_parser = performance_rule, default_value = "observed")]
    performance_rule: PerformanceRule,
    /// What the agent takes the drone's reading to mean: `reading` (the reading is the threat
    /// probability, the paper's model) or `posterior` (P(threat | reading, d) under the drone's
    /// reading distributions, --reading-threat and --reading-clear).
    #[arg(long, value_parser = threat_belief, default_value = "reading")]
    threat_belief: ThreatBelief,
    /// The simulated humans' rationality kappa.
    #[arg(long, allow_negative_numbers = true, default_value_t = 1.0)]
    human_kappa: f64,
    /// How the simulated humans judge a recommendation: observed (ties succeed),
    /// observed-strict (ties fail) or expected.
    #[arg(long, value_parser = performance_rule, default_value = "observed")]
    human_rule: PerformanceRule,
    /// How the simulated humans' ratings are drawn: beta, none or normal:SD.
    #[arg(long, value_parser = RatingNoise::parse, default_value = "beta")]
    rating_noise: RatingNoise,
    /// Multiplies alpha0 and beta0 of every simulated human: a firmer (>1) or looser (<1)
    /// initial trust with the same mean.
    #[arg(long, allow_negative_numbers = true, default_value_t = 1.0)]
    prior_scale: f64,
    /// The drone's reading over a threat: Beta(a, b), typed `a,b`.
    #[arg(long, value_parser = beta_params, default_value = "28,4")]
    reading_threat: (f64, f64),
    /// The drone's reading over a clear site: Beta(a, b), typed `a,b`.
    #[arg(long, value_parser = beta_params, default_value = "4,28")]
    reading_clear: (f64, f64),
    /// Participants the humans' trust parameters are drawn from.
    #[arg(long, value_enum, default_value = "all")]
    group: Group,
    /// Draw the humans' trust parameters from this population file instead (the format of
    /// crate/data/trust-params-bhat2022.json, as `trustaware fit` writes it), uniformly over
    /// all its groups.
    #[arg(long, value_name = "FILE", conflicts_with = "group")]
    participants: Option<String>,
    /// Output format.
    #[arg(long, value_enum, default_value = "csv")]
    format: Format,
    /// One row per simulated human (mission) instead of one per cell.
    #[arg(long)]
    per_human: bool,
    /// Worker threads (default: one per core). The output does not depend on it.
    #[arg(long)]
    threads: Option<usize>,
    /// No progress on stderr.
    #[arg(long)]
    quiet: bool,
}

impl SimulateArgs {
    fn spec(&self) -> Result<SweepSpec, CliError> {
        let mut agent = AgentConfig::new(Strategy::NonAdaptive, self.sites, 0.5, 0.5);
        agent.kappa = self.kappa;
        agent.discount = self.discount;
        agent.costs = Costs {
            health: self.health_cost,
            time: self.time_cost,
        };
        agent.performance_rule = self.performance_rule;
        agent.threat_belief = self.threat_belief;
        Ok(SweepSpec {
            strategies: self.strategy.0.clone(),
            threat_levels: self.threat_level.0.clone(),
            robot_health_weights: self.robot_health_weight.0.clone(),
            human_health_weights: self.human_health_weight.0.clone(),
            sims: self.sims,
            num_sites: self.sites,
            seed: self.seed,
            agent,
            group: match self.group {
                Group::All => ParticipantGroup::All,
                Group::BayesianDecisionMaker => ParticipantGroup::BayesianDecisionMaker,
                Group::Disbeliever => ParticipantGroup::Disbeliever,
                Group::Oscillator => ParticipantGroup::Oscillator,
            },
            mission: Default::default(),
            initial_rating: true,
            modelling: Modelling {
                human: HumanModel {
                    kappa: self.human_kappa,
                    rule: self.human_rule,
                    ratings: self.rating_noise,
                    prior_scale: self.prior_scale,
                },
                sensor: SensorParams {
                    threat: self.reading_threat,
                    clear: self.reading_clear,
                },
            },
            participants: self
                .participants
                .as_deref()
                .map(|p| population("--participants", p, None))
                .transpose()?,
        })
    }
}

/// Parses `--threat-belief`.
fn threat_belief(text: &str) -> Result<ThreatBelief, String> {
    ThreatBelief::from_name(text).ok_or_else(|| format!("`{text}` is not `reading` or `posterior`"))
}

/// The members of the population file at `path`, given by `flag`, checked against the study
/// it is to play if there is one; an error names the flag, the file and the field.
pub(super) fn population(
    flag: &str,
    path: &str,
    study: Option<&trustaware::study::StudyMissions>,
) -> Result<Vec<TrustParams>, CliError> {
    let bad = |e: String| CliError::Input(format!("invalid {flag} `{path}`: {e}"));
    let text = std::fs::read_to_string(path).map_err(|e| bad(format!("cannot read it: {e}")))?;
    let population: Population = super::parse_json(&text).map_err(bad)?;
    population.validate().map_err(|e| bad(e.message()))?;
    if let Some(study) = study {
        population
            .check_study(study)
            .map_err(|e| bad(e.message()))?;
    }
    Ok(population.members())
}

/// Maps a spec field to the flag a user typed.
fn flag_for(field: &str) -> String {
    let f = field.split('.').next_back().unwrap_or(field);
    let flag = match field {
        "threat_levels" => "threat-level",
        "robot_health_weights" => "robot-health-weight",
        "human_health_weights" => "human-health-weight",
        "strategies" => "strategy",
        "num_sites" => "sites",
        "agent.costs.health" => "health-cost",
        "agent.costs.time" => "time-cost",
        "modelling.human.kappa" => "human-kappa",
        "modelling.human.prior_scale" => "prior-scale",
        "modelling.sensor" => "reading-threat / --reading-clear",
        _ => f,
    };
    format!("--{}", flag.replace('_', "-"))
}

pub fn run(args: SimulateArgs) -> Result<(), CliError> {
    let spec = args.spec()?;
    spec.validate()
        .map_err(|e| CliError::Input(format!("invalid {}: {}", flag_for(&e.field), e.reason)))?;
    let pool = {
        let mut b = rayon::ThreadPoolBuilder::new();
        if let Some(n) = args.threads {
            if n == 0 {
                return Err(CliError::Input(
                    "invalid --threads: must be at least 1".into(),
                ));
            }
            b = b.num_threads(n);
        }
        b.build().map_err(|e| CliError::Runtime(e.to_string()))?
    };
    let cells = spec.cells();
    let total = spec.total_missions();
    let done = AtomicUsize::new(0);
    let report_every = (total / 100).max(1);
    let quiet = args.quiet;
    let started = std::time::Instant::now();
    let rows: Result<Vec<Vec<HumanRow>>, String> = pool.install(|| {
        cells
            .par_iter()
            .map(|cell| {
                (0..spec.sims)
                    .into_par_iter()
                    .map(|k| {
                        let t = spec.run_mission(cell, k).map_err(|e| e.to_string());
                        let n = done.fetch_add(1, Ordering::Relaxed) + 1;
                        if !quiet && (n.is_multiple_of(report_every) || n == total) {
                            eprintln!(
                                "simulate: {n}/{total} missions ({:.0}%), {:.1} s",
                                100.0 * n as f64 / total as f64,
                                started.elapsed().as_secs_f64()
                            );
                        }
                        t.map(|t| HumanRow::new(cell, k, &t))
                    })
                    .collect::<Result<Vec<_>, _>>()
            })
            .collect()
    });
    let humans = rows.map_err(CliError::Runtime)?;
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    let written = if args.per_human {
        let rows: Vec<&HumanRow> = humans.iter().flatten().collect();
        let preamble = spec.csv_preamble(true);
        write_table(
            &mut out,
            args.format,
            &preamble,
            &HumanRow::COLUMNS,
            &rows,
            |r| r.fields().to_vec(),
        )
    } else {
        let rows: Vec<CellSummary> = cells
            .iter()
            .zip(&humans)
            .map(|(cell, h)| summarize(cell, h))
            .collect();
        let preamble = spec.csv_preamble(false);
        write_table(
            &mut out,
            args.format,
            &preamble,
            &CellSummary::COLUMNS,
            &rows,
            |r| r.fields().to_vec(),
        )
    };
    written.map_err(|e| CliError::Runtime(format!("could not write output: {e}")))
}

/// Writes `rows` as CSV (the sweep's `#` provenance lines, the `columns` header, each row's
/// `fields`) or as JSON lines.
fn write_table<R: serde::Serialize>(
    out: &mut dyn Write,
    format: Format,
    preamble: &str,
    columns: &[&str],
    rows: &[R],
    fields: impl Fn(&R) -> Vec<String>,
) -> std::io::Result<()> {
    match format {
        Format::Csv => {
            out.write_all(preamble.as_bytes())?;
            let mut csv = csv::Writer::from_writer(&mut *out);
            csv.write_record(columns)?;
            for r in rows {
                csv.write_record(fields(r))?;
            }
            csv.flush()?;
        }
        Format::Json => {
            for r in rows {
                let line = serde_json::to_string(r).map_err(std::io::Error::other)?;
                writeln!(out, "{line}")?;
            }
        }
    }
    out.flush()
}
