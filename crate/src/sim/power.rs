//! Power analysis by simulation: the in-silico pilot ([`super::pilot`]) replicated, each
//! replication tested as `trustaware analyze` tests a study (docs/planning.md;
//! `trustaware power`).
//!
//! A replication plays the largest `N` of the grid through the study with
//! [`pilot::play_person`], measures every mission by the export's pipeline
//! ([`crate::session::missions`], which ends in [`crate::analysis::mission_measures`]) on its
//! typed trial and summary records, without writing and reading JSON, and runs the report's own per-measure analysis
//! ([`crate::report::analyze_measure`]: listwise deletion, the RM-ANOVA with Mauchly's test and
//! the Greenhouse-Geisser correction when sphericity is rejected, Bonferroni-corrected paired
//! t-tests) on the first `N` people for every `N` of the grid. A test "rejects" when the p the
//! report would print (the omnibus' reported p, a pair's Bonferroni p) is below `alpha`.
//!
//! The smaller designs of a replication are the first people of its largest one (common random
//! numbers): each `N`'s estimate is still that of `replications` independent pilots of `N`
//! people, and the curve over `N` is smoother than independent pilots would make it.
//!
//! The null design ([`PowerSpec::null`]): every condition's agent plays one strategy, each
//! mission still labelled with the condition it stands for, so the three conditions differ by
//! chance alone and each test's rejection rate is its Type I error rate on this study's data.
//!
//! Seeds: replication `r` is the pilot of seed [`replication_seed`]`(seed, r)`, so its first
//! `N` people are exactly `trustaware pilot --participants N --seed <that>`; the result is the
//! same whatever the number of threads or browser workers and however the replications are
//! split between them (counts are integers, summed in any order).
//!
//! Natively [`run`] spreads the replications over rayon's pool; the browser's simulation page
//! (web/sim/, through the analysis module's `PowerPlan`) runs ranges of them with
//! [`replications`] in its workers and merges the counts with [`add_counts`]; both end in
//! [`PowerEstimate::from_counts`] and the same writers ([`mod@write`]).

pub mod write;

/// `trustaware power`'s defaults: the CLI's flags and the simulation page's "Plan a study" form
/// start from these (the page through the analysis module's `powerDefaults()`).
pub mod defaults {
    /// `--participants`.
    pub const PARTICIPANTS: &str = "6:6:60";
    /// `--replications`.
    pub const REPLICATIONS: usize = 1000;
    /// `--alpha`.
    pub const ALPHA: f64 = 0.05;
    /// `--target`, comma-separated.
    pub const TARGETS: &str = "0.8,0.9";
    /// `--seed`.
    pub const SEED: u64 = 0;
    /// `--health-weight`.
    pub const HEALTH_WEIGHT: &str = "uniform";
    /// `--preference-noise`.
    pub const PREFERENCE_NOISE: f64 = 0.05;
}

use std::ops::Range;
use std::sync::Arc;
#[cfg(not(target_arch = "wasm32"))]
use std::sync::atomic::{AtomicUsize, Ordering};

#[cfg(not(target_arch = "wasm32"))]
use rayon::prelude::*;
use serde::Serialize;

use super::mix_seed;
use super::pilot::{self, PilotOptions, PilotStudy, PlayedPerson, WeightDistribution};
use crate::error::{FieldError, check_range};
use crate::record::Record;
use crate::report::{Measure, ReportError, analyze_measure};
use crate::session::{self, SessionData};
use crate::strategy::Strategy;
use crate::trust::TrustParams;

/// The fewest participants a design may have: the RM-ANOVA of three conditions needs at least
/// as many participants as conditions.
pub const MIN_PARTICIPANTS: usize = 3;

/// The names of each measure's tests: `omnibus`, then `<a>_vs_<b>` for the report's pairs
/// (`a` before `b` in [`Strategy::ALL`]).
pub fn test_names() -> [String; 4] {
    let s = Strategy::ALL.map(Strategy::name);
    [
        "omnibus".into(),
        format!("{}_vs_{}", s[0], s[1]),
        format!("{}_vs_{}", s[0], s[2]),
        format!("{}_vs_{}", s[1], s[2]),
    ]
}

/// One person's four measures (in [`Measure::ALL`] order), each per strategy (in
/// [`Strategy::ALL`] order); `None` for a person the report would leave out of every measure
/// (a mission whose measures are undefined).
pub type PersonValues = Option<[[Option<f64>; 3]; 4]>;

/// What a power analysis simulates and tests.
#[derive(Clone, Debug, PartialEq)]
pub struct PowerSpec {
    /// The designs' participant counts, ascending, each at least [`MIN_PARTICIPANTS`].
    pub participants: Vec<usize>,
    /// Replications per design (at least 1).
    pub replications: usize,
    /// The tests' significance level, in `(0, 1)`.
    pub alpha: f64,
    /// Target powers for the smallest `N` reaching them, each in `(0, 1]`.
    pub targets: Vec<f64>,
    /// The master seed.
    pub seed: u64,
    /// The simulated people's true health weights.
    pub health_weight: WeightDistribution,
    /// Half-width of the noise on the reported preference.
    pub preference_noise: f64,
    /// The trust parameters people are drawn from (`None`: the 45 fitted participants).
    pub population: Option<Arc<[TrustParams]>>,
    /// The null design: `Some(s)` plays strategy `s` in all three conditions (`None`: each
    /// condition its own strategy, the study as run).
    pub null: Option<Strategy>,
}

impl PowerSpec {
    /// Checks the numbers; the error names the field (`participants`, `replications`,
    /// `alpha`, `targets`, `preference_noise`).
    pub fn validate(&self) -> Result<(), FieldError> {
        let Some(&largest) = self.participants.last() else {
            return Err(FieldError::new("participants", "needs at least one design"));
        };
        if let Some(n) = self.participants.iter().find(|&&n| n < MIN_PARTICIPANTS) {
            return Err(FieldError::new(
                "participants",
                format!(
                    "{n} is too few: the RM-ANOVA of three conditions needs at least \
                     {MIN_PARTICIPANTS} participants"
                ),
            ));
        }
        if self.participants.windows(2).any(|w| w[0] >= w[1]) {
            return Err(FieldError::new("participants", "must be ascending"));
        }
        check_range("participants", largest as f64, 3.0, 100_000.0)?;
        if self.replications == 0 {
            return Err(FieldError::new("replications", "must be at least 1"));
        }
        check_range("replications", self.replications as f64, 1.0, 10_000_000.0)?;
        if !(self.alpha > 0.0 && self.alpha < 1.0) {
            return Err(FieldError::new(
                "alpha",
                format!("{} is not in (0, 1)", self.alpha),
            ));
        }
        if let Some(t) = self.targets.iter().find(|t| !(**t > 0.0 && **t <= 1.0)) {
            return Err(FieldError::new("targets", format!("{t} is not in (0, 1]")));
        }
        self.pilot_options(0, largest).validate()
    }

    /// The pilot of replication `replication` with `participants` people.
    pub fn pilot_options(&self, replication: usize, participants: usize) -> PilotOptions {
        PilotOptions {
            participants,
            seed: replication_seed(self.seed, replication),
            health_weight: self.health_weight,
            preference_noise: self.preference_noise,
            population: self.population.clone(),
        }
    }
}

/// The pilot seed of replication `r`, below 2^53 (exact as a JavaScript number).
pub fn replication_seed(seed: u64, r: usize) -> u64 {
    mix_seed(seed, &[r as u64]) >> 11
}

/// A person's values from the typed missions, through the export's own pipeline
/// ([`session::missions`] on the trial and summary records, in the page's order; the checks
/// and exclusions included), each strategy's kept mission as the report picks it.
pub fn person_values(person: PlayedPerson) -> PersonValues {
    let mut records = Vec::new();
    for m in person.missions {
        records.extend(m.trials.into_iter().map(SessionData::Trial));
        records.push(SessionData::MissionSummary(m.summary));
    }
    let records: Vec<Record<SessionData>> = records
        .into_iter()
        .enumerate()
        .map(|(seq, data)| Record {
            seq: seq as i64,
            kind: data.kind(),
            data,
        })
        .collect();
    let missions = session::missions(&records);
    let kept = Strategy::ALL.map(|k| missions.kept().map(|(_, m)| m).find(|m| m.strategy == k));
    let mut values = [[None; 3]; 4];
    for (v, measure) in values.iter_mut().zip(Measure::ALL) {
        for (x, m) in v.iter_mut().zip(kept) {
            *x = measure.of(m?);
        }
    }
    Some(values)
}

/// Which tests reject at `alpha` for one measure (`measure`: index in [`Measure::ALL`]) of
/// `people`, in [`test_names`] order, as the report decides them; none without two complete people.
pub fn rejections(
    people: &[PersonValues],
    measure: usize,
    alpha: f64,
) -> Result<[bool; 4], ReportError> {
    let m = Measure::ALL[measure];
    let values: Vec<[Option<f64>; 3]> = people.iter().flatten().map(|p| p[measure]).collect();
    let result = analyze_measure(m.name().into(), m.label().into(), m.decimals(), &values)?;
    let mut out = [false; 4];
    out[0] = result.reported.is_some_and(|r| r.p < alpha);
    for (o, pair) in out[1..].iter_mut().zip(&result.pairwise) {
        *o = pair.p_bonferroni < alpha;
    }
    Ok(out)
}

/// Rejection counts per design (in `participants` order), measure ([`Measure::ALL`] order)
/// and test ([`test_names`] order).
pub type Counts = Vec<[[usize; 4]; 4]>;

/// No rejections yet, for every design of `spec`.
pub fn zero_counts(spec: &PowerSpec) -> Counts {
    vec![[[0; 4]; 4]; spec.participants.len()]
}

/// Adds the counts `b` to `a` (the same designs).
pub fn add_counts(a: &mut Counts, b: &Counts) {
    for (x, y) in a.iter_mut().zip(b) {
        for (xm, ym) in x.iter_mut().zip(y) {
            for (xt, yt) in xm.iter_mut().zip(ym) {
                *xt += yt;
            }
        }
    }
}

/// Why a power analysis stopped.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PowerError {
    /// The spec is wrong.
    #[error("{}", .0.message())]
    Spec(FieldError),
    /// A simulated mission failed.
    #[error("replication {replication}: {error}", error = .error.message())]
    Pilot {
        /// The replication.
        replication: usize,
        /// What failed.
        error: FieldError,
    },
    /// The statistics refused a replication's data.
    #[error("replication {replication}: {error}")]
    Stats {
        /// The replication.
        replication: usize,
        /// What they refused.
        error: ReportError,
    },
}

/// The tests of one replication, every design of `spec` a prefix of `people` (the largest).
fn count_replication(
    spec: &PowerSpec,
    replication: usize,
    people: &[PersonValues],
) -> Result<Counts, PowerError> {
    spec.participants
        .iter()
        .map(|&n| {
            let mut c = [[0; 4]; 4];
            for (measure, row) in c.iter_mut().enumerate() {
                let r = rejections(&people[..n], measure, spec.alpha)
                    .map_err(|error| PowerError::Stats { replication, error })?;
                for (x, r) in row.iter_mut().zip(r) {
                    *x = usize::from(r);
                }
            }
            Ok(c)
        })
        .collect()
}

/// The estimate over `spec.replications` replications, each `sample(r, largest N)` giving the
/// people of replication `r` (in parallel on rayon's current pool); `progress` is told the
/// number of replications done after each one.
#[cfg(not(target_arch = "wasm32"))]
pub fn estimate<F>(
    spec: &PowerSpec,
    sample: F,
    progress: &(dyn Fn(usize) + Sync),
) -> Result<PowerEstimate, PowerError>
where
    F: Fn(usize, usize) -> Result<Vec<PersonValues>, FieldError> + Sync,
{
    spec.validate().map_err(PowerError::Spec)?;
    let done = AtomicUsize::new(0);
    let counts = (0..spec.replications)
        .into_par_iter()
        .map(|r| {
            let c = sampled_replication(spec, &sample, r);
            progress(done.fetch_add(1, Ordering::Relaxed) + 1);
            c
        })
        .try_reduce(
            || zero_counts(spec),
            |mut a, b| {
                add_counts(&mut a, &b);
                Ok(a)
            },
        )?;
    Ok(PowerEstimate::from_counts(spec, &counts))
}

/// The counts of replication `r`, its people `sample(r, largest N)`.
fn sampled_replication<F>(spec: &PowerSpec, sample: &F, r: usize) -> Result<Counts, PowerError>
where
    F: Fn(usize, usize) -> Result<Vec<PersonValues>, FieldError>,
{
    let largest = spec.participants[spec.participants.len() - 1];
    let people = sample(r, largest).map_err(|error| PowerError::Pilot {
        replication: r,
        error,
    })?;
    count_replication(spec, r, &people)
}

/// The counts of the replications `range` of `study`'s pilot under `spec`, summed, one
/// replication after another: a share of [`run`]'s work (a browser worker's), whose counts
/// [`add_counts`] merges. The spec must be valid ([`PowerSpec::validate`]).
pub fn replications(
    study: &PilotStudy,
    spec: &PowerSpec,
    range: Range<usize>,
) -> Result<Counts, PowerError> {
    let sample = |r, n| pilot_people(study, spec, r, n);
    let mut counts = zero_counts(spec);
    for r in range {
        add_counts(&mut counts, &sampled_replication(spec, &sample, r)?);
    }
    Ok(counts)
}

/// The counts of a power analysis' replications gathered from shares run apart (the browser's
/// workers' ranges, [`replications`]), each replication counted once.
#[derive(Clone, Debug, PartialEq)]
pub struct Tally {
    counts: Counts,
    counted: Vec<bool>,
}

impl Tally {
    /// No replication of `spec` counted yet.
    pub fn new(spec: &PowerSpec) -> Self {
        Tally {
            counts: zero_counts(spec),
            counted: vec![false; spec.replications],
        }
    }

    /// Adds the counts of the replications `range`; an error names a range outside the
    /// analysis' replications or one already counted, or counts of other designs.
    pub fn add(&mut self, range: Range<usize>, counts: &Counts) -> Result<(), String> {
        let total = self.counted.len();
        let Some(share) = self.counted.get_mut(range.clone()) else {
            return Err(format!(
                "replications {}..{} are not within 0..{total}",
                range.start, range.end
            ));
        };
        if share.iter().any(|&c| c) {
            return Err(format!(
                "replications {}..{} were counted already",
                range.start, range.end
            ));
        }
        if counts.len() != self.counts.len() {
            return Err(format!(
                "counts of {} designs, not {}",
                counts.len(),
                self.counts.len()
            ));
        }
        share.iter_mut().for_each(|c| *c = true);
        add_counts(&mut self.counts, counts);
        Ok(())
    }

    /// Replications counted.
    pub fn done(&self) -> usize {
        self.counted.iter().filter(|&&c| c).count()
    }

    /// The estimate, once every replication is counted (`spec`: the one the tally was made for).
    pub fn estimate(&self, spec: &PowerSpec) -> Option<PowerEstimate> {
        (self.done() == self.counted.len()).then(|| PowerEstimate::from_counts(spec, &self.counts))
    }
}

/// The people of replication `r` of the pilot of `study`: its first `n` simulated
/// participants in the collector's rows, measured. Under a null design each person plays
/// `spec.null` in every mission of the row's order (the same sites and the same person as
/// otherwise), each mission relabelled with the condition it stands for.
pub fn pilot_people(
    study: &PilotStudy,
    spec: &PowerSpec,
    r: usize,
    n: usize,
) -> Result<Vec<PersonValues>, FieldError> {
    let options = spec.pilot_options(r, n);
    study
        .orders(n)
        .into_iter()
        .enumerate()
        .map(|(i, (_, order))| {
            let Some(null) = spec.null else {
                return pilot::play_person(study, &options, i, order).map(person_values);
            };
            let mut played = pilot::play_person(study, &options, i, [null; 3])?;
            for (m, condition) in played.missions.iter_mut().zip(order) {
                m.summary.strategy = condition;
                m.trials.iter_mut().for_each(|t| t.strategy = condition);
            }
            Ok(person_values(played))
        })
        .collect()
}

/// The power of `study`'s tests under `spec` ([`estimate`] of [`pilot_people`]).
#[cfg(not(target_arch = "wasm32"))]
pub fn run(
    study: &PilotStudy,
    spec: &PowerSpec,
    progress: &(dyn Fn(usize) + Sync),
) -> Result<PowerEstimate, PowerError> {
    estimate(spec, |r, n| pilot_people(study, spec, r, n), progress)
}

// ---- the result ----------------------------------------------------------------------------

/// One design's power for one test.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PowerPoint {
    /// The design's participants.
    pub participants: usize,
    /// Replications in which the test rejected.
    pub rejections: usize,
    /// `rejections / replications`.
    pub power: f64,
    /// The Monte Carlo standard error, `sqrt(power (1 - power) / replications)`.
    pub mc_se: f64,
}

/// The smallest design reaching a target power.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TargetN {
    /// The target.
    pub target: f64,
    /// The smallest `N` of the grid whose estimated power is at least the target (`None`: no
    /// design of the grid reaches it).
    pub participants: Option<usize>,
}

/// One test's power over the designs.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TestPower {
    /// Its name ([`test_names`]).
    pub test: String,
    /// Per design, ascending `N`.
    pub power: Vec<PowerPoint>,
    /// Per target.
    pub smallest_n: Vec<TargetN>,
}

/// One measure's tests.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MeasurePower {
    /// The name as `analyze` names it.
    pub measure: &'static str,
    /// The name in words.
    pub label: &'static str,
    /// The omnibus, then the pairs.
    pub tests: Vec<TestPower>,
}

/// The estimated power of every test of every measure.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PowerEstimate {
    /// Replications per design.
    pub replications: usize,
    /// The significance level.
    pub alpha: f64,
    /// The designs' participants.
    pub participants: Vec<usize>,
    /// Per measure, in the report's order.
    pub measures: Vec<MeasurePower>,
}

impl PowerEstimate {
    /// The estimate of the rejection `counts` of all `spec.replications` replications.
    pub fn from_counts(spec: &PowerSpec, counts: &Counts) -> Self {
        let reps = spec.replications as f64;
        let measures = Measure::ALL
            .iter()
            .enumerate()
            .map(|(m, measure)| MeasurePower {
                measure: measure.name(),
                label: measure.label(),
                tests: test_names()
                    .into_iter()
                    .enumerate()
                    .map(|(t, test)| {
                        let power: Vec<PowerPoint> = spec
                            .participants
                            .iter()
                            .zip(counts)
                            .map(|(&participants, c)| {
                                let p = c[m][t] as f64 / reps;
                                PowerPoint {
                                    participants,
                                    rejections: c[m][t],
                                    power: p,
                                    mc_se: (p * (1.0 - p) / reps).sqrt(),
                                }
                            })
                            .collect();
                        let smallest_n = spec
                            .targets
                            .iter()
                            .map(|&target| TargetN {
                                target,
                                participants: power
                                    .iter()
                                    .find(|p| p.power >= target)
                                    .map(|p| p.participants),
                            })
                            .collect();
                        TestPower {
                            test,
                            power,
                            smallest_n,
                        }
                    })
                    .collect(),
            })
            .collect();
        PowerEstimate {
            replications: spec.replications,
            alpha: spec.alpha,
            participants: spec.participants.clone(),
            measures,
        }
    }
}

/// Parses a grid of participant counts: `A:S:B` (from `A` to at most `B` in steps of `S`),
/// `N`, or `N1,N2,...` (ascending).
///
/// ```
/// use trustaware::sim::power::parse_grid;
/// assert_eq!(parse_grid("6:6:30"), Ok(vec![6, 12, 18, 24, 30]));
/// assert_eq!(parse_grid("6:5:20"), Ok(vec![6, 11, 16]));
/// assert_eq!(parse_grid("24"), Ok(vec![24]));
/// assert_eq!(parse_grid("12,24,48"), Ok(vec![12, 24, 48]));
/// assert!(parse_grid("2:1:1").is_err());
/// assert!(parse_grid("6:0:12").is_err());
/// ```
pub fn parse_grid(text: &str) -> Result<Vec<usize>, String> {
    let number = |t: &str| {
        t.trim()
            .parse::<usize>()
            .map_err(|_| format!("`{t}` is not a whole number"))
    };
    let parts: Vec<&str> = text.split(':').collect();
    match parts.as_slice() {
        [a, s, b] => {
            let (a, s, b) = (number(a)?, number(s)?, number(b)?);
            if s == 0 {
                return Err("the step of `A:S:B` must be at least 1".into());
            }
            if b < a {
                return Err(format!("`{text}` ends ({b}) before it starts ({a})"));
            }
            Ok((a..=b).step_by(s).collect())
        }
        [list] => {
            let ns = list.split(',').map(number).collect::<Result<Vec<_>, _>>()?;
            if ns.windows(2).any(|w| w[0] >= w[1]) {
                return Err(format!("`{text}` is not ascending"));
            }
            Ok(ns)
        }
        _ => Err(format!("`{text}` is not `A:S:B`, `N` or `N1,N2,...`")),
    }
}
