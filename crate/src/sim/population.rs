//! A population of trust parameters from a file: the format of
//! `crate/data/trust-params-bhat2022.json` (`{"groups": {"<name>": [{"alpha0", "beta0", "ws",
//! "wf"}, ...]}}`, other top-level fields ignored), which `trustaware fit` writes for a
//! study's own participants and `trustaware simulate --participants FILE` reads
//! (docs/analysis.md, "Fitting participants' trust parameters").

use std::collections::BTreeMap;

use crate::error::FieldError;
use crate::reward::{Costs, PerformanceRule};
use crate::study::StudyMissions;
use crate::trust::TrustParams;
use serde::{Deserialize, Serialize};

/// Named groups of parameter sets; simulated humans draw uniformly from all of them.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Population {
    /// Group name -> its members.
    pub groups: BTreeMap<String, Vec<TrustParams>>,
    /// How the outcomes the members' ratings were fitted to were judged (`trustaware fit`
    /// writes it; the shipped file, fitted elsewhere, has none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub judged_with: Option<JudgedWith>,
}

/// The decision costs and rule outcomes were judged with when a population was fitted: its
/// members' trust gains `ws` and `wf` count successes and failures on that scale only.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct JudgedWith {
    /// The study's decision costs.
    pub decision_costs: Costs,
    /// Its performance rule.
    pub performance_rule: PerformanceRule,
    /// The hash of the study config fitted with.
    #[serde(default)]
    pub config_hash: Option<String>,
}

impl Population {
    /// Checks that there is at least one member and that every member's parameters are
    /// positive and finite; the error names the member (`groups.fitted[3].ws`).
    pub fn validate(&self) -> Result<(), FieldError> {
        for (name, members) in &self.groups {
            for (i, p) in members.iter().enumerate() {
                p.validate().map_err(|e| {
                    FieldError::new(format!("groups.{name}[{i}].{}", e.field), e.to_string())
                })?;
            }
        }
        if self.groups.values().all(Vec::is_empty) {
            return Err(FieldError::new("groups", "holds no parameter set"));
        }
        Ok(())
    }

    /// Checks that `study` judges outcomes as the population's members were fitted
    /// ([`JudgedWith`]): decision costs in the same ratio (so the same break-even weight) and
    /// the same performance rule. Simulated in a study
    /// that judges otherwise, a member's successes and failures would not be the ones its
    /// parameters were fitted to. A population without `judged_with` is not checked.
    pub fn check_study(&self, study: &StudyMissions) -> Result<(), FieldError> {
        let Some(j) = &self.judged_with else {
            return Ok(());
        };
        let judged = crate::participant_fit::FitSettings::from_study(study);
        let (costs, rule) = (judged.costs, judged.rule);
        // Outcomes depend on the costs' ratio only (the break-even weight), not their scale.
        let (a, b) = (j.decision_costs, costs);
        let same_ratio = (a.health * b.time - a.time * b.health).abs()
            <= 1e-9 * (a.health * b.time).abs().max((a.time * b.health).abs());
        if !same_ratio || j.performance_rule != rule {
            return Err(FieldError::new(
                "judged_with",
                format!(
                    "the population was fitted with outcomes judged by decision costs {} \
                     (health) and {} (time), the {} rule; the study judges by {} and {}, the {} \
                     rule, so its members' successes and failures would not be those their \
                     parameters were fitted to: fit them with this study's config",
                    j.decision_costs.health,
                    j.decision_costs.time,
                    j.performance_rule.name(),
                    costs.health,
                    costs.time,
                    rule.name()
                ),
            ));
        }
        Ok(())
    }

    /// Every member, group by group in name order.
    pub fn members(&self) -> Vec<TrustParams> {
        self.groups.values().flatten().copied().collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn validation_names_the_member() {
        let mut p = Population {
            groups: BTreeMap::from([(
                "a".to_string(),
                vec![TrustParams::new_unchecked(1.0, 2.0, 3.0, 4.0)],
            )]),
            judged_with: None,
        };
        assert!(p.validate().is_ok());
        p.groups.insert(
            "b".into(),
            vec![
                TrustParams::new_unchecked(1.0, 1.0, 1.0, 1.0),
                TrustParams::new_unchecked(1.0, 1.0, 0.0, 1.0),
            ],
        );
        assert_eq!(p.validate().unwrap_err().field, "groups.b[1].ws");
        p.groups.clear();
        p.groups.insert("a".into(), vec![]);
        assert_eq!(p.validate().unwrap_err().field, "groups");
        let two = Population {
            groups: BTreeMap::from([
                (
                    "y".to_string(),
                    vec![TrustParams::new_unchecked(2.0, 2.0, 2.0, 2.0)],
                ),
                (
                    "x".to_string(),
                    vec![TrustParams::new_unchecked(1.0, 1.0, 1.0, 1.0)],
                ),
            ]),
            judged_with: None,
        };
        assert_eq!(two.members()[0].alpha0, 1.0);
        assert_eq!(two.members().len(), 2);
    }

    /// Fitted with the default study's costs: the same study, or costs in the same ratio,
    /// pass; another ratio or rule is named. (The pilot's config parser is not in the study
    /// module's wasm build.)
    #[cfg(any(not(target_arch = "wasm32"), feature = "analysis"))]
    #[test]
    fn a_population_checks_the_study_judges_as_it_was_fitted() {
        let two = Population {
            groups: BTreeMap::from([(
                "x".to_string(),
                vec![TrustParams::new_unchecked(1.0, 1.0, 1.0, 1.0)],
            )]),
            judged_with: None,
        };
        let text = include_str!("../../../web/studies/default.json");
        let study = crate::sim::pilot::PilotStudy::parse(text).unwrap().missions;
        let judged = crate::participant_fit::FitSettings::from_study(&study);
        let mut fitted = two.clone();
        fitted.judged_with = Some(JudgedWith {
            decision_costs: Costs {
                health: 3.0 * judged.costs.health,
                time: 3.0 * judged.costs.time,
            },
            performance_rule: judged.rule,
            config_hash: None,
        });
        assert_eq!(fitted.check_study(&study), Ok(()));
        assert_eq!(two.check_study(&study), Ok(()));
        let mut other = study.clone();
        other.agent.costs = Some(Costs {
            health: 1.0,
            time: 10.0,
        });
        let e = fitted.check_study(&other).unwrap_err();
        assert_eq!(e.field, "judged_with");
        assert!(
            e.reason.contains("the study judges by 1 and 10"),
            "{}",
            e.reason
        );
        let mut strict = study.clone();
        strict.agent.performance_rule = Some(PerformanceRule::ObservedStrict);
        assert_eq!(
            fitted.check_study(&strict).unwrap_err().field,
            "judged_with"
        );
    }
}
