//! The design check: before any money is spent, can this study show what it tests?
//! (`trustaware check`, docs/planning.md, "The design check").
//!
//! A study is simulated as [`super::pilot`] plays it and measured as [`super::power`] measures
//! it, and the check reports, in numbers a researcher can read:
//!
//! - the **scale**: the break-even health weights of the score, the agent and the simulated
//!   person ([`crate::study::CostScale`]), and how often the drone's reading falls on the wrong
//!   side of 0.5 ([`crate::threat::SensorParams::wrong_side_rate`]);
//! - per condition, how often the agent recommends the RARV at threat and at clear sites, and
//!   how often its recommendation is wrong after the fact for people of each weight band (judged
//!   as the simulated person judges it: the observed outcome, the person's true weight, the
//!   study's decision costs);
//! - per declared hypothesis (the study config's `hypotheses`, else the paper's:
//!   [`crate::hypothesis`]), its simulated effect in the pilot and whether it runs the
//!   hypothesis' way, and the **directional power**: the share of simulated studies of N people
//!   in which the hypothesis' Bonferroni pair rejects its way (as `trustaware power` counts it),
//!   the share rejecting the other way (a sign error), and the smallest N of the grid reaching
//!   the target power; a hypothesis on a questionnaire measure is "not simulated";
//! - per measure, the paper's joint claim: both of the adaptive learner's pairs rejecting with
//!   it ahead at once (the design table of docs/planning.md);
//! - a warning for each problem found: the study's own ([`crate::study::StudyMissions::warnings`]),
//!   a drone practically never wrong, three agents recommending alike, a hypothesis that runs
//!   the other way or whose target power the planned N does not reach.
//!
//! The browser's plan view runs the same check in shares ([`replications`] in its workers,
//! merged with [`add_counts`], then [`pilot_summary`] and [`assemble`]); [`check`] does all of
//! it at once, and both give the same [`DesignCheck`] for a seed.
//!
//! Everything is seeded; the replications are those of `trustaware power` (common random
//! numbers: replication `r` is the pilot of seed [`super::power::replication_seed`]), so the
//! same seed gives the same check whatever the number of threads.

use std::ops::Range;

#[cfg(not(target_arch = "wasm32"))]
use rayon::prelude::*;
use serde::Serialize;

use super::pilot::{self, PilotOptions, PilotStudy, WeightDistribution};
use super::power::{self, Effect, PersonValues, PowerSpec};
use crate::error::{FieldError, check_range};
use crate::hypothesis::{self, Hypothesis};
use crate::report::Measure;
use crate::reward::{PerformanceRule, performance};
use crate::strategy::Strategy;
use crate::study::{CostScale, StudyWarning};

/// What a check simulates.
#[derive(Clone, Debug, PartialEq)]
pub struct CheckSpec {
    /// The planned number of participants (at least 3).
    pub planned: usize,
    /// The participant counts the smallest N for the target is looked for in, ascending (the
    /// planned N is added if it is not there).
    pub grid: Vec<usize>,
    /// Simulated studies per N.
    pub replications: usize,
    /// The tests' significance level.
    pub alpha: f64,
    /// The target power.
    pub target: f64,
    /// The master seed.
    pub seed: u64,
    /// The simulated people's true health weights.
    pub health_weight: WeightDistribution,
    /// Half-width of the noise on their reported preference.
    pub preference_noise: f64,
    /// The fraction of a mission's learned trust they carry into the next.
    pub trust_memory: f64,
    /// People in the one large pilot the rates and means come from.
    pub pilot_participants: usize,
    /// The hypotheses to check (`None`: the study config's `hypotheses`, else the paper's,
    /// [`hypothesis::paper`]).
    pub hypotheses: Option<Vec<Hypothesis>>,
}

/// The defaults of `trustaware check` (its flags start from these): the paper's N = 24, a grid
/// of 6 to 96 in steps of 6, 150 simulated studies per N (a power's Monte Carlo standard error
/// at most 0.041), alpha 0.05, target 0.8, seed 1, 240 people for the rates and means.
pub mod defaults {
    /// `--participants`.
    pub const PARTICIPANTS: usize = 24;
    /// `--grid`.
    pub const GRID: &str = "6:6:96";
    /// `--replications`.
    pub const REPLICATIONS: usize = 150;
    /// `--alpha`.
    pub const ALPHA: f64 = 0.05;
    /// `--target`.
    pub const TARGET: f64 = 0.8;
    /// `--seed`.
    pub const SEED: u64 = 1;
    /// `--pilot-participants`.
    pub const PILOT_PARTICIPANTS: usize = 240;
}

impl CheckSpec {
    /// Checks the numbers; the error names the option.
    pub fn validate(&self) -> Result<(), FieldError> {
        check_range("participants", self.planned as f64, 3.0, 10_000.0)?;
        if self.grid.is_empty() || self.grid.windows(2).any(|w| w[0] >= w[1]) {
            return Err(FieldError::new(
                "grid",
                "must be ascending participant counts",
            ));
        }
        if let Some(n) = self.grid.iter().find(|&&n| n < power::MIN_PARTICIPANTS) {
            return Err(FieldError::new("grid", format!("{n} is below 3")));
        }
        check_range("grid", self.grid[self.grid.len() - 1] as f64, 3.0, 10_000.0)?;
        check_range("replications", self.replications as f64, 1.0, 1e6)?;
        check_range("alpha", self.alpha, 1e-9, 1.0 - 1e-9)?;
        check_range("target", self.target, 1e-9, 1.0)?;
        check_range(
            "pilot_participants",
            self.pilot_participants as f64,
            3.0,
            1e5,
        )?;
        if self.hypotheses.as_ref().is_some_and(Vec::is_empty) {
            return Err(FieldError::new(
                "hypotheses",
                "needs at least one hypothesis",
            ));
        }
        check_range("preference_noise", self.preference_noise, 0.0, 1.0)?;
        check_range("trust_memory", self.trust_memory, 0.0, 1.0)
    }

    /// The participant counts simulated: the grid with the planned N.
    pub fn designs(&self) -> Vec<usize> {
        let mut d = self.grid.clone();
        if !d.contains(&self.planned) {
            d.push(self.planned);
            d.sort_unstable();
        }
        d
    }

    /// The replications' settings, as `trustaware power` plays them (the hypotheses do not
    /// change what is played).
    fn power_spec(&self) -> PowerSpec {
        PowerSpec {
            participants: self.designs(),
            replications: self.replications,
            alpha: self.alpha,
            targets: vec![self.target],
            seed: self.seed,
            health_weight: self.health_weight,
            preference_noise: self.preference_noise,
            trust_memory: self.trust_memory,
            population: None,
            null: None,
            hypotheses: hypothesis::paper(),
            effect_participants: power::defaults::EFFECT_PARTICIPANTS,
        }
    }
}

/// The check warns when more than this share of its simulated people judge fewer than
/// [`crate::participant_fit::MIN_OUTCOMES`] recommendations a failure ([`PilotSummary`]): a
/// quarter of a study's people unfittable would bias a fitted population.
pub const FEW_FAILURES_WARNING: f64 = 0.25;

/// The weight bands "wrong after the fact" is counted in: `[0, 0.2)`, ..., `[0.8, 1]`.
pub const WEIGHT_BANDS: [(f64, f64); 5] =
    [(0.0, 0.2), (0.2, 0.4), (0.4, 0.6), (0.6, 0.8), (0.8, 1.0)];

/// One condition's recommendations in the pilot.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ConditionRates {
    /// The strategy.
    pub strategy: Strategy,
    /// Share of threat sites where it recommended the RARV.
    pub use_at_threats: f64,
    /// Share of clear sites where it recommended the RARV.
    pub use_at_clear: f64,
    /// Per [`WEIGHT_BANDS`] band, the share of its recommendations the person of that band
    /// judged wrong after the fact (`None`: nobody in the band).
    pub wrong_after_the_fact: Vec<Option<f64>>,
}

/// The paper's joint claim on one measure: the adaptive learner ahead of both fixed agents at
/// once (the design table of docs/planning.md is made of these).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MeasureCheck {
    /// The measure ([`Measure::name`]).
    pub measure: &'static str,
    /// Its simulated means, non-learner / non-adaptive / adaptive (the pilot's people).
    pub means: [Option<f64>; 3],
    /// Whether the simulated adaptive mean is above both others.
    pub in_direction: bool,
    /// Directional power at each N of the grid (with the planned N): both pairs reject with
    /// the adaptive learner ahead.
    pub power: Vec<(usize, f64)>,
    /// The share of studies at each N where a pair rejects with the adaptive learner behind.
    pub sign_errors: Vec<(usize, f64)>,
    /// The power at the planned N.
    pub power_at_planned: f64,
    /// The smallest N of the grid reaching the target (`None`: not reached).
    pub n_for_target: Option<usize>,
}

/// One declared hypothesis, as the check finds it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct HypothesisCheck {
    /// The hypothesis, as written (`average_trust: adaptive > non-learner`).
    pub hypothesis: String,
    /// Its measure.
    pub measure: String,
    /// Whether the simulated people produce its measure (a questionnaire's they do not).
    pub simulated: bool,
    /// Its simulated effect in the pilot, `strategy - versus`, paired (`None`: not simulated).
    pub effect: Option<Effect>,
    /// Whether the simulated effect runs the way the hypothesis predicts.
    pub in_direction: bool,
    /// Directional power at each N (the hypothesis' pair rejects its way); empty when not
    /// simulated.
    pub power: Vec<(usize, f64)>,
    /// The share of studies at each N where its pair rejects the other way (a sign error).
    pub sign_errors: Vec<(usize, f64)>,
    /// The power at the planned N (`None`: not simulated).
    pub power_at_planned: Option<f64>,
    /// The sign errors at the planned N.
    pub sign_errors_at_planned: Option<f64>,
    /// The smallest N of the grid reaching the target (`None`: not reached, or not simulated).
    pub n_for_target: Option<usize>,
    /// What the check says of it, in plain words.
    pub verdict: String,
}

/// Where a check's hypotheses come from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum HypothesesSource {
    /// [`CheckSpec::hypotheses`].
    Given,
    /// The study config's `hypotheses`.
    Config,
    /// The paper's: the config declares none.
    Paper,
}

/// What the check found.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DesignCheck {
    /// The break-even weights of the score and of the decisions.
    pub scale: CostScale,
    /// How often a reading falls on the wrong side of 0.5.
    pub drone_wrong_side_rate: f64,
    /// The drone's concentration.
    pub drone_concentration: f64,
    /// The robot's own health weight.
    pub robot_health_weight: f64,
    /// Per condition, in [`Strategy::ALL`] order.
    pub conditions: Vec<ConditionRates>,
    /// The share of the pilot's people who judge fewer than
    /// [`crate::participant_fit::MIN_OUTCOMES`] recommendations a failure
    /// ([`PilotSummary::few_failures`]).
    pub few_failures: f64,
    /// The declared hypotheses, in their order.
    pub hypotheses: Vec<HypothesisCheck>,
    /// Where they come from.
    pub hypotheses_source: HypothesesSource,
    /// The paper's joint claim per measure, in [`Measure::ALL`] order.
    pub measures: Vec<MeasureCheck>,
    /// The planned N.
    pub planned: usize,
    /// The grid's largest N.
    pub largest: usize,
    /// The target power.
    pub target: f64,
    /// The health weights' distribution.
    pub health_weight: String,
    /// The fraction of a mission's trust the simulated people carry into the next.
    pub trust_memory: f64,
    /// Simulated studies per N.
    pub replications: usize,
    /// Each problem found, in plain words.
    pub warnings: Vec<StudyWarning>,
}

fn strategy_index(s: Strategy) -> usize {
    Strategy::ALL.iter().position(|&x| x == s).unwrap_or(0)
}

/// What the check's one large pilot gives: each condition's recommendations and each person's
/// measures.
#[derive(Clone, Debug, PartialEq)]
pub struct PilotSummary {
    /// Per condition, in [`Strategy::ALL`] order.
    pub conditions: Vec<ConditionRates>,
    /// Each person's measures ([`power::person_values`]).
    pub people: Vec<PersonValues>,
    /// The share of people who judged fewer than [`crate::participant_fit::MIN_OUTCOMES`]
    /// recommendations a failure over their three missions: `trustaware fit` cannot estimate
    /// their failure gain `wf` (none) or flags it (`few_outcomes`).
    pub few_failures: f64,
}

/// The one large pilot of `spec.pilot_participants` people (seed `spec.seed`): the
/// recommendation rates and each person's measures.
pub fn pilot_summary(study: &PilotStudy, spec: &CheckSpec) -> Result<PilotSummary, FieldError> {
    let costs = study.missions.decision_costs();
    let options = PilotOptions {
        participants: spec.pilot_participants,
        seed: spec.seed,
        health_weight: spec.health_weight,
        preference_noise: spec.preference_noise,
        trust_memory: spec.trust_memory,
        population: None,
    };
    let mut threat_use = [[0usize; 2]; 3];
    let mut clear_use = [[0usize; 2]; 3];
    let mut wrong = [[[0usize; 2]; WEIGHT_BANDS.len()]; 3];
    let mut people = Vec::with_capacity(spec.pilot_participants);
    let mut few_failures = 0usize;
    for (i, (_, order)) in study
        .orders(spec.pilot_participants)
        .into_iter()
        .enumerate()
    {
        let played = pilot::play_person(study, &options, i, order)?;
        let w = played.health_weight;
        let band = WEIGHT_BANDS
            .iter()
            .position(|&(lo, hi)| w >= lo && (w < hi || hi >= 1.0))
            .unwrap_or(0);
        let mut failures = 0u32;
        for m in &played.missions {
            let k = strategy_index(m.summary.strategy);
            for t in &m.trials {
                let use_it = usize::from(t.recommendation == crate::reward::Action::Use);
                if t.threat {
                    threat_use[k][0] += use_it;
                    threat_use[k][1] += 1;
                } else {
                    clear_use[k][0] += use_it;
                    clear_use[k][1] += 1;
                }
                let right = performance(
                    PerformanceRule::Observed,
                    t.recommendation,
                    t.threat,
                    t.reading,
                    w,
                    costs,
                );
                wrong[k][band][0] += usize::from(!right);
                wrong[k][band][1] += 1;
                failures += u32::from(!right);
            }
        }
        few_failures += usize::from(failures < crate::participant_fit::MIN_OUTCOMES);
        people.push(power::person_values(played));
    }
    let share = |c: [usize; 2]| {
        if c[1] > 0 {
            c[0] as f64 / c[1] as f64
        } else {
            0.0
        }
    };
    let conditions = Strategy::ALL
        .iter()
        .enumerate()
        .map(|(k, &strategy)| ConditionRates {
            strategy,
            use_at_threats: share(threat_use[k]),
            use_at_clear: share(clear_use[k]),
            wrong_after_the_fact: wrong[k]
                .iter()
                .map(|c| (c[1] > 0).then(|| share(*c)))
                .collect(),
        })
        .collect();
    let few_failures = few_failures as f64 / spec.pilot_participants.max(1) as f64;
    Ok(PilotSummary {
        conditions,
        people,
        few_failures,
    })
}

/// One design's rejection counts: per measure ([`Measure::ALL`]) the replications in which
/// each test of [`power::test_names`] rejected, each way (`[first ahead, first behind]`, as
/// [`power::rejections`]), and last the joint claim's `[both adaptive pairs reject with it
/// ahead, some adaptive pair rejects with it behind]`.
pub type DesignCounts = [[[usize; 2]; 5]; 4];

/// Numbers per design in [`DesignCounts`], flat (the browser's workers send them so).
pub const PER_DESIGN: usize = 40;

/// Counts per design, in [`CheckSpec::designs`] order.
pub type CheckCounts = Vec<DesignCounts>;

/// No rejection yet, for every design of `spec`.
pub fn zero_counts(spec: &CheckSpec) -> CheckCounts {
    vec![[[[0; 2]; 5]; 4]; spec.designs().len()]
}

/// Adds the counts `b` to `a` (the same designs).
pub fn add_counts(a: &mut CheckCounts, b: &CheckCounts) {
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

/// `counts` flat, design by design, measure, test, way.
pub fn flatten(counts: &CheckCounts) -> Vec<usize> {
    counts
        .iter()
        .flatten()
        .flatten()
        .flatten()
        .copied()
        .collect()
}

/// [`flatten`]'s inverse; `None` unless the numbers are whole designs.
pub fn unflatten(flat: &[usize]) -> Option<CheckCounts> {
    if !flat.len().is_multiple_of(PER_DESIGN) {
        return None;
    }
    Some(
        flat.chunks(PER_DESIGN)
            .map(|d| {
                std::array::from_fn(|m| {
                    std::array::from_fn(|t| std::array::from_fn(|w| d[10 * m + 2 * t + w]))
                })
            })
            .collect(),
    )
}

/// The tests of `people` on `measure` at `alpha` as [`DesignCounts`]' row of one replication
/// (a study the statistics refuse rejects nothing).
fn measure_row(people: &[PersonValues], measure: usize, alpha: f64) -> [[usize; 2]; 5] {
    let mut row = [[0; 2]; 5];
    let Ok(r) = power::rejections(people, measure, alpha) else {
        return row;
    };
    for (x, t) in row.iter_mut().zip(r) {
        *x = t.map(usize::from);
    }
    // The adaptive learner is the second of both its pairs (tests 2 and 3): ahead when the
    // pair rejects with its first behind.
    row[4] = [
        usize::from(r[2][1] && r[3][1]),
        usize::from(r[2][0] || r[3][0]),
    ];
    row
}

/// The counts of the replications `range` (replication `r`: the pilot of
/// [`power::replication_seed`]`(seed, r)`, as `trustaware power`'s), summed: a share of the
/// check's work, which [`add_counts`] merges. The spec must be valid.
pub fn replications(
    study: &PilotStudy,
    spec: &CheckSpec,
    range: Range<usize>,
) -> Result<CheckCounts, FieldError> {
    let pspec = spec.power_spec();
    let mut counts = zero_counts(spec);
    for r in range {
        add_counts(&mut counts, &replication(study, spec, &pspec, r)?);
    }
    Ok(counts)
}

fn replication(
    study: &PilotStudy,
    spec: &CheckSpec,
    pspec: &PowerSpec,
    r: usize,
) -> Result<CheckCounts, FieldError> {
    let designs = &pspec.participants;
    let people = power::pilot_people(study, pspec, r, designs[designs.len() - 1])?;
    Ok(designs
        .iter()
        .map(|&n| std::array::from_fn(|m| measure_row(&people[..n], m, spec.alpha)))
        .collect())
}

/// Runs the check of `study` under `spec`: the pilot, the replications (in parallel on rayon's
/// current pool natively), and [`assemble`].
pub fn check(study: &PilotStudy, spec: &CheckSpec) -> Result<DesignCheck, FieldError> {
    spec.validate()?;
    let pilot = pilot_summary(study, spec)?;
    let pspec = spec.power_spec();
    let one = |r: usize| replication(study, spec, &pspec, r);
    #[cfg(not(target_arch = "wasm32"))]
    let counts = (0..spec.replications).into_par_iter().map(one).try_reduce(
        || zero_counts(spec),
        |mut a, b| {
            add_counts(&mut a, &b);
            Ok(a)
        },
    )?;
    #[cfg(target_arch = "wasm32")]
    let counts = (0..spec.replications).try_fold(zero_counts(spec), |mut a, r| {
        add_counts(&mut a, &one(r)?);
        Ok::<_, FieldError>(a)
    })?;
    Ok(assemble(study, spec, &pilot, &counts))
}

/// `x` as a share with two decimals.
fn p2(x: f64) -> String {
    format!("{x:.2}")
}

/// The check from its pilot and the counts of all `spec.replications` replications.
pub fn assemble(
    study: &PilotStudy,
    spec: &CheckSpec,
    pilot: &PilotSummary,
    counts: &CheckCounts,
) -> DesignCheck {
    let missions = &study.missions;
    let designs = spec.designs();
    let largest = spec.grid[spec.grid.len() - 1];
    let r = spec.replications as f64;
    let people = &pilot.people;
    // Per design, the share of replications counted at `pick`.
    let rate = |pick: &dyn Fn(&DesignCounts) -> usize| -> Vec<(usize, f64)> {
        designs
            .iter()
            .zip(counts)
            .map(|(&n, c)| (n, pick(c) as f64 / r))
            .collect()
    };
    let at = |curve: &[(usize, f64)], n: usize| curve.iter().find(|(x, _)| *x == n).map(|p| p.1);
    let reached = |curve: &[(usize, f64)]| {
        curve
            .iter()
            .find(|(n, p)| spec.grid.contains(n) && *p >= spec.target)
            .map(|(n, _)| *n)
    };

    let measures = Measure::ALL
        .iter()
        .enumerate()
        .map(|(m, measure)| {
            let mut sums = [(0.0, 0usize); 3];
            for p in people.iter().flatten() {
                for (k, v) in p[m].iter().enumerate() {
                    if let Some(v) = v {
                        sums[k].0 += v;
                        sums[k].1 += 1;
                    }
                }
            }
            let means = sums.map(|(s, n)| (n > 0).then(|| s / n as f64));
            let power = rate(&|c| c[m][4][0]);
            MeasureCheck {
                measure: measure.name(),
                means,
                in_direction: matches!(means, [Some(a), Some(b), Some(c)] if c > a && c > b),
                power_at_planned: at(&power, spec.planned).unwrap_or(0.0),
                n_for_target: reached(&power),
                sign_errors: rate(&|c| c[m][4][1]),
                power,
            }
        })
        .collect::<Vec<_>>();

    let (declared, source) = match (&spec.hypotheses, &study.hypotheses) {
        (Some(h), _) => (h.clone(), HypothesesSource::Given),
        (None, Some(h)) => (h.clone(), HypothesesSource::Config),
        (None, None) => (hypothesis::paper(), HypothesesSource::Paper),
    };
    let hypotheses = declared
        .iter()
        .map(|h| {
            let found = Measure::ALL
                .iter()
                .position(|m| m.name() == h.measure)
                .zip(power::test_of(h));
            let Some((m, (t, first_ahead))) = found else {
                return HypothesisCheck {
                    hypothesis: h.to_string(),
                    measure: h.measure.clone(),
                    simulated: false,
                    effect: None,
                    in_direction: false,
                    power: Vec::new(),
                    sign_errors: Vec::new(),
                    power_at_planned: None,
                    sign_errors_at_planned: None,
                    n_for_target: None,
                    verdict: "not simulated: the simulated people answer no questionnaire".into(),
                };
            };
            let effect = power::pair_effect(
                people,
                m,
                strategy_index(h.strategy),
                strategy_index(h.versus),
            );
            let (hit, miss) = if first_ahead { (0, 1) } else { (1, 0) };
            let power = rate(&|c| c[m][t][hit]);
            let sign_errors = rate(&|c| c[m][t][miss]);
            let power_at_planned = at(&power, spec.planned).unwrap_or(0.0);
            let sign_at_planned = at(&sign_errors, spec.planned).unwrap_or(0.0);
            let n_for_target = reached(&power);
            let in_direction = h.predicts(effect.mean_difference);
            let verdict = if effect.mean_difference == 0.0 {
                format!(
                    "no simulated difference ({} people): no N shows it",
                    effect.people
                )
            } else if !in_direction {
                format!(
                    "the simulated effect runs the other way ({}); at N = {} {:.0}% of studies \
                     find it significantly the other way",
                    power::effect_words(&effect),
                    spec.planned,
                    100.0 * sign_at_planned
                )
            } else {
                let reach = match n_for_target {
                    Some(n) if power_at_planned >= spec.target => {
                        format!("{} reached at N = {n}", spec.target)
                    }
                    Some(n) => format!("below {}: N = {n} reaches it", spec.target),
                    None => format!("{} not reached by N = {largest}", spec.target),
                };
                format!(
                    "power {} at N = {} ({reach}); sign errors {}; {}",
                    p2(power_at_planned),
                    spec.planned,
                    p2(sign_at_planned),
                    power::effect_words(&effect)
                )
            };
            HypothesisCheck {
                hypothesis: h.to_string(),
                measure: h.measure.clone(),
                simulated: true,
                effect: Some(effect),
                in_direction,
                power,
                sign_errors,
                power_at_planned: Some(power_at_planned),
                sign_errors_at_planned: Some(sign_at_planned),
                n_for_target,
                verdict,
            }
        })
        .collect::<Vec<_>>();

    let conditions = pilot.conditions.clone();
    let mut warnings = missions.warnings();
    // The study's own warnings include the drone's (a reading practically never on the
    // wrong side of 0.5).
    let wrong_side = missions.sensor().wrong_side_rate();
    // Conditions a participant could not tell apart: every pair recommends the RARV at rates
    // within 5 points of each other, at threat sites and at clear ones.
    let alike = |a: &ConditionRates, b: &ConditionRates| {
        (a.use_at_threats - b.use_at_threats).abs() < 0.05
            && (a.use_at_clear - b.use_at_clear).abs() < 0.05
    };
    if conditions
        .iter()
        .all(|a| conditions.iter().all(|b| alike(a, b)))
    {
        warnings.push(StudyWarning {
            field: "agent.robot_health_weight".into(),
            message: format!(
                "the three agents recommend alike (the RARV at {} of threat sites and {} of \
                 clear ones): the conditions cannot be told apart",
                conditions
                    .iter()
                    .map(|c| format!("{:.0}%", 100.0 * c.use_at_threats))
                    .collect::<Vec<_>>()
                    .join(" / "),
                conditions
                    .iter()
                    .map(|c| format!("{:.0}%", 100.0 * c.use_at_clear))
                    .collect::<Vec<_>>()
                    .join(" / ")
            ),
        });
    }
    // People whose trust parameters a fit of this study's data cannot estimate: a population
    // fitted from it (`trustaware fit`, then `--participants-file`) stands for the others only.
    if pilot.few_failures > FEW_FAILURES_WARNING {
        warnings.push(StudyWarning {
            field: "mission".into(),
            message: format!(
                "{:.0}% of the simulated people judge fewer than {} recommendations a failure \
                 over their three missions, so `trustaware fit` cannot estimate (or flags) their \
                 failure gain wf: a population fitted from this study's data stands only for the \
                 others (more threats, a drone that is wrong more often or a robot weight further \
                 from the people's give more failures)",
                100.0 * pilot.few_failures,
                crate::participant_fit::MIN_OUTCOMES
            ),
        });
    }
    for (i, h) in hypotheses.iter().enumerate().filter(|(_, h)| h.simulated) {
        let field = match source {
            HypothesesSource::Paper => "hypotheses".to_string(),
            _ => format!("hypotheses[{i}]"),
        };
        let effect = h
            .effect
            .as_ref()
            .map_or_else(String::new, power::effect_words);
        let planned = h.power_at_planned.unwrap_or(0.0);
        let (field, message) = if !h.in_direction {
            (
                field,
                format!(
                    "`{}`: the simulated effect runs the other way ({effect}): in this design \
                     the hypothesis would not be supported, and {:.0}% of studies of N = {} \
                     find it significantly the other way",
                    h.hypothesis,
                    100.0 * h.sign_errors_at_planned.unwrap_or(0.0),
                    spec.planned
                ),
            )
        } else {
            if planned >= spec.target {
                continue;
            }
            match h.n_for_target {
                Some(n) => (
                    "participants".to_string(),
                    format!(
                        "`{}`: power {} at the planned N = {}, below the target {}: N = {n} \
                         reaches it; {effect}",
                        h.hypothesis,
                        p2(planned),
                        spec.planned,
                        spec.target
                    ),
                ),
                None => (
                    "participants".to_string(),
                    format!(
                        "`{}`: power {} not reached by N = {largest}, {} at the planned \
                         N = {}; {effect}",
                        h.hypothesis,
                        spec.target,
                        p2(planned),
                        spec.planned
                    ),
                ),
            }
        };
        warnings.push(StudyWarning { field, message });
    }
    DesignCheck {
        scale: missions.scale(),
        drone_wrong_side_rate: wrong_side,
        drone_concentration: missions.mission.drone_concentration,
        robot_health_weight: missions.agent.robot_health_weight,
        conditions,
        few_failures: pilot.few_failures,
        hypotheses,
        hypotheses_source: source,
        measures,
        planned: spec.planned,
        largest,
        target: spec.target,
        health_weight: spec.health_weight.text(),
        trust_memory: spec.trust_memory,
        replications: spec.replications,
        warnings,
    }
}

fn pct(x: f64) -> String {
    format!("{:.0}%", 100.0 * x)
}

impl DesignCheck {
    /// The check in plain words, as `trustaware check` prints it and the plan view shows it
    /// (`name`: the study's file or name), one line per element.
    pub fn text_lines(&self, name: &str) -> Vec<String> {
        let mut out = vec![
            format!(
                "Design check of {name} (health weights {}, trust memory between missions {}):",
                self.health_weight, self.trust_memory
            ),
            String::new(),
        ];
        out.push(format!(
            "Break-even health weight: score {:.3}, agent and simulated person {:.3}{}.",
            self.scale.score,
            self.scale.decisions,
            if self.scale.disagrees() {
                " (they differ)"
            } else {
                ""
            }
        ));
        out.push(format!(
            "Drone (concentration {}): a reading falls on the wrong side of 0.5 at {:.2e} of sites.",
            self.drone_concentration, self.drone_wrong_side_rate
        ));
        out.push(format!(
            "Robot's own health weight: {}.",
            self.robot_health_weight
        ));
        out.push(String::new());
        out.push(format!(
            "Recommendations (RARV at threat / clear sites; wrong after the fact by true weight {}):",
            WEIGHT_BANDS
                .iter()
                .map(|(lo, hi)| format!("{lo}-{hi}"))
                .collect::<Vec<_>>()
                .join(", ")
        ));
        for r in &self.conditions {
            out.push(format!(
                "  {:<22} {} / {}; wrong {}",
                r.strategy.label(),
                pct(r.use_at_threats),
                pct(r.use_at_clear),
                r.wrong_after_the_fact
                    .iter()
                    .map(|w| w.map_or("-".into(), pct))
                    .collect::<Vec<_>>()
                    .join(", ")
            ));
        }
        out.push(format!(
            "People who judge fewer than {} recommendations a failure (their wf not fitted or \
             flagged by `trustaware fit`): {}.",
            crate::participant_fit::MIN_OUTCOMES,
            pct(self.few_failures)
        ));
        out.push(String::new());
        out.push(format!(
            "Hypotheses ({}; a pair counts only when it rejects in the hypothesis' direction; {} \
             simulated studies per N; the effect from the pilot's people):",
            match self.hypotheses_source {
                HypothesesSource::Given => "as given",
                HypothesesSource::Config => "the study config's",
                HypothesesSource::Paper => "the paper's: the study config declares none",
            },
            self.replications
        ));
        let width = self
            .hypotheses
            .iter()
            .map(|h| h.hypothesis.len())
            .max()
            .unwrap_or(0);
        for h in &self.hypotheses {
            out.push(format!("  {:<width$}  {}", h.hypothesis, h.verdict));
        }
        out.push(String::new());
        out.push(format!(
            "The adaptive learner ahead of both fixed agents at once (both pairs reject; power at \
             N = {}, N for {}):",
            self.planned, self.target
        ));
        for h in &self.measures {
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
                    || format!("not reached by N = {}", self.largest),
                    |n| format!("N = {n}"),
                )
            };
            out.push(format!(
                "  {:<14} means {means}; power {:.2}; {reach}",
                h.measure, h.power_at_planned
            ));
        }
        out.push(String::new());
        if self.warnings.is_empty() {
            out.push("No problem found.".into());
        } else {
            out.push(format!("{} problem(s):", self.warnings.len()));
            for w in &self.warnings {
                out.push(format!("  {}: {}", w.field, w.message));
            }
        }
        out
    }

    /// [`DesignCheck::text_lines`], each ended by a newline.
    pub fn text(&self, name: &str) -> String {
        self.text_lines(name)
            .into_iter()
            .map(|l| l + "\n")
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The default study with a long clock (every site played) and a small check.
    fn study(robot: f64) -> PilotStudy {
        let text = include_str!("../../../web/studies/default.json");
        let mut v: serde_json::Value = serde_json::from_str(text).unwrap();
        v["mission"]["time_limit_s"] = serde_json::json!(10_000);
        v["agent"]["robot_health_weight"] = serde_json::json!(robot);
        PilotStudy::parse(&v.to_string()).unwrap()
    }

    fn spec(w: WeightDistribution) -> CheckSpec {
        CheckSpec {
            planned: 6,
            grid: vec![6],
            replications: 4,
            alpha: 0.05,
            target: 0.8,
            seed: 3,
            health_weight: w,
            preference_noise: 0.05,
            trust_memory: 0.0,
            pilot_participants: 6,
            hypotheses: None,
        }
    }

    /// Hand-derived: with everyone of one weight and every site played (23 threats, 17 clear),
    /// a recommendation is wrong after the fact at a threat without the RARV and at a clear site
    /// with it for a health-minded person (above the break-even, 0.13 with the long clock), and
    /// wherever it uses the RARV for a risk-taker (0.1, below it); so each condition's wrong share is that of its own rates.
    #[test]
    fn wrong_after_the_fact_follows_from_the_rates() {
        for (w, band, minded) in [(0.9, 4, true), (0.1, 0, false)] {
            let c = check(&study(0.5), &spec(WeightDistribution::Fixed { value: w })).unwrap();
            for r in &c.conditions {
                let expected = if minded {
                    (23.0 * (1.0 - r.use_at_threats) + 17.0 * r.use_at_clear) / 40.0
                } else {
                    (23.0 * r.use_at_threats + 17.0 * r.use_at_clear) / 40.0
                };
                let got = r.wrong_after_the_fact[band].unwrap();
                assert!(
                    (got - expected).abs() < 1e-12,
                    "w = {w}, {:?}: {got} vs {expected}",
                    r.strategy
                );
                let others = r
                    .wrong_after_the_fact
                    .iter()
                    .enumerate()
                    .filter(|(i, _)| *i != band);
                assert!(
                    others.clone().all(|(_, x)| x.is_none()),
                    "nobody in another band"
                );
            }
        }
    }

    /// Directional counting: a study where the adaptive learner is far ahead rejects in its
    /// direction on both its pairs (the joint claim holds); the same values mirrored reject the
    /// other way, a sign error.
    #[test]
    fn a_pair_counts_only_in_its_direction() {
        let people: Vec<PersonValues> = (0..12)
            .map(|i| {
                let x = f64::from(i) * 0.01;
                let v = [Some(0.3 + x), Some(0.32 + 1.3 * x), Some(0.8 + 0.7 * x)];
                Some([v; 4])
            })
            .collect();
        let row = measure_row(&people, 0, 0.05);
        // non-learner vs adaptive and non-adaptive vs adaptive: rejected, first behind.
        assert_eq!((row[2], row[3], row[4]), ([0, 1], [0, 1], [1, 0]));
        let mirrored: Vec<PersonValues> = people
            .iter()
            .map(|p| p.map(|m| m.map(|v| [v[2], v[1], v[0]])))
            .collect();
        let row = measure_row(&mirrored, 0, 0.05);
        assert_eq!(row[4], [0, 1]);
        // Flat and back.
        let counts = vec![[row; 4], [[[7, 8]; 5]; 4]];
        assert_eq!(unflatten(&flatten(&counts)), Some(counts));
        assert_eq!(unflatten(&[0; PER_DESIGN + 1]), None);
    }

    /// The check made in shares (the browser's way) is the check made at once.
    #[test]
    fn shares_make_the_same_check() {
        let s = spec(WeightDistribution::Uniform);
        let st = study(0.5);
        let whole = check(&st, &s).unwrap();
        let mut counts = replications(&st, &s, 3..4).unwrap();
        add_counts(&mut counts, &replications(&st, &s, 0..3).unwrap());
        let parts = assemble(&st, &s, &pilot_summary(&st, &s).unwrap(), &counts);
        assert_eq!(parts, whole);
    }

    /// The same seed gives the same check; bad settings are refused by name.
    #[test]
    fn a_check_is_its_seed_and_refuses_bad_settings() {
        let s = spec(WeightDistribution::Uniform);
        let a = check(&study(0.5), &s).unwrap();
        assert_eq!(a, check(&study(0.5), &s).unwrap());
        // 2 of 100 health against 30 of the test's 10,000 s: 2 and 0.3 points.
        assert!((a.scale.score - 0.3 / 2.3).abs() < 1e-12);
        assert!((a.scale.decisions - a.scale.score).abs() < 1e-12);
        assert_eq!(a.measures.len(), 4);
        for h in &a.measures {
            assert!((0.0..=1.0).contains(&h.power_at_planned));
        }
        // No hypotheses in the config: the paper's fourteen, the eight simulated with a power.
        assert_eq!(a.hypotheses_source, HypothesesSource::Paper);
        assert_eq!(a.hypotheses.len(), 14);
        assert_eq!(
            a.hypotheses
                .iter()
                .filter(|h| h.power_at_planned.is_some())
                .count(),
            8
        );
        let mut bad = s.clone();
        bad.grid = vec![12, 6];
        assert_eq!(check(&study(0.5), &bad).unwrap_err().field, "grid");
        let mut bad = s.clone();
        bad.hypotheses = Some(Vec::new());
        assert_eq!(check(&study(0.5), &bad).unwrap_err().field, "hypotheses");
        let mut bad = s;
        bad.target = 1.5;
        assert_eq!(check(&study(0.5), &bad).unwrap_err().field, "target");
    }
}
