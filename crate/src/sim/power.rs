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
//! Hypotheses have a direction ([`crate::hypothesis`]; the paper's by default): a pair that a
//! hypothesis names counts toward its power only when it rejects with the predicted strategy
//! ahead (behind, for "lower"), and a rejection the other way is a **sign error**, counted apart.
//! The omnibus and a pair no hypothesis names count a rejection in any direction. Each pair's
//! simulated **effect** (the mean difference and Cohen's `d_z`, with a 95% Monte Carlo
//! interval) comes from one more pilot of [`PowerSpec::effect_participants`] people (600 by
//! default), replication [`EFFECT_REPLICATION`] of the same seeds.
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
    /// `--effect-participants`: the people of the pilot the pairs' simulated effects come
    /// from; `d_z`'s 95% Monte Carlo interval is then about +-0.09 for a medium effect.
    pub const EFFECT_PARTICIPANTS: usize = 600;
}

/// The replication index of the pilot the pairs' effects come from (its seed is
/// [`replication_seed`] of it, apart from every real replication's, which are below 10^7):
/// `u32::MAX`, the same in the 32-bit browser module as natively.
pub const EFFECT_REPLICATION: usize = u32::MAX as usize;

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
use crate::hypothesis::Hypothesis;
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
    /// The fraction of a mission's learned trust people carry into the next.
    pub trust_memory: f64,
    /// The trust parameters people are drawn from (`None`: the 45 fitted participants).
    pub population: Option<Arc<[TrustParams]>>,
    /// The null design: `Some(s)` plays strategy `s` in all three conditions (`None`: each
    /// condition its own strategy, the study as run).
    pub null: Option<Strategy>,
    /// The hypotheses, each with its direction ([`crate::hypothesis::paper`] by default); a
    /// pair they name counts only in their direction.
    pub hypotheses: Vec<Hypothesis>,
    /// People in the pilot the pairs' simulated effects come from (at least 3;
    /// [`defaults::EFFECT_PARTICIPANTS`]).
    pub effect_participants: usize,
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
        check_range(
            "effect_participants",
            self.effect_participants as f64,
            MIN_PARTICIPANTS as f64,
            100_000.0,
        )?;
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
            trust_memory: self.trust_memory,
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
/// `people`, in [`test_names`] order, as the report decides them, and which way: per test
/// `[rejected with the pair's first strategy ahead, rejected with it behind]` (the omnibus,
/// which has no direction: `[rejected, false]`); none without two complete people.
pub fn rejections(
    people: &[PersonValues],
    measure: usize,
    alpha: f64,
) -> Result<[[bool; 2]; 4], ReportError> {
    let m = Measure::ALL[measure];
    let values: Vec<[Option<f64>; 3]> = people.iter().flatten().map(|p| p[measure]).collect();
    let result = analyze_measure(m.name().into(), m.label().into(), m.decimals(), &values)?;
    let mut out = [[false; 2]; 4];
    out[0][0] = result.reported.is_some_and(|r| r.p < alpha);
    for (o, pair) in out[1..].iter_mut().zip(&result.pairwise) {
        let rejected = pair.p_bonferroni < alpha;
        *o = [
            rejected && pair.mean_difference > 0.0,
            rejected && pair.mean_difference <= 0.0,
        ];
    }
    Ok(out)
}

/// Rejection counts per design (in `participants` order), measure ([`Measure::ALL`] order),
/// test ([`test_names`] order) and way (see [`rejections`]).
pub type Counts = Vec<[[[usize; 2]; 4]; 4]>;

/// No rejections yet, for every design of `spec`.
pub fn zero_counts(spec: &PowerSpec) -> Counts {
    vec![[[[0; 2]; 4]; 4]; spec.participants.len()]
}

/// Adds the counts `b` to `a` (the same designs).
pub fn add_counts(a: &mut Counts, b: &Counts) {
    for (x, y) in a.iter_mut().zip(b) {
        for (xm, ym) in x.iter_mut().zip(y) {
            for (xt, yt) in xm.iter_mut().zip(ym) {
                for (xw, yw) in xt.iter_mut().zip(yt) {
                    *xw += yw;
                }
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
            let mut c = [[[0; 2]; 4]; 4];
            for (measure, row) in c.iter_mut().enumerate() {
                let r = rejections(&people[..n], measure, spec.alpha)
                    .map_err(|error| PowerError::Stats { replication, error })?;
                for (x, r) in row.iter_mut().zip(r) {
                    *x = r.map(usize::from);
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
    // The effects' pilot runs beside the replications, so it adds CPU time, not wall time.
    let (counts, effects) = rayon::join(
        || {
            (0..spec.replications)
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
                )
        },
        || effects_of_sample(&sample, spec.effect_participants),
    );
    Ok(PowerEstimate::from_counts(spec, &counts?, &effects?))
}

/// The pairs' effects from `sample`'s pilot of `people` people (replication
/// [`EFFECT_REPLICATION`]).
fn effects_of_sample<F>(sample: &F, people: usize) -> Result<Effects, PowerError>
where
    F: Fn(usize, usize) -> Result<Vec<PersonValues>, FieldError>,
{
    let people = sample(EFFECT_REPLICATION, people).map_err(|error| PowerError::Pilot {
        replication: EFFECT_REPLICATION,
        error,
    })?;
    Ok(effects(&people))
}

/// The pairs' effects in `study`'s pilot under `spec` (what [`run`] reports; the browser's
/// plan computes it once, apart from the replications).
pub fn pilot_effects(study: &PilotStudy, spec: &PowerSpec) -> Result<Effects, PowerError> {
    effects_of_sample(
        &|r, n| pilot_people(study, spec, r, n),
        spec.effect_participants,
    )
}

/// A pair's simulated effect, `first - second` of the test's name ([`test_names`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Effect {
    /// People with both values.
    pub people: usize,
    /// The mean difference, in the measure's units.
    pub mean_difference: f64,
    /// Cohen's `d_z`, the mean difference over the differences' SD (`None`: no spread, or
    /// fewer than two people).
    pub effect_size: Option<f64>,
    /// The low end of `d_z`'s 95% Monte Carlo interval, `d_z - 1.96 se` with the large-sample
    /// `se = sqrt(1 / n + d_z^2 / (2 n))`.
    pub effect_size_low: Option<f64>,
    /// The high end.
    pub effect_size_high: Option<f64>,
}

impl Effect {
    /// The same effect as `second - first`.
    pub fn reversed(self) -> Effect {
        Effect {
            people: self.people,
            mean_difference: -self.mean_difference,
            effect_size: self.effect_size.map(|d| -d),
            effect_size_low: self.effect_size_high.map(|d| -d),
            effect_size_high: self.effect_size_low.map(|d| -d),
        }
    }
}

/// Per measure ([`Measure::ALL`] order), each pair's effect (the pairs of [`test_names`]).
pub type Effects = [[Effect; 3]; 4];

/// The pairs' effects among `people`.
pub fn effects(people: &[PersonValues]) -> Effects {
    std::array::from_fn(|measure| PAIRS.map(|(a, b)| pair_effect(people, measure, a, b)))
}

/// The effect `a - b` (indices in [`Strategy::ALL`]) on `measure` (index in [`Measure::ALL`])
/// among the people with both values.
pub fn pair_effect(people: &[PersonValues], measure: usize, a: usize, b: usize) -> Effect {
    let d: Vec<f64> = people
        .iter()
        .flatten()
        .filter_map(|p| Some(p[measure][a]? - p[measure][b]?))
        .collect();
    let n = d.len() as f64;
    let mean = d.iter().sum::<f64>() / n.max(1.0);
    let sd = (d.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
    let dz = (d.len() >= 2 && sd > 0.0).then(|| mean / sd);
    let se = dz.map(|dz| (1.0 / n + dz * dz / (2.0 * n)).sqrt());
    Effect {
        people: d.len(),
        mean_difference: mean,
        effect_size: dz,
        effect_size_low: dz.zip(se).map(|(dz, se)| dz - 1.96 * se),
        effect_size_high: dz.zip(se).map(|(dz, se)| dz + 1.96 * se),
    }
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

    /// The estimate, once every replication is counted (`spec`: the one the tally was made
    /// for; `effects`: its [`pilot_effects`]).
    pub fn estimate(&self, spec: &PowerSpec, effects: &Effects) -> Option<PowerEstimate> {
        (self.done() == self.counted.len())
            .then(|| PowerEstimate::from_counts(spec, &self.counts, effects))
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
    /// Replications in which the test rejected in the direction it counts: its hypothesis'
    /// (a pair a hypothesis names), or any (the omnibus, a pair no hypothesis names).
    pub rejections: usize,
    /// `rejections / replications`: the power.
    pub power: f64,
    /// The Monte Carlo standard error, `sqrt(power (1 - power) / replications)`.
    pub mc_se: f64,
    /// The share of replications in which the test rejected against its hypothesis' direction
    /// (a sign error; 0 for a test without a direction).
    pub sign_errors: f64,
    /// The share of replications in which it rejected in either direction.
    pub any_direction: f64,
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
    /// The hypothesis whose direction it counts, as written (`None`: the omnibus, or a pair no
    /// hypothesis names, whose rejections count in either direction).
    pub hypothesis: Option<String>,
    /// Per design, ascending `N`.
    pub power: Vec<PowerPoint>,
    /// Per target.
    pub smallest_n: Vec<TargetN>,
    /// A pair's simulated effect, `first - second` of its name (`None`: the omnibus).
    pub effect: Option<Effect>,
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

/// What the simulation says of one hypothesis.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct HypothesisPower {
    /// The hypothesis, as written.
    pub hypothesis: String,
    /// Its measure.
    pub measure: String,
    /// The test that decides it ([`test_names`]; `None`: a measure the simulated people do not
    /// produce, a questionnaire's).
    pub test: Option<String>,
    /// Its effect, `strategy - versus` (`None` when not simulated).
    pub effect: Option<Effect>,
    /// Whether the simulated effect runs the way the hypothesis predicts (`false` when not
    /// simulated or when there is no difference).
    pub in_direction: bool,
    /// Per target, the smallest `N` of the grid reaching it (empty when not simulated).
    pub smallest_n: Vec<TargetN>,
    /// The answer in words: the smallest N for each target, "not reached by N = ...", "the
    /// simulated effect runs the other way", or "not simulated".
    pub verdict: String,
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
    /// Per hypothesis, in the order declared.
    pub hypotheses: Vec<HypothesisPower>,
    /// Per measure, in the report's order.
    pub measures: Vec<MeasurePower>,
}

/// The pair (`a`, `b`: indices in [`Strategy::ALL`]) of test `t` (1-3) of [`test_names`].
const PAIRS: [(usize, usize); 3] = [(0, 1), (0, 2), (1, 2)];

/// The test (1-3, in [`test_names`] order) deciding `h` and whether `h` predicts that pair's
/// first strategy ahead (the design check counts a hypothesis' pair by it too).
pub fn test_of(h: &Hypothesis) -> Option<(usize, bool)> {
    let (a, b) = (strategy_index(h.strategy), strategy_index(h.versus));
    PAIRS
        .iter()
        .position(|&p| p == (a, b) || p == (b, a))
        .map(|t| {
            let first_is_strategy = PAIRS[t].0 == a;
            (
                t + 1,
                first_is_strategy == (h.direction == crate::hypothesis::Direction::Higher),
            )
        })
}

fn strategy_index(s: Strategy) -> usize {
    Strategy::ALL.iter().position(|&x| x == s).unwrap_or(0)
}

/// `x` with `decimals` decimals, no sign for zero.
fn fixed(x: f64, decimals: usize) -> String {
    let s = format!("{x:.decimals$}");
    if s.trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        s.trim_start_matches('-').to_string()
    } else {
        s
    }
}

/// `d_z = 0.61 (95% MC interval 0.53 to 0.69)`, or the mean difference without a `d_z`.
pub fn effect_words(e: &Effect) -> String {
    match (e.effect_size, e.effect_size_low, e.effect_size_high) {
        (Some(d), Some(lo), Some(hi)) => format!(
            "d_z = {} (95% MC interval {} to {})",
            fixed(d, 2),
            fixed(lo, 2),
            fixed(hi, 2)
        ),
        _ => format!("mean difference {}", fixed(e.mean_difference, 3)),
    }
}

impl PowerEstimate {
    /// The estimate of the rejection `counts` of all `spec.replications` replications, with
    /// the pairs' simulated `effects`.
    pub fn from_counts(spec: &PowerSpec, counts: &Counts, effects: &Effects) -> Self {
        let reps = spec.replications as f64;
        let largest = spec.participants[spec.participants.len() - 1];
        let smallest_n = |power: &[PowerPoint]| -> Vec<TargetN> {
            spec.targets
                .iter()
                .map(|&target| TargetN {
                    target,
                    participants: power
                        .iter()
                        .find(|p| p.power >= target)
                        .map(|p| p.participants),
                })
                .collect()
        };
        let measures: Vec<MeasurePower> = Measure::ALL
            .iter()
            .enumerate()
            .map(|(m, measure)| MeasurePower {
                measure: measure.name(),
                label: measure.label(),
                tests: test_names()
                    .into_iter()
                    .enumerate()
                    .map(|(t, test)| {
                        // The hypothesis on this pair, and whether it predicts the first ahead.
                        let declared = spec.hypotheses.iter().find_map(|h| {
                            let (ht, first_ahead) = test_of(h)?;
                            (h.measure == measure.name() && ht == t).then_some((h, first_ahead))
                        });
                        let power: Vec<PowerPoint> = spec
                            .participants
                            .iter()
                            .zip(counts)
                            .map(|(&participants, c)| {
                                let [ahead, behind] = c[m][t];
                                let (hits, wrong) = match declared {
                                    Some((_, true)) => (ahead, behind),
                                    Some((_, false)) => (behind, ahead),
                                    None => (ahead + behind, 0),
                                };
                                let p = hits as f64 / reps;
                                PowerPoint {
                                    participants,
                                    rejections: hits,
                                    power: p,
                                    mc_se: (p * (1.0 - p) / reps).sqrt(),
                                    sign_errors: wrong as f64 / reps,
                                    any_direction: (ahead + behind) as f64 / reps,
                                }
                            })
                            .collect();
                        TestPower {
                            test,
                            hypothesis: declared.map(|(h, _)| h.to_string()),
                            smallest_n: smallest_n(&power),
                            power,
                            effect: (t > 0).then(|| effects[m][t - 1]),
                        }
                    })
                    .collect(),
            })
            .collect();
        let hypotheses = spec
            .hypotheses
            .iter()
            .map(|h| {
                let found = Measure::ALL
                    .iter()
                    .position(|m| m.name() == h.measure)
                    .zip(test_of(h));
                let Some((m, (t, _))) = found else {
                    return HypothesisPower {
                        hypothesis: h.to_string(),
                        measure: h.measure.clone(),
                        test: None,
                        effect: None,
                        in_direction: false,
                        smallest_n: Vec::new(),
                        verdict: "not simulated: the simulated people answer no questionnaire"
                            .into(),
                    };
                };
                let test = &measures[m].tests[t];
                // The effect as `strategy - versus`.
                let pair = effects[m][t - 1];
                let strategy_first = PAIRS[t - 1].0 == strategy_index(h.strategy);
                let effect = if strategy_first {
                    pair
                } else {
                    pair.reversed()
                };
                let in_direction = h.predicts(effect.mean_difference);
                let verdict = if effect.mean_difference == 0.0 {
                    format!(
                        "no simulated difference ({} people): no N shows it",
                        effect.people
                    )
                } else if !in_direction {
                    let at = &test.power[test.power.len() - 1];
                    format!(
                        "the simulated effect runs the other way ({}): at N = {largest} {:.0}% \
                         of studies find it significantly the other way",
                        effect_words(&effect),
                        100.0 * at.sign_errors
                    )
                } else {
                    let reached: Vec<String> = test
                        .smallest_n
                        .iter()
                        .map(|s| match s.participants {
                            Some(n) => format!("{:.0}% power at N = {n}", 100.0 * s.target),
                            None => {
                                format!(
                                    "{:.0}% power not reached by N = {largest}",
                                    100.0 * s.target
                                )
                            }
                        })
                        .collect();
                    format!("{}; {}", reached.join(", "), effect_words(&effect))
                };
                HypothesisPower {
                    hypothesis: h.to_string(),
                    measure: h.measure.clone(),
                    test: Some(test.test.clone()),
                    effect: Some(effect),
                    in_direction,
                    smallest_n: test.smallest_n.clone(),
                    verdict,
                }
            })
            .collect();
        PowerEstimate {
            replications: spec.replications,
            alpha: spec.alpha,
            participants: spec.participants.clone(),
            hypotheses,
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
