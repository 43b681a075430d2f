//! A study's hypotheses, each with a direction: on one measure, one strategy ahead of (or behind)
//! another (docs/planning.md, "Hypotheses"). `trustaware power` counts a pair's test as a
//! success only when it rejects in the declared direction, and the rest as sign errors; the
//! study config declares them (`hypotheses`), `power --hypothesis` overrides them, and without
//! either they are the paper's ([`paper`]).
//!
//! The written form is `MEASURE: STRATEGY > STRATEGY` (or `<`), as in
//! `average_trust: adaptive > non-learner` or `workload: adaptive < non-adaptive`; spaces are
//! optional.
//!
//! ```
//! use trustaware::hypothesis::{Direction, Hypothesis};
//! use trustaware::strategy::Strategy;
//! let h = Hypothesis::parse("workload: adaptive < non-learner").unwrap();
//! assert_eq!((h.strategy, h.direction, h.versus),
//!            (Strategy::Adaptive, Direction::Lower, Strategy::NonLearner));
//! assert_eq!(h.to_string(), "workload: adaptive < non-learner");
//! assert!(Hypothesis::parse("trust: adaptive > non-learner").is_err());
//! ```

use std::fmt;

use crate::error::FieldError;
use crate::strategy::Strategy;

/// Which way a hypothesis predicts the difference.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Direction {
    /// `strategy` scores higher than `versus`.
    Higher,
    /// `strategy` scores lower than `versus`.
    Lower,
}

impl Direction {
    /// `>` or `<`.
    pub fn symbol(self) -> char {
        match self {
            Direction::Higher => '>',
            Direction::Lower => '<',
        }
    }
}

/// The measures a mission's trials give, which the simulated people produce: `trustaware
/// power` can estimate the power of these.
pub const SIMULATED_MEASURES: [&str; 4] =
    ["average_trust", "end_trust", "agreements", "performance"];

/// The questionnaire measures of the paper's table (`trustaware analyze` names them so): a
/// hypothesis may name them, but the simulated people answer no questionnaire, so `power`
/// reports them as not simulated.
pub const QUESTIONNAIRE_MEASURES: [&str; 3] = ["muir_trust", "reliance_intentions", "workload"];

/// One directional hypothesis.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Hypothesis {
    /// The measure, as `trustaware analyze` names it ([`SIMULATED_MEASURES`] or
    /// [`QUESTIONNAIRE_MEASURES`]).
    pub measure: String,
    /// The strategy the hypothesis is about.
    pub strategy: Strategy,
    /// Whether it scores higher or lower.
    pub direction: Direction,
    /// The strategy it is compared with.
    pub versus: Strategy,
}

impl Hypothesis {
    /// Parses `MEASURE: STRATEGY > STRATEGY` (or `<`); the error says what is wrong and lists
    /// what is allowed.
    pub fn parse(text: &str) -> Result<Self, String> {
        let Some((measure, comparison)) = text.split_once(':') else {
            return Err(format!(
                "`{text}` is not `MEASURE: STRATEGY > STRATEGY` (or `<`), as in \
                 `average_trust: adaptive > non-learner`"
            ));
        };
        let measure = measure.trim();
        if !SIMULATED_MEASURES.contains(&measure) && !QUESTIONNAIRE_MEASURES.contains(&measure) {
            return Err(format!(
                "unknown measure `{measure}`; the measures are {}",
                SIMULATED_MEASURES
                    .iter()
                    .chain(&QUESTIONNAIRE_MEASURES)
                    .copied()
                    .collect::<Vec<_>>()
                    .join(", ")
            ));
        }
        let signs = comparison.matches(['>', '<']).count();
        let (direction, sides) = match (comparison.split_once('>'), comparison.split_once('<')) {
            (Some(s), None) if signs == 1 => (Direction::Higher, s),
            (None, Some(s)) if signs == 1 => (Direction::Lower, s),
            _ => {
                return Err(format!(
                    "`{}` needs exactly one `>` or `<` between two strategies",
                    comparison.trim()
                ));
            }
        };
        let strategy = |s: &str| {
            let s = s.trim();
            Strategy::from_name(s).ok_or_else(|| {
                format!(
                    "unknown strategy `{s}`; the strategies are {}",
                    Strategy::ALL.map(Strategy::name).join(", ")
                )
            })
        };
        let (a, b) = (strategy(sides.0)?, strategy(sides.1)?);
        if a == b {
            return Err(format!(
                "`{}` compares {} with itself",
                comparison.trim(),
                a.name()
            ));
        }
        Ok(Hypothesis {
            measure: measure.to_string(),
            strategy: a,
            direction,
            versus: b,
        })
    }

    /// Whether `power` can simulate its measure.
    pub fn simulated(&self) -> bool {
        SIMULATED_MEASURES.contains(&self.measure.as_str())
    }

    /// Whether a difference `strategy - versus` runs the way the hypothesis predicts.
    pub fn predicts(&self, strategy_minus_versus: f64) -> bool {
        match self.direction {
            Direction::Higher => strategy_minus_versus > 0.0,
            Direction::Lower => strategy_minus_versus < 0.0,
        }
    }
}

impl fmt::Display for Hypothesis {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}: {} {} {}",
            self.measure,
            self.strategy.name(),
            self.direction.symbol(),
            self.versus.name()
        )
    }
}

/// The paper's hypotheses: the adaptive learner ahead of each fixed agent (the non-learner,
/// then the non-adaptive learner) on average and end-of-mission trust, agreements, Muir trust,
/// reliance intentions and performance, and lower on workload.
pub fn paper() -> Vec<Hypothesis> {
    let measures = [
        ("average_trust", Direction::Higher),
        ("end_trust", Direction::Higher),
        ("agreements", Direction::Higher),
        ("muir_trust", Direction::Higher),
        ("reliance_intentions", Direction::Higher),
        ("performance", Direction::Higher),
        ("workload", Direction::Lower),
    ];
    measures
        .iter()
        .flat_map(|&(measure, direction)| {
            [Strategy::NonLearner, Strategy::NonAdaptive].map(|versus| Hypothesis {
                measure: measure.to_string(),
                strategy: Strategy::Adaptive,
                direction,
                versus,
            })
        })
        .collect()
}

/// Parses a list of hypotheses (a study config's `hypotheses`, or the `--hypothesis` flags):
/// the error names the entry (`hypotheses[2]`); two hypotheses on the same measure and pair
/// are refused, as they would count the same test twice.
pub fn parse_list(field: &str, texts: &[String]) -> Result<Vec<Hypothesis>, FieldError> {
    let mut out: Vec<Hypothesis> = Vec::with_capacity(texts.len());
    for (i, t) in texts.iter().enumerate() {
        let at = format!("{field}[{i}]");
        let h = Hypothesis::parse(t).map_err(|reason| FieldError::new(&at, reason))?;
        if let Some(j) = out.iter().position(|o| {
            o.measure == h.measure
                && ((o.strategy, o.versus) == (h.strategy, h.versus)
                    || (o.strategy, o.versus) == (h.versus, h.strategy))
        }) {
            return Err(FieldError::new(
                &at,
                format!(
                    "`{h}` tests the same pair on the same measure as {field}[{j}] (`{}`)",
                    out[j]
                ),
            ));
        }
        out.push(h);
    }
    if out.is_empty() {
        return Err(FieldError::new(field, "needs at least one hypothesis"));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_both_directions_and_round_trips() {
        for text in [
            "average_trust: adaptive > non-learner",
            "workload: adaptive < non-adaptive",
            "performance: non-learner > adaptive",
        ] {
            assert_eq!(Hypothesis::parse(text).unwrap().to_string(), text);
        }
        let h = Hypothesis::parse("end_trust:adaptive>non-adaptive").unwrap();
        assert_eq!(h.to_string(), "end_trust: adaptive > non-adaptive");
        assert!(h.predicts(0.1) && !h.predicts(-0.1) && !h.predicts(0.0));
        let l = Hypothesis::parse("workload: adaptive < non-learner").unwrap();
        assert!(l.predicts(-0.1) && !l.predicts(0.1));
        assert!(h.simulated() && !l.simulated());
    }

    #[test]
    fn bad_hypotheses_say_what_is_wrong() {
        let cases = [
            ("adaptive > non-learner", "is not `MEASURE"),
            ("trust: adaptive > non-learner", "unknown measure `trust`"),
            ("agreements: adaptive >> non-learner", "exactly one"),
            ("agreements: > non-learner", "unknown strategy ``"),
            ("agreements: adaptive > robot", "unknown strategy `robot`"),
            ("agreements: adaptive non-learner", "exactly one `>` or `<`"),
            ("agreements: adaptive > non-learner < x", "exactly one"),
            ("agreements: adaptive > adaptive", "with itself"),
        ];
        for (text, want) in cases {
            let e = Hypothesis::parse(text).unwrap_err();
            assert!(e.contains(want), "{text}: {e}");
        }
    }

    #[test]
    fn the_paper_has_fourteen_one_per_measure_and_fixed_agent() {
        let p = paper();
        assert_eq!(p.len(), 14);
        assert!(p.iter().all(|h| h.strategy == Strategy::Adaptive));
        assert_eq!(p.iter().filter(|h| h.simulated()).count(), 8);
        assert_eq!(
            p.iter()
                .filter(|h| h.direction == Direction::Lower)
                .map(|h| h.measure.as_str())
                .collect::<Vec<_>>(),
            ["workload", "workload"]
        );
        let texts: Vec<String> = p.iter().map(|h| h.to_string()).collect();
        assert_eq!(parse_list("hypotheses", &texts).unwrap(), p);
    }

    #[test]
    fn a_list_names_the_bad_entry() {
        let e = parse_list(
            "hypotheses",
            &[
                "agreements: adaptive > non-learner".into(),
                "x: a > b".into(),
            ],
        )
        .unwrap_err();
        assert_eq!(e.field, "hypotheses[1]");
        let e = parse_list(
            "hypotheses",
            &[
                "agreements: adaptive > non-learner".into(),
                "agreements: non-learner > adaptive".into(),
            ],
        )
        .unwrap_err();
        assert_eq!(e.field, "hypotheses[1]");
        assert!(e.reason.contains("same pair"), "{}", e.reason);
        assert_eq!(
            parse_list("hypotheses", &[]).unwrap_err().field,
            "hypotheses"
        );
    }
}
