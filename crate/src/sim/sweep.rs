//! Grids of simulated missions: the paper's simulation study (docs/reproduction.md).
//!
//! A [`SweepSpec`] spans strategies x threat levels x robot weights x human weights; each cell
//! runs `sims` missions. Mission `k` of a cell is seeded from `(seed, k, d, w^h_h)` only, so
//! cells that differ in strategy or robot weight meet the same humans and the same threats
//! (common random numbers), and results do not depend on the order cells run in.

use super::{
    MissionSpec, MissionTrace, Modelling, ParticipantGroup, RatingNoise, draw_from, mix_seed,
    simulate_mission,
};
use crate::error::FieldError;
use crate::mission::MissionConfig;
use crate::strategy::{AgentConfig, Strategy};
use crate::threat::ThreatSchedule;
use crate::trust::TrustParams;
use rand::SeedableRng;
use rand::rngs::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// Parses an axis: `x`, `a,b,c` or `start:step:end` (inclusive, the end kept when the steps
/// land on it within 1e-9).
///
/// ```
/// use trustaware::sim::sweep::parse_axis;
/// assert_eq!(parse_axis("0.3").unwrap(), vec![0.3]);
/// assert_eq!(parse_axis("0.1,0.5").unwrap(), vec![0.1, 0.5]);
/// assert_eq!(parse_axis("0:0.25:1").unwrap(), vec![0.0, 0.25, 0.5, 0.75, 1.0]);
/// assert!(parse_axis("1:0:2").is_err());
/// ```
pub fn parse_axis(text: &str) -> Result<Vec<f64>, String> {
    let text = text.trim();
    if text.is_empty() {
        return Err("is empty".into());
    }
    let number = |s: &str| -> Result<f64, String> {
        let s = s.trim();
        parse_decimal(s).map_err(|e| match e {
            DecimalError::Syntax => format!("`{s}` is not a number"),
            DecimalError::Range => format!(
                "`{s}` has too many digits or too large an exponent for an axis \
                 (at most 15 significant digits, exponent within ±22)"
            ),
        })
    };
    let parts: Vec<&str> = text.split(':').collect();
    match parts.as_slice() {
        [start, step, end] => {
            let (start, step, end) = (number(start)?, number(step)?, number(end)?);
            if step <= 0.0 {
                return Err(format!("step must be positive, got {step}"));
            }
            if end < start {
                return Err(format!("end {end} is before start {start}"));
            }
            let n = ((end - start) / step + 1e-9).floor() as usize + 1;
            if n > 100_000 {
                return Err(format!("has {n} points; at most 100000"));
            }
            // Rounded to 12 decimals so 0.1 steps print as 0.3, not 0.30000000000000004.
            Ok((0..n)
                .map(|i| ((start + i as f64 * step) * 1e12).round() / 1e12)
                .collect())
        }
        [_] => text.split(',').map(number).collect(),
        _ => Err("must be `x`, `a,b,c` or `start:step:end`".into()),
    }
}

/// Why [`parse_decimal`] refused a number.
#[derive(Debug, PartialEq)]
enum DecimalError {
    /// Not a decimal number at all.
    Syntax,
    /// A decimal number outside the fast path.
    Range,
}

/// The powers of ten that are exact in an `f64`.
const POW10: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

/// A decimal number (`0.25`, `-1`, `.5`, `5.`, `2.5e-3`), rounded exactly as
/// `str::parse::<f64>` rounds it, for the numbers an axis holds.
///
/// Why not `str::parse`: the standard library's general float parser and its tables add some
/// 19 KB to the wasm module, whose budget (300 KB with its JS glue) it would break, and an axis
/// never needs more than Clinger's fast path: the significant digits as an integer `m <= 2^53`
/// and a decimal exponent `|e| <= 22`, where `m` and `10^|e|` are exact `f64`s, so the one IEEE
/// multiply or divide is the correctly rounded value (W. D. Clinger, "How to read floating point
/// numbers accurately", PLDI 1990). Anything else is [`DecimalError::Range`]; `inf` and `nan`
/// are not numbers here.
fn parse_decimal(s: &str) -> Result<f64, DecimalError> {
    let (negative, rest) = match s.as_bytes().first() {
        Some(b'-') => (true, &s[1..]),
        Some(b'+') => (false, &s[1..]),
        _ => (false, s),
    };
    let (mantissa, exponent) = match rest.find(['e', 'E']) {
        Some(i) => (&rest[..i], Some(&rest[i + 1..])),
        None => (rest, None),
    };
    let (int_part, frac_part) = mantissa.split_once('.').unwrap_or((mantissa, ""));
    let all_digits = |t: &str| t.bytes().all(|c| c.is_ascii_digit());
    if (int_part.is_empty() && frac_part.is_empty())
        || !all_digits(int_part)
        || !all_digits(frac_part)
    {
        return Err(DecimalError::Syntax);
    }
    let mut exp10: i64 = match exponent {
        None => 0,
        Some(e) => {
            let digits = e.strip_prefix(['+', '-']).unwrap_or(e);
            if digits.is_empty() || !all_digits(digits) {
                return Err(DecimalError::Syntax);
            }
            // Saturated: any exponent this large is out of range anyway.
            let magnitude = digits
                .bytes()
                .fold(0i64, |acc, c| (acc * 10 + i64::from(c - b'0')).min(1 << 32));
            if e.starts_with('-') {
                -magnitude
            } else {
                magnitude
            }
        }
    };
    exp10 -= frac_part.len() as i64;
    let digits: Vec<u8> = int_part.bytes().chain(frac_part.bytes()).collect();
    let first = digits.iter().position(|&c| c != b'0');
    let Some(first) = first else {
        return Ok(if negative { -0.0 } else { 0.0 });
    };
    let last = digits.iter().rposition(|&c| c != b'0').unwrap_or(first);
    exp10 += (digits.len() - 1 - last) as i64;
    let significant = &digits[first..=last];
    if significant.len() > 19 {
        return Err(DecimalError::Range);
    }
    let m = significant
        .iter()
        .fold(0u64, |acc, &c| acc * 10 + u64::from(c - b'0'));
    if m > 1 << 53 || exp10.unsigned_abs() > 22 {
        return Err(DecimalError::Range);
    }
    let m = m as f64;
    let v = if exp10 >= 0 {
        m * POW10[exp10 as usize]
    } else {
        m / POW10[(-exp10) as usize]
    };
    Ok(if negative { -v } else { v })
}

/// A grid of simulated missions.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepSpec {
    /// Strategies to compare.
    pub strategies: Vec<Strategy>,
    /// Prior threat levels `d`.
    pub threat_levels: Vec<f64>,
    /// Robot health weights `w^r_h`.
    pub robot_health_weights: Vec<f64>,
    /// Human health weights `w^h_h`.
    pub human_health_weights: Vec<f64>,
    /// Simulated humans per cell.
    pub sims: usize,
    /// Sites per mission.
    pub num_sites: usize,
    /// Master seed.
    pub seed: u64,
    /// Agent settings; its strategy, weight, prior and length are set per cell.
    pub agent: AgentConfig,
    /// Where the humans' `theta` comes from (unless `participants` is given).
    #[serde(default)]
    pub group: ParticipantGroup,
    /// Health and time bookkeeping.
    #[serde(default)]
    pub mission: MissionConfig,
    /// Whether each human also rates trust before the first site.
    #[serde(default = "super::default_true")]
    pub initial_rating: bool,
    /// The modelling choices the paper leaves open ([`Modelling`]).
    #[serde(default)]
    #[cfg_attr(target_arch = "wasm32", serde(skip))]
    pub modelling: Modelling,
    /// A population of its own to draw the humans' `theta` from uniformly, instead of the 45
    /// shipped sets ([`super::population::Population::members`]).
    #[serde(default)]
    pub participants: Option<Vec<TrustParams>>,
}

/// One cell of a sweep.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Cell {
    /// Position in [`SweepSpec::cells`].
    pub index: usize,
    /// Strategy.
    pub strategy: Strategy,
    /// `d`.
    pub threat_level: f64,
    /// `w^r_h`.
    pub robot_health_weight: f64,
    /// `w^h_h`.
    pub human_health_weight: f64,
}

/// What a cell's missions averaged to: one output row.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CellSummary {
    /// Strategy.
    pub strategy: Strategy,
    /// `d`.
    pub threat_level: f64,
    /// `w^r_h` (the starting weight for the adaptive learner).
    pub robot_health_weight: f64,
    /// `w^h_h`.
    pub human_health_weight: f64,
    /// Missions simulated.
    pub sims: usize,
    /// Mean of the last rating.
    pub end_trust_mean: f64,
    /// Sample SD of the last rating.
    pub end_trust_sd: f64,
    /// Mean of each mission's mean rating.
    pub avg_trust_mean: f64,
    /// Sample SD of each mission's mean rating.
    pub avg_trust_sd: f64,
    /// Mean number of sites where the human followed the recommendation.
    pub agreements_mean: f64,
    /// Mean health left at the end.
    pub health_mean: f64,
    /// Mean seconds spent.
    pub time_mean: f64,
}

impl CellSummary {
    /// The columns of a summary table, in order: the fields' names, as the JSON form spells
    /// them. `trustaware simulate` writes this CSV header and the simulation page exports the
    /// same one (the wasm `summaryColumns`).
    pub const COLUMNS: [&'static str; 12] = [
        "strategy",
        "threat_level",
        "robot_health_weight",
        "human_health_weight",
        "sims",
        "end_trust_mean",
        "end_trust_sd",
        "avg_trust_mean",
        "avg_trust_sd",
        "agreements_mean",
        "health_mean",
        "time_mean",
    ];

    /// What each of [`COLUMNS`](Self::COLUMNS) holds and in which unit, in the same order:
    /// the `# column` lines of [`SweepSpec::csv_preamble`].
    pub const UNITS: [&'static str; 12] = [
        "strategy name (non-learner, non-adaptive, adaptive)",
        "threat level d: prior probability of a threat at a site, 0-1",
        "robot's health weight w^r_h, 0-1 (the adaptive learner's starting weight)",
        "simulated human's health weight w^h_h, 0-1",
        "simulated humans (missions) in the cell",
        "mean over the cell's humans of the last trust rating, 0-1",
        "sample SD (n - 1) of the last trust rating, 0-1",
        "mean over the cell's humans of each mission's mean trust rating, 0-1",
        "sample SD (n - 1) of each mission's mean trust rating, 0-1",
        "mean number of sites where the human followed the recommendation (sites)",
        "mean health left at the end (health points)",
        "mean mission time spent (seconds)",
    ];

    /// The row as text, in [`COLUMNS`](Self::COLUMNS) order: the strategy's name and each
    /// number in Rust's shortest form that reads back as the same `f64` (`0.3`, `120`,
    /// `0.0000001`, `NaN`), not the `csv` crate's own float format (`120.0`, `1e-7`).
    pub fn fields(&self) -> [String; 12] {
        [
            self.strategy.name().to_string(),
            self.threat_level.to_string(),
            self.robot_health_weight.to_string(),
            self.human_health_weight.to_string(),
            self.sims.to_string(),
            self.end_trust_mean.to_string(),
            self.end_trust_sd.to_string(),
            self.avg_trust_mean.to_string(),
            self.avg_trust_sd.to_string(),
            self.agreements_mean.to_string(),
            self.health_mean.to_string(),
            self.time_mean.to_string(),
        ]
    }
}

/// One simulated human's mission in a cell: a row of the per-human table
/// (`trustaware simulate --per-human`, the simulation page's per-human CSV). A cell's
/// [`CellSummary`] is the mean and SD of its rows.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct HumanRow {
    /// Strategy.
    pub strategy: Strategy,
    /// `d`.
    pub threat_level: f64,
    /// `w^r_h` (the starting weight for the adaptive learner).
    pub robot_health_weight: f64,
    /// `w^h_h`.
    pub human_health_weight: f64,
    /// Mission `k` of the cell, seeded by `(seed, k, d, w^h_h)`.
    pub sim: usize,
    /// The human's trust dynamics `theta`, drawn from the participants.
    pub alpha0: f64,
    /// See `alpha0`.
    pub beta0: f64,
    /// See `alpha0`.
    pub ws: f64,
    /// See `alpha0`.
    pub wf: f64,
    /// The last rating.
    pub end_trust: f64,
    /// The mean of the post-site ratings.
    pub avg_trust: f64,
    /// Sites where the human followed the recommendation.
    pub agreements: usize,
    /// Health left at the end.
    pub health: f64,
    /// Seconds spent.
    pub time: f64,
}

impl HumanRow {
    /// The columns of the per-human table, in order (the fields' names).
    pub const COLUMNS: [&'static str; 14] = [
        "strategy",
        "threat_level",
        "robot_health_weight",
        "human_health_weight",
        "sim",
        "alpha0",
        "beta0",
        "ws",
        "wf",
        "end_trust",
        "avg_trust",
        "agreements",
        "health",
        "time",
    ];

    /// What each of [`COLUMNS`](Self::COLUMNS) holds and in which unit.
    pub const UNITS: [&'static str; 14] = [
        CellSummary::UNITS[0],
        CellSummary::UNITS[1],
        CellSummary::UNITS[2],
        CellSummary::UNITS[3],
        "mission k of the cell (0-based; seeded by seed, k, d and w^h_h)",
        "the human's alpha_0 (pseudo-count), drawn from the participants",
        "the human's beta_0 (pseudo-count)",
        "the human's v^s, gain in alpha after a success",
        "the human's v^f, gain in beta after a failure",
        "the last trust rating, 0-1",
        "mean of the mission's trust ratings after each site, 0-1",
        "sites where the human followed the recommendation (sites)",
        "health left at the end (health points)",
        "mission time spent (seconds)",
    ];

    /// The row of mission `sim` of `cell`.
    pub fn new(cell: &Cell, sim: usize, trace: &MissionTrace) -> HumanRow {
        let last = trace.trials.last();
        HumanRow {
            strategy: cell.strategy,
            threat_level: cell.threat_level,
            robot_health_weight: cell.robot_health_weight,
            human_health_weight: cell.human_health_weight,
            sim,
            alpha0: trace.human.alpha0,
            beta0: trace.human.beta0,
            ws: trace.human.v_s,
            wf: trace.human.v_f,
            end_trust: trace.end_trust().unwrap_or(f64::NAN),
            avg_trust: trace.average_trust().unwrap_or(f64::NAN),
            agreements: trace.agreements(),
            health: last.map_or(f64::NAN, |x| x.health_after),
            time: last.map_or(f64::NAN, |x| x.time_after_s),
        }
    }

    /// The row as text, in [`COLUMNS`](Self::COLUMNS) order, numbers as in
    /// [`CellSummary::fields`].
    pub fn fields(&self) -> [String; 14] {
        [
            self.strategy.name().to_string(),
            self.threat_level.to_string(),
            self.robot_health_weight.to_string(),
            self.human_health_weight.to_string(),
            self.sim.to_string(),
            self.alpha0.to_string(),
            self.beta0.to_string(),
            self.ws.to_string(),
            self.wf.to_string(),
            self.end_trust.to_string(),
            self.avg_trust.to_string(),
            self.agreements.to_string(),
            self.health.to_string(),
            self.time.to_string(),
        ]
    }
}

/// Sample mean and SD (`n - 1`; 0 for fewer than two values).
pub fn mean_sd(values: &[f64]) -> (f64, f64) {
    let n = values.len();
    if n == 0 {
        return (f64::NAN, f64::NAN);
    }
    let mean = values.iter().sum::<f64>() / n as f64;
    if n < 2 {
        return (mean, 0.0);
    }
    let ss: f64 = values.iter().map(|v| (v - mean) * (v - mean)).sum();
    (mean, (ss / (n - 1) as f64).sqrt())
}

impl SweepSpec {
    /// Checks the axes and settings; the error names the field.
    pub fn validate(&self) -> Result<(), FieldError> {
        let axes: [(&str, &Vec<f64>); 3] = [
            ("threat_levels", &self.threat_levels),
            ("robot_health_weights", &self.robot_health_weights),
            ("human_health_weights", &self.human_health_weights),
        ];
        if self.strategies.is_empty() {
            return Err(FieldError::new(
                "strategies",
                "is empty: give at least one strategy",
            ));
        }
        for (field, axis) in axes {
            if axis.is_empty() {
                return Err(FieldError::new(field, "is empty: give at least one value"));
            }
            for v in axis {
                crate::error::check_range(field, *v, 0.0, 1.0)?;
            }
        }
        if self.sims == 0 {
            return Err(FieldError::new("sims", "must be at least 1"));
        }
        if let Some(members) = &self.participants {
            if members.is_empty() {
                return Err(FieldError::new("participants", "holds no parameter set"));
            }
            for (i, p) in members.iter().enumerate() {
                p.validate().map_err(|e| {
                    FieldError::new(format!("participants[{i}].{}", e.field), e.to_string())
                })?;
            }
        }
        let cells = self.strategies.len()
            * self.threat_levels.len()
            * self.robot_health_weights.len()
            * self.human_health_weights.len();
        if cells.saturating_mul(self.sims) > 100_000_000 {
            return Err(FieldError::new(
                "sims",
                "the grid would run more than 100 million missions",
            ));
        }
        let mut agent = self.agent.clone();
        agent.num_sites = self.num_sites;
        agent.validate().map_err(|e| {
            if e.field == "num_sites" {
                FieldError::new("num_sites", e.reason)
            } else {
                e.within("agent")
            }
        })?;
        self.mission.validate().map_err(|e| e.within("mission"))?;
        self.modelling.validate().map_err(|e| e.within("modelling"))
    }

    /// Every cell, strategies outermost, then `d`, `w^r_h`, `w^h_h`.
    pub fn cells(&self) -> Vec<Cell> {
        let mut out = Vec::new();
        for &strategy in &self.strategies {
            for &threat_level in &self.threat_levels {
                for &robot_health_weight in &self.robot_health_weights {
                    for &human_health_weight in &self.human_health_weights {
                        out.push(Cell {
                            index: out.len(),
                            strategy,
                            threat_level,
                            robot_health_weight,
                            human_health_weight,
                        });
                    }
                }
            }
        }
        out
    }

    /// The `#` comment lines a summary CSV of this sweep starts with (`trustaware simulate
    /// --format csv` and the simulation page's download alike): the program and version, every
    /// setting that chose the numbers (axes, humans per cell, sites, seed, the agent's kappa,
    /// discount and costs, the participants' group and their data file, the mission's
    /// bookkeeping) and each column's meaning and unit. `read.csv(comment.char = "#")` in R and
    /// `pandas.read_csv(comment="#")` skip them (docs/reproduction.md, "The CSV").
    /// `per_human`: the table is [`HumanRow`]s, not [`CellSummary`]s.
    pub fn csv_preamble(&self, per_human: bool) -> String {
        self.csv_preamble_with(&|v| v.to_string(), per_human)
    }

    /// [`csv_preamble`](Self::csv_preamble) with numbers written by `number`: the wasm module
    /// passes JavaScript's `Number.toString`, which prints every value an axis or a setting
    /// takes as Rust does (`0.3`, `10`) and spares the module Rust's float formatting (some
    /// 20 KB of its 300 KB budget).
    pub fn csv_preamble_with(&self, number: &dyn Fn(f64) -> String, per_human: bool) -> String {
        let list = |xs: &[f64]| xs.iter().map(|&x| number(x)).collect::<Vec<_>>().join(",");
        let strategies: Vec<&str> = self.strategies.iter().map(|s| s.name()).collect();
        let m = &self.mission;
        let a = &self.agent;
        let h = &self.modelling.human;
        let beta = |(a, b): (f64, f64)| format!("Beta({}, {})", number(a), number(b));
        let participants = match &self.participants {
            Some(members) => format!(
                "{} parameter sets of a population file (simulate --participants)",
                members.len()
            ),
            None => format!(
                "{} of the 45 fitted participants in crate/data/trust-params-bhat2022.json",
                self.group.name()
            ),
        };
        let settings: [(&str, String); 19] = [
            ("strategies", strategies.join(",")),
            ("threat_levels", list(&self.threat_levels)),
            ("robot_health_weights", list(&self.robot_health_weights)),
            ("human_health_weights", list(&self.human_health_weights)),
            ("sims", self.sims.to_string()),
            ("sites", self.num_sites.to_string()),
            ("seed", self.seed.to_string()),
            ("kappa", number(a.kappa)),
            ("discount", number(a.discount)),
            (
                "health_cost",
                format!("{} (reward units)", number(a.costs.health)),
            ),
            (
                "time_cost",
                format!("{} (reward units)", number(a.costs.time)),
            ),
            ("performance_rule", a.performance_rule.name().to_string()),
            ("participants", participants),
            (
                "human_model",
                format!(
                    "kappa {}, performance rule {}, ratings {}, prior scale {}",
                    number(h.kappa),
                    h.rule.name(),
                    match h.ratings {
                        RatingNoise::Beta => "beta".to_string(),
                        RatingNoise::None => "none".to_string(),
                        RatingNoise::Normal { sd } => format!("normal:{}", number(sd)),
                    },
                    number(h.prior_scale)
                ),
            ),
            (
                "sensor",
                format!(
                    "reading {} over a threat, {} over a clear site",
                    beta(self.modelling.sensor.threat),
                    beta(self.modelling.sensor.clear)
                ),
            ),
            ("initial_rating", self.initial_rating.to_string()),
            (
                "initial_health",
                format!("{} (health points)", number(m.initial_health)),
            ),
            (
                "health_loss",
                format!(
                    "{} (health points per threat met without the robot)",
                    number(m.health_loss)
                ),
            ),
            (
                "mission_time",
                format!(
                    "{} s per search, {} s more with the robot, limit {}",
                    number(m.search_time_s),
                    number(m.rarv_time_s),
                    m.time_limit_s
                        .map_or("none".to_string(), |t| format!("{} s", number(t)))
                ),
            ),
        ];
        // Stated only when it is not the paper's model, so that the files of every sweep made
        // before the choice existed keep their bytes.
        let mut settings = settings.to_vec();
        if a.threat_belief != crate::threat::ThreatBelief::Reading {
            settings.push((
                "threat_belief",
                format!(
                    "{} (the agent's threat probability is P(threat | reading, d) under the sensor)",
                    a.threat_belief.name()
                ),
            ));
        }
        let (rows, columns, units): (&str, &[&str], &[&str]) = if per_human {
            (
                "one row per simulated human (mission)",
                &HumanRow::COLUMNS,
                &HumanRow::UNITS,
            )
        } else {
            (
                "one row per cell, means over the cell's simulated humans",
                &CellSummary::COLUMNS,
                &CellSummary::UNITS,
            )
        };
        let mut out = format!(
            "# trustaware {} simulate: {rows}\n",
            env!("CARGO_PKG_VERSION")
        );
        for (key, value) in settings {
            out += &format!("# {key}: {value}\n");
        }
        for (column, unit) in columns.iter().zip(units) {
            out += &format!("# column {column}: {unit}\n");
        }
        out
    }

    /// The total number of missions.
    pub fn total_missions(&self) -> usize {
        self.strategies.len()
            * self.threat_levels.len()
            * self.robot_health_weights.len()
            * self.human_health_weights.len()
            * self.sims
    }

    /// The mission spec for one cell.
    pub fn mission_spec(&self, cell: &Cell) -> MissionSpec {
        let mut agent = self.agent.clone();
        agent.strategy = cell.strategy;
        agent.num_sites = self.num_sites;
        agent.robot_health_weight = cell.robot_health_weight;
        agent.threat_prior = cell.threat_level;
        MissionSpec {
            agent,
            human_health_weight: cell.human_health_weight,
            group: self.group,
            human_params: None,
            schedule: ThreatSchedule::Bernoulli {
                prior: cell.threat_level,
            },
            mission: self.mission,
            initial_rating: self.initial_rating,
            modelling: self.modelling,
        }
    }

    /// Simulated mission `sim` of `cell`.
    pub fn run_mission(&self, cell: &Cell, sim: usize) -> Result<MissionTrace, FieldError> {
        let seed = mix_seed(
            self.seed,
            &[
                sim as u64,
                cell.threat_level.to_bits(),
                cell.human_health_weight.to_bits(),
            ],
        );
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut spec = self.mission_spec(cell);
        // Drawn first, where `simulate_mission` draws from the group, so a population holding
        // the 45 shipped sets in their order gives the same missions as `group: all`.
        if let Some(members) = &self.participants {
            spec.human_params = Some(draw_from(members, &mut rng));
        }
        simulate_mission(&spec, &mut rng)
    }

    /// All missions of `cell`, summarized.
    pub fn run_cell(&self, cell: &Cell) -> Result<CellSummary, FieldError> {
        Ok(summarize(cell, &self.run_humans(cell)?))
    }

    /// All missions of `cell`, one [`HumanRow`] each.
    pub fn run_humans(&self, cell: &Cell) -> Result<Vec<HumanRow>, FieldError> {
        (0..self.sims)
            .map(|k| Ok(HumanRow::new(cell, k, &self.run_mission(cell, k)?)))
            .collect()
    }
}

/// Averages the missions of one cell (its [`HumanRow`]s) into a row.
pub fn summarize(cell: &Cell, humans: &[HumanRow]) -> CellSummary {
    let collect = |f: &dyn Fn(&HumanRow) -> f64| humans.iter().map(f).collect::<Vec<f64>>();
    let (end_trust_mean, end_trust_sd) = mean_sd(&collect(&|h| h.end_trust));
    let (avg_trust_mean, avg_trust_sd) = mean_sd(&collect(&|h| h.avg_trust));
    let (agreements_mean, _) = mean_sd(&collect(&|h| h.agreements as f64));
    let (health_mean, _) = mean_sd(&collect(&|h| h.health));
    let (time_mean, _) = mean_sd(&collect(&|h| h.time));
    CellSummary {
        strategy: cell.strategy,
        threat_level: cell.threat_level,
        robot_health_weight: cell.robot_health_weight,
        human_health_weight: cell.human_health_weight,
        sims: humans.len(),
        end_trust_mean,
        end_trust_sd,
        avg_trust_mean,
        avg_trust_sd,
        agreements_mean,
        health_mean,
        time_mean,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axis_errors_are_specific() {
        assert!(parse_axis("").unwrap_err().contains("empty"));
        assert!(parse_axis("a,b").unwrap_err().contains("`a`"));
        assert!(parse_axis("1:2").unwrap_err().contains("start:step:end"));
        assert!(parse_axis("1:0.1:0").unwrap_err().contains("before"));
        assert_eq!(parse_axis("0:0.05:1").unwrap().len(), 21);
        assert_eq!(parse_axis("0:0.1:1").unwrap()[3], 0.3);
    }

    /// The CSV columns are the struct's fields in declaration order (so the CSV and the JSON
    /// form agree), and `fields` puts each value under its own column.
    #[test]
    fn columns_are_the_serialized_fields_in_order() {
        let row = CellSummary {
            strategy: Strategy::NonLearner,
            threat_level: 0.1,
            robot_health_weight: 0.2,
            human_health_weight: 0.3,
            sims: 4,
            end_trust_mean: 0.5,
            end_trust_sd: 0.6,
            avg_trust_mean: 0.7,
            avg_trust_sd: 0.8,
            agreements_mean: 9.0,
            health_mean: 10.5,
            time_mean: f64::NAN,
        };
        let json = serde_json::to_string(&row).unwrap();
        let keys: Vec<&str> = json
            .trim_matches(|c| c == '{' || c == '}')
            .split(',')
            .map(|kv| kv.split(':').next().unwrap().trim_matches('"'))
            .collect();
        assert_eq!(keys, CellSummary::COLUMNS);
        assert_eq!(
            row.fields(),
            [
                "non-learner",
                "0.1",
                "0.2",
                "0.3",
                "4",
                "0.5",
                "0.6",
                "0.7",
                "0.8",
                "9",
                "10.5",
                "NaN"
            ]
        );
    }

    /// Reference: the standard library's correctly rounded parser. Every number
    /// `parse_decimal` takes reads as the same bits; every non-number it refuses, std refuses
    /// too (or reads as a non-finite value); everything within the fast path is taken.
    #[test]
    fn parse_decimal_matches_std_within_the_fast_path() {
        use rand::RngExt;
        let same = |s: &str| match parse_decimal(s) {
            Ok(v) => assert_eq!(v.to_bits(), s.parse::<f64>().unwrap().to_bits(), "{s}"),
            Err(e) => panic!("{s}: {e:?}"),
        };
        for s in [
            "0",
            "-0",
            "+0",
            "1",
            "0.3",
            "0.1",
            "0.7",
            "1e-7",
            "0.0000001",
            ".5",
            "5.",
            "+.5e1",
            "1E+5",
            "2.5e-3",
            "00012.3400",
            "9007199254740992",
            "123456789012345e-22",
            "1e22",
            "4.9e-21",
        ] {
            same(s);
        }
        for s in [
            "",
            ".",
            "+",
            "-",
            "e1",
            "1e",
            "1e+",
            "1.2.3",
            "0x10",
            "0b1",
            "1_0",
            "--1",
            "1 ",
            "inf",
            "-infinity",
            "NaN",
            "١",
            "1e--2",
        ] {
            assert_eq!(parse_decimal(s), Err(DecimalError::Syntax), "{s}");
            assert!(s.parse::<f64>().map_or(true, |v| !v.is_finite()), "{s}");
        }
        for s in [
            "1e23",
            "1e-23",
            "9007199254740993",
            "12345678901234567890",
            "1e400",
        ] {
            assert_eq!(parse_decimal(s), Err(DecimalError::Range), "{s}");
        }
        // Seeded random decimals with up to 15 significant digits, the point anywhere within
        // 22 places of them, with and without an exponent.
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        for _ in 0..200_000 {
            let n = rng.random_range(1..=15usize);
            let digits: String = (0..n)
                .map(|_| char::from(b'0' + rng.random_range(0..10u8)))
                .collect();
            let s = match rng.random_range(0..3) {
                0 => {
                    let point = rng.random_range(0..=n);
                    format!("{}.{}", &digits[..point], &digits[point..])
                }
                // Trailing zeros move the exponent up by at most n - 1.
                1 => format!("{digits}e{}", rng.random_range(-22..=22 - n as i32)),
                _ => format!("0.{}{digits}", "0".repeat(rng.random_range(0..=(22 - n)))),
            };
            same(&s);
        }
    }

    #[test]
    fn mean_sd_known_values() {
        let (m, s) = mean_sd(&[2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0]);
        assert_eq!(m, 5.0);
        assert!((s - (32.0f64 / 7.0).sqrt()).abs() < 1e-12);
        assert_eq!(mean_sd(&[3.0]), (3.0, 0.0));
    }
}
