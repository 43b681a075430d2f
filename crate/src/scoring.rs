//! Questionnaire scoring from the answers' own keys (docs/analysis.md, "Questionnaire
//! scores"): each `questionnaire` record carries, per item, the scoring keys its study config
//! declares (`min`, `max`, `reverse`, `subscale`, docs/study.md), so a record is scored alone,
//! by the same rules for every instrument, a study's custom one included.
//!
//! - **Scored items** are those with `min` and `max` (the page records them for Likert, slider
//!   and number items) that are not attention checks. A reverse-keyed item counts as
//!   `min + max - value`.
//! - **Scores**: one per subscale when any scored item declares one (items without a subscale
//!   are then left out), named `<instrument>_<subscale>`; otherwise one for the whole
//!   instrument, named by [`whole_name`] (`muir_trust`, `reliance_intentions`, `workload` for
//!   NASA-TLX, `custom`). NASA-TLX also scores each dimension alone, `tlx_<dimension>`
//!   ([`tlx_dimension_name`]). Demographics are not a scale and give no score.
//! - **Skipped items** ([`MissingRule`]): a score is the mean of the answered items when at least
//!   [`MissingRule::min_answered`] of its items (default [`DEFAULT_MIN_ANSWERED`], one half) are
//!   answered, else missing; a single-item score (a TLX dimension) is missing when skipped.
//!
//! ```
//! use trustaware::record::QuestionnaireRecord;
//! use trustaware::scoring::{score, MissingRule};
//! let q: QuestionnaireRecord = serde_json::from_str(r#"{"instrument": "propensity_to_trust",
//!     "items": [{"id": "a", "value": 4, "min": 1, "max": 5},
//!               {"id": "b", "value": 2, "min": 1, "max": 5, "reverse": true},
//!               {"id": "c", "value": null, "min": 1, "max": 5}]}"#).unwrap();
//! let s = score(&q, MissingRule::default());
//! // (4 + (1 + 5 - 2)) / 2: two of three answered, at least half.
//! assert_eq!(s[0].name, "propensity_to_trust");
//! assert_eq!(s[0].value, Some(4.0));
//! ```

use serde::Serialize;

use crate::error::{FieldError, check_range};
use crate::record::{Instrument, ItemValue, QuestionnaireItem, QuestionnaireRecord};

/// The default share of a score's items that must be answered (one half).
pub const DEFAULT_MIN_ANSWERED: f64 = 0.5;

/// When a score with skipped items is still computed.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct MissingRule {
    /// The share of the score's items that must be answered, in `(0, 1]`.
    pub min_answered: f64,
}

impl Default for MissingRule {
    fn default() -> Self {
        MissingRule {
            min_answered: DEFAULT_MIN_ANSWERED,
        }
    }
}

impl MissingRule {
    /// A rule requiring `min_answered` of the items; an error (field `min_answered`) unless it is
    /// in `(0, 1]`.
    pub fn new(min_answered: f64) -> Result<Self, FieldError> {
        check_range("min_answered", min_answered, 1e-9, 1.0)?;
        Ok(MissingRule { min_answered })
    }

    /// The mean of the answered values, or `None` if fewer than the share are answered.
    fn mean(self, values: &[Option<f64>]) -> Option<f64> {
        let answered: Vec<f64> = values.iter().flatten().copied().collect();
        let share = answered.len() as f64 / values.len() as f64;
        // A tolerance so that 2 of 3 meets a stated 2/3 = 0.666...
        (!answered.is_empty() && share + 1e-12 >= self.min_answered)
            .then(|| answered.iter().sum::<f64>() / answered.len() as f64)
    }
}

/// One score of a questionnaire record.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Score {
    /// The measure's name (`muir_trust`, `workload`, `tlx_mental`, `personality_extraversion`).
    pub name: String,
    /// The score, `None` when too few of its items were answered.
    pub value: Option<f64>,
    /// Its items answered.
    pub answered: usize,
    /// Its items.
    pub items: usize,
}

/// The name of an instrument's whole score: its wire name, but `workload` for NASA-TLX (the
/// raw TLX).
pub fn whole_name(instrument: Instrument) -> &'static str {
    match instrument {
        Instrument::NasaTlx => "workload",
        other => other.name(),
    }
}

/// The name of a NASA-TLX dimension's score: `tlx_` and the item id without a leading `tlx_`
/// (`tlx_mental` from `tlx_mental` or `mental`).
pub fn tlx_dimension_name(item_id: &str) -> String {
    format!("tlx_{}", item_id.strip_prefix("tlx_").unwrap_or(item_id))
}

/// An item's scored value: `None` if skipped (or not a number), reverse-keyed items as
/// `min + max - value`.
fn item_value(item: &QuestionnaireItem) -> Option<f64> {
    let Some(ItemValue::Number(v)) = item.value else {
        return None;
    };
    match (item.reverse, item.min, item.max) {
        (Some(true), Some(lo), Some(hi)) => Some(lo + hi - v),
        _ => Some(v),
    }
}

fn is_scored(item: &QuestionnaireItem) -> bool {
    item.min.is_some() && item.max.is_some() && item.attention.is_none()
}

fn scored(name: String, items: &[&QuestionnaireItem], rule: MissingRule) -> Score {
    let values: Vec<Option<f64>> = items.iter().map(|i| item_value(i)).collect();
    Score {
        name,
        value: rule.mean(&values),
        answered: values.iter().flatten().count(),
        items: values.len(),
    }
}

/// The scores of one (validated, [`QuestionnaireRecord::validate`]) record, by the rules in
/// the [module docs](self); empty for demographics or a record without scored items.
pub fn score(q: &QuestionnaireRecord, rule: MissingRule) -> Vec<Score> {
    if q.instrument == Instrument::Demographics {
        return Vec::new();
    }
    let items: Vec<&QuestionnaireItem> = q.items.iter().filter(|i| is_scored(i)).collect();
    if items.is_empty() {
        return Vec::new();
    }
    let mut subscales: Vec<&str> = Vec::new();
    for s in items.iter().filter_map(|i| i.subscale.as_deref()) {
        if !subscales.contains(&s) {
            subscales.push(s);
        }
    }
    let mut out = Vec::new();
    if subscales.is_empty() {
        out.push(scored(whole_name(q.instrument).into(), &items, rule));
    } else {
        for sub in subscales {
            let of: Vec<&QuestionnaireItem> = items
                .iter()
                .copied()
                .filter(|i| i.subscale.as_deref() == Some(sub))
                .collect();
            out.push(scored(format!("{}_{sub}", q.instrument.name()), &of, rule));
        }
    }
    if q.instrument == Instrument::NasaTlx {
        for item in &items {
            out.push(scored(tlx_dimension_name(&item.id), &[item], rule));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn record(instrument: &str, items: serde_json::Value) -> QuestionnaireRecord {
        let q: QuestionnaireRecord =
            serde_json::from_value(serde_json::json!({"instrument": instrument, "mission": 0,
                "items": items}))
            .unwrap();
        q.validate().unwrap();
        q
    }

    /// Hand-scored: 1-5 items with subscales a (4, reverse 2 -> 4) and b (skipped, 3): a = 4,
    /// b = 3 with half answered; an attention check and a text item are not scored.
    #[test]
    fn subscales_reverse_keys_and_skips_by_hand() {
        let q = record(
            "personality",
            serde_json::json!([
                {"id": "1", "value": 4, "min": 1, "max": 5, "subscale": "a"},
                {"id": "2", "value": 2, "min": 1, "max": 5, "subscale": "a", "reverse": true},
                {"id": "3", "value": null, "min": 1, "max": 5, "subscale": "b"},
                {"id": "4", "value": 3, "min": 1, "max": 5, "subscale": "b"},
                {"id": "5", "value": 1, "min": 1, "max": 5, "subscale": "a",
                 "attention": {"expected": 1, "passed": true}},
                {"id": "6", "value": "words"}
            ]),
        );
        let s = score(&q, MissingRule::default());
        let got: Vec<(&str, Option<f64>, usize, usize)> = s
            .iter()
            .map(|s| (s.name.as_str(), s.value, s.answered, s.items))
            .collect();
        assert_eq!(
            got,
            vec![
                ("personality_a", Some(4.0), 2, 2),
                ("personality_b", Some(3.0), 1, 2)
            ]
        );
        // Requiring more than half leaves b missing.
        let strict = score(&q, MissingRule::new(0.75).unwrap());
        assert_eq!(strict[1].value, None);
    }

    #[test]
    fn tlx_scores_the_mean_and_each_dimension() {
        let q = record(
            "nasa_tlx",
            serde_json::json!([
                {"id": "tlx_mental", "value": 60, "min": 0, "max": 100},
                {"id": "tlx_effort", "value": null, "min": 0, "max": 100},
                {"id": "frustration", "value": 30, "min": 0, "max": 100}
            ]),
        );
        let s = score(&q, MissingRule::new(2.0 / 3.0).unwrap());
        let got: Vec<(&str, Option<f64>)> = s.iter().map(|s| (s.name.as_str(), s.value)).collect();
        assert_eq!(
            got,
            vec![
                ("workload", Some(45.0)),
                ("tlx_mental", Some(60.0)),
                ("tlx_effort", None),
                ("tlx_frustration", Some(30.0))
            ]
        );
    }

    #[test]
    fn demographics_and_unscored_records_give_nothing() {
        let q = record(
            "demographics",
            serde_json::json!([{"id": "age", "value": 30, "min": 18, "max": 99}]),
        );
        assert!(score(&q, MissingRule::default()).is_empty());
        let q = record("custom", serde_json::json!([{"id": "t", "value": "x"}]));
        assert!(score(&q, MissingRule::default()).is_empty());
    }

    #[test]
    fn the_rule_is_a_share() {
        assert!(MissingRule::new(0.0).is_err());
        assert!(MissingRule::new(1.5).is_err());
        let r = MissingRule::new(1.0).unwrap();
        assert_eq!(r.mean(&[Some(1.0), None]), None);
        assert_eq!(r.mean(&[Some(1.0), Some(3.0)]), Some(2.0));
    }
}
