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
//! - per hypothesis (the paper's: the adaptive learner ahead of each fixed agent on average
//!   trust, end-of-mission trust, agreements and performance), the simulated means, whether
//!   they run in the hypothesis' direction, and the **directional power**: the share of
//!   simulated studies of N people in which both of the adaptive learner's Bonferroni pairs
//!   reject with the adaptive learner ahead, the share in which either rejects the other way
//!   (a sign error), and the smallest N of the grid reaching the target power.
//!
//! Everything is seeded; the replications are those of `trustaware power` (common random
//! numbers: replication `r` is the pilot of seed [`super::power::replication_seed`]), so the
//! same seed gives the same check whatever the number of threads.

#[cfg(not(target_arch = "wasm32"))]
use rayon::prelude::*;
use serde::Serialize;

use super::pilot::{self, PilotOptions, PilotStudy, WeightDistribution};
use super::power::{self, PersonValues, PowerSpec};
use crate::error::{FieldError, check_range};
use crate::report::{Measure, analyze_measure};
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
    /// People in the one large pilot the rates and means come from.
    pub pilot_participants: usize,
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
        check_range("replications", self.replications as f64, 1.0, 1e6)?;
        check_range("alpha", self.alpha, 1e-9, 1.0 - 1e-9)?;
        check_range("target", self.target, 1e-9, 1.0)?;
        check_range(
            "pilot_participants",
            self.pilot_participants as f64,
            3.0,
            1e5,
        )?;
        check_range("preference_noise", self.preference_noise, 0.0, 1.0)
    }

    fn designs(&self) -> Vec<usize> {
        let mut d = self.grid.clone();
        if !d.contains(&self.planned) {
            d.push(self.planned);
            d.sort_unstable();
        }
        d
    }
}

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

/// One hypothesis: the adaptive learner ahead of both fixed agents on a measure.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct HypothesisCheck {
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
    /// The four hypotheses, in [`Measure::ALL`] order.
    pub hypotheses: Vec<HypothesisCheck>,
    /// The planned N, the target and the population, as simulated.
    pub planned: usize,
    /// The target power.
    pub target: f64,
    /// The health weights' distribution.
    pub health_weight: String,
    /// Simulated studies per N.
    pub replications: usize,
    /// Each problem found, in plain words.
    pub warnings: Vec<StudyWarning>,
}

fn strategy_index(s: Strategy) -> usize {
    Strategy::ALL.iter().position(|&x| x == s).unwrap_or(0)
}

/// Whether a study of `people` shows the hypothesis on `measure`: `(both adaptive pairs reject
/// with it ahead, some pair rejects with it behind)`.
fn directional(people: &[PersonValues], measure: usize, alpha: f64) -> (bool, bool) {
    let m = Measure::ALL[measure];
    let values: Vec<[Option<f64>; 3]> = people.iter().flatten().map(|p| p[measure]).collect();
    let Ok(result) = analyze_measure(m.name().into(), m.label().into(), m.decimals(), &values)
    else {
        return (false, false);
    };
    let adaptive = Strategy::Adaptive.name();
    let mut ahead = 0;
    let mut behind = false;
    for pair in result
        .pairwise
        .iter()
        .filter(|p| p.a == adaptive || p.b == adaptive)
    {
        if pair.p_bonferroni >= alpha {
            continue;
        }
        // mean_difference is mean(a - b): adaptive ahead when it is a and positive, or b and
        // negative.
        let adaptive_ahead = (pair.a == adaptive) == (pair.mean_difference > 0.0);
        if adaptive_ahead {
            ahead += 1;
        } else {
            behind = true;
        }
    }
    (ahead == 2, behind)
}

/// Runs the check of `study` under `spec`.
pub fn check(study: &PilotStudy, spec: &CheckSpec) -> Result<DesignCheck, FieldError> {
    spec.validate()?;
    let missions = &study.missions;
    let scale = missions.scale();
    let sensor = missions.sensor();
    let costs = missions.decision_costs();

    // The one large pilot: rates and means.
    let options = PilotOptions {
        participants: spec.pilot_participants,
        seed: spec.seed,
        health_weight: spec.health_weight,
        preference_noise: spec.preference_noise,
        population: None,
    };
    let mut threat_use = [[0usize; 2]; 3];
    let mut clear_use = [[0usize; 2]; 3];
    let mut wrong = [[[0usize; 2]; WEIGHT_BANDS.len()]; 3];
    let mut sums = [[(0.0, 0usize); 3]; 4];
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
            }
        }
        if let Some(values) = power::person_values(played) {
            for (measure, per) in values.iter().enumerate() {
                for (k, v) in per.iter().enumerate() {
                    if let Some(v) = v {
                        sums[measure][k].0 += v;
                        sums[measure][k].1 += 1;
                    }
                }
            }
        }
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
        .collect::<Vec<_>>();

    // The replications: directional rejections per N and measure.
    let designs = spec.designs();
    let pspec = PowerSpec {
        participants: designs.clone(),
        replications: spec.replications,
        alpha: spec.alpha,
        targets: vec![spec.target],
        seed: spec.seed,
        health_weight: spec.health_weight,
        preference_noise: spec.preference_noise,
        population: None,
        null: None,
        hypotheses: crate::hypothesis::paper(),
        effect_participants: power::defaults::EFFECT_PARTICIPANTS,
    };
    let largest = designs[designs.len() - 1];
    let one = |r: usize| -> Result<Vec<[(bool, bool); 4]>, FieldError> {
        let people = power::pilot_people(study, &pspec, r, largest)?;
        Ok(designs
            .iter()
            .map(|&n| std::array::from_fn(|m| directional(&people[..n], m, spec.alpha)))
            .collect())
    };
    #[cfg(not(target_arch = "wasm32"))]
    let runs: Vec<_> = (0..spec.replications)
        .into_par_iter()
        .map(one)
        .collect::<Result<_, _>>()?;
    #[cfg(target_arch = "wasm32")]
    let runs: Vec<_> = (0..spec.replications).map(one).collect::<Result<_, _>>()?;

    let r = spec.replications as f64;
    let hypotheses = Measure::ALL
        .iter()
        .enumerate()
        .map(|(measure, m)| {
            let means = sums[measure].map(|(s, n)| (n > 0).then(|| s / n as f64));
            let in_direction = matches!(means, [Some(a), Some(b), Some(c)] if c > a && c > b);
            let rate = |pick: fn((bool, bool)) -> bool| -> Vec<(usize, f64)> {
                designs
                    .iter()
                    .enumerate()
                    .map(|(d, &n)| {
                        let hits = runs.iter().filter(|run| pick(run[d][measure])).count();
                        (n, hits as f64 / r)
                    })
                    .collect()
            };
            let power = rate(|(ahead, _)| ahead);
            let sign_errors = rate(|(_, behind)| behind);
            let at = |n: usize| power.iter().find(|(x, _)| *x == n).map_or(0.0, |p| p.1);
            HypothesisCheck {
                measure: m.name(),
                means,
                in_direction,
                power_at_planned: at(spec.planned),
                n_for_target: power
                    .iter()
                    .find(|(n, p)| spec.grid.contains(n) && *p >= spec.target)
                    .map(|(n, _)| *n),
                power,
                sign_errors,
            }
        })
        .collect::<Vec<_>>();

    let mut warnings = missions.warnings();
    let rate = sensor.wrong_side_rate();
    if rate < 1e-3 {
        warnings.push(StudyWarning {
            field: "mission.drone_concentration".into(),
            message: format!(
                "the drone is practically never wrong: a reading falls on the wrong side of 0.5 \
                 at {:.1e} of sites (concentration {}), so instructions saying it can be wrong \
                 are not true in practice; lower mission.drone_concentration (8 gives {:.1}%)",
                rate,
                missions.mission.drone_concentration,
                100.0
                    * crate::threat::SensorParams::from_concentration(8.0)
                        .map_or(0.0, |s| s.wrong_side_rate())
            ),
        });
    }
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
    for h in &hypotheses {
        if !h.in_direction {
            warnings.push(StudyWarning {
                field: "agent".into(),
                message: format!(
                    "{}: the simulated adaptive learner is not ahead of both fixed agents \
                     (means {}): the hypothesis runs the other way in this design",
                    h.measure,
                    h.means
                        .iter()
                        .map(|m| m.map_or("-".into(), |v| format!("{v:.3}")))
                        .collect::<Vec<_>>()
                        .join(" / ")
                ),
            });
        } else if h.n_for_target.is_none() {
            warnings.push(StudyWarning {
                field: "participants".into(),
                message: format!(
                    "{}: power {} not reached by N = {}",
                    h.measure,
                    spec.target,
                    spec.grid[spec.grid.len() - 1]
                ),
            });
        }
    }
    Ok(DesignCheck {
        scale,
        drone_wrong_side_rate: rate,
        drone_concentration: missions.mission.drone_concentration,
        robot_health_weight: missions.agent.robot_health_weight,
        conditions,
        hypotheses,
        planned: spec.planned,
        target: spec.target,
        health_weight: spec.health_weight.text(),
        replications: spec.replications,
        warnings,
    })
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
            pilot_participants: 6,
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
    /// direction; the same values mirrored reject the other way, a sign error.
    #[test]
    fn a_pair_counts_only_in_its_direction() {
        let people: Vec<PersonValues> = (0..12)
            .map(|i| {
                let x = f64::from(i) * 0.01;
                let v = [Some(0.3 + x), Some(0.32 + 1.3 * x), Some(0.8 + 0.7 * x)];
                Some([v; 4])
            })
            .collect();
        assert_eq!(directional(&people, 0, 0.05), (true, false));
        let mirrored: Vec<PersonValues> = people
            .iter()
            .map(|p| p.map(|m| m.map(|v| [v[2], v[1], v[0]])))
            .collect();
        assert_eq!(directional(&mirrored, 0, 0.05), (false, true));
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
        assert_eq!(a.hypotheses.len(), 4);
        for h in &a.hypotheses {
            assert!((0.0..=1.0).contains(&h.power_at_planned));
        }
        let mut bad = s.clone();
        bad.grid = vec![12, 6];
        assert_eq!(check(&study(0.5), &bad).unwrap_err().field, "grid");
        let mut bad = s;
        bad.target = 1.5;
        assert_eq!(check(&study(0.5), &bad).unwrap_err().field, "target");
    }
}
