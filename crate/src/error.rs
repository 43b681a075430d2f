//! The error every edge reports for invalid input: which field, and why.
//!
//! Every edge (the CLI, the collector's HTTP API, the wasm module) turns a bad input into a
//! [`FieldError`] the same way: [`FieldError::from_serde`] for what serde rejected, with the
//! field's dotted path; [`join_path`] to nest a path under its parent. There is no other
//! path-to-field helper.

/// An input field that is missing, malformed or out of range.
///
/// `field` is a dotted path into the input (`trust.alpha`, `agent.kappa`, `items[3].id`), the
/// same path a CLI, wasm caller or HTTP client used, so the message can be acted on. It is empty
/// when the input as a whole is wrong (not JSON, not an object).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{}", self.message())]
pub struct FieldError {
    /// Dotted path of the offending field.
    pub field: String,
    /// What is wrong with it.
    pub reason: String,
}

impl FieldError {
    /// An error for `field` with `reason`.
    pub fn new(field: impl Into<String>, reason: impl Into<String>) -> Self {
        FieldError {
            field: field.into(),
            reason: reason.into(),
        }
    }

    /// The same error nested under `parent` (`parent.field`, `parent[0]`).
    pub fn within(self, parent: &str) -> Self {
        FieldError {
            field: join_path(parent, &self.field),
            reason: self.reason,
        }
    }

    /// What serde rejected, with the path of the offending field under `prefix`. A missing
    /// field's path ends at the enclosing object, so the missing field's own name is appended;
    /// an unknown field's path already ends at its name.
    pub fn from_serde<E: std::fmt::Display>(
        e: serde_path_to_error::Error<E>,
        prefix: &str,
    ) -> Self {
        let path = e.path().to_string();
        let reason = e.into_inner().to_string();
        let mut field = if path == "." { String::new() } else { path };
        if let Some(rest) = reason.strip_prefix("missing field `")
            && let Some(name) = rest.split('`').next()
        {
            field = join_path(&field, name);
        }
        FieldError {
            field: join_path(prefix, &field),
            reason,
        }
    }

    /// The message shown to a person: "invalid `field`: reason", or just the reason for an
    /// input wrong as a whole.
    pub fn message(&self) -> String {
        if self.field.is_empty() {
            self.reason.clone()
        } else {
            format!("invalid `{}`: {}", self.field, self.reason)
        }
    }
}

/// `prefix.field`, either side possibly empty; an index (`[3]`) joins without a dot.
///
/// ```
/// use trustaware::error::join_path;
/// assert_eq!(join_path("agent", "costs.health"), "agent.costs.health");
/// assert_eq!(join_path("items", "[3].id"), "items[3].id");
/// assert_eq!(join_path("", "seq"), "seq");
/// assert_eq!(join_path("data", ""), "data");
/// ```
pub fn join_path(prefix: &str, field: &str) -> String {
    match (prefix.is_empty(), field.is_empty()) {
        (true, _) => field.to_string(),
        (false, true) => prefix.to_string(),
        (false, false) if field.starts_with('[') => format!("{prefix}{field}"),
        (false, false) => format!("{prefix}.{field}"),
    }
}

/// Deserializes `T` from any serde deserializer, naming the offending field under `prefix`.
pub fn deserialize_at<'de, T, D>(de: D, prefix: &str) -> Result<T, FieldError>
where
    T: serde::Deserialize<'de>,
    D: serde::Deserializer<'de>,
    D::Error: std::fmt::Display,
{
    serde_path_to_error::deserialize(de).map_err(|e| FieldError::from_serde(e, prefix))
}

/// Checks `value` is finite and in `[lo, hi]`.
pub fn check_range(field: &str, value: f64, lo: f64, hi: f64) -> Result<(), FieldError> {
    if value.is_finite() && value >= lo && value <= hi {
        Ok(())
    } else {
        Err(FieldError::new(
            field,
            format!("must be a number in [{lo}, {hi}], got {value}"),
        ))
    }
}

/// Checks `value` is finite and strictly positive.
pub fn check_positive(field: &str, value: f64) -> Result<(), FieldError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(FieldError::new(
            field,
            format!("must be positive and finite, got {value}"),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code)]
    struct Inner {
        kappa: f64,
    }
    #[derive(Debug, serde::Deserialize)]
    #[allow(dead_code)]
    struct Outer {
        agent: Inner,
        items: Vec<Inner>,
    }

    fn parse(text: &str) -> FieldError {
        let de = &mut serde_json::Deserializer::from_str(text);
        deserialize_at::<Outer, _>(de, "study").unwrap_err()
    }

    #[test]
    fn serde_errors_name_the_field_by_its_path() {
        let e = parse(r#"{"agent": {"kappa": "x"}, "items": []}"#);
        assert_eq!(e.field, "study.agent.kappa");
        let e = parse(r#"{"agent": {"kappa": 1}, "items": [{"kappa": 1}, {}]}"#);
        assert_eq!(
            e.field, "study.items[1].kappa",
            "a missing field is named itself"
        );
        assert!(e.reason.starts_with("missing field"), "{}", e.reason);
        let e = parse(r#"{"agent": {"kappa": 1, "kapa": 2}, "items": []}"#);
        assert_eq!(
            e.field, "study.agent.kapa",
            "an unknown field is named itself"
        );
        assert!(
            e.message()
                .starts_with("invalid `study.agent.kapa`: unknown field")
        );
    }

    #[test]
    fn a_whole_input_error_has_no_field() {
        let e = FieldError::new("", "the body must be a JSON object");
        assert_eq!(e.to_string(), "the body must be a JSON object");
        assert_eq!(
            FieldError::new("b", "bad").within("a").to_string(),
            "invalid `a.b`: bad"
        );
        assert_eq!(FieldError::new("[2]", "bad").within("a").field, "a[2]");
    }
}
