//! A population of trust parameters from a file: the format of
//! `crate/data/trust-params-bhat2022.json` (`{"groups": {"<name>": [{"alpha0", "beta0", "ws",
//! "wf"}, ...]}}`, other top-level fields ignored), which `trustaware fit` writes for a
//! study's own participants and `trustaware simulate --participants FILE` reads
//! (docs/analysis.md, "Fitting participants' trust parameters").

use std::collections::BTreeMap;

use crate::error::FieldError;
use crate::trust::TrustParams;
use serde::{Deserialize, Serialize};

/// Named groups of parameter sets; simulated humans draw uniformly from all of them.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Population {
    /// Group name -> its members.
    pub groups: BTreeMap<String, Vec<TrustParams>>,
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
        };
        assert_eq!(two.members()[0].alpha0, 1.0);
        assert_eq!(two.members().len(), 2);
    }
}
