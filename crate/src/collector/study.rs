//! The study file passed with `--study FILE`: the few settings the collector needs.
//!
//! ```json
//! {"study_id": "trust-2024", "completion_code": "C1A2B3", "allow_repeats": false}
//! ```
//! Unknown fields are ignored, so the page's full study config can be passed as is; its
//! `"completion": {"code": ...}` is used when `completion_code` is absent (an empty code is none).

use std::collections::BTreeMap;
use std::path::Path;

use serde::Deserialize;

use super::error::ApiError;
use crate::error::deserialize_at;

/// One JSON value, naming the offending field's path; trailing text is an error, not ignored.
fn parse(text: &str) -> Result<Study, String> {
    let de = &mut serde_json::Deserializer::from_str(text);
    let study = deserialize_at(&mut *de, "").map_err(|e| {
        if e.field.is_empty() {
            format!("invalid JSON input: {}", e.reason)
        } else {
            e.message()
        }
    })?;
    de.end()
        .map_err(|e| format!("invalid JSON input: expected one JSON value, then {e}"))?;
    Ok(study)
}

/// One study's collector settings.
#[derive(Clone, Debug, Deserialize)]
pub struct Study {
    /// The id the page sends in `POST /api/v1/sessions`.
    pub study_id: String,
    /// Shown to the participant on completion (a Prolific or SONA completion code).
    #[serde(default)]
    pub completion_code: Option<String>,
    /// Whether a participant id that already has a session may start another one.
    #[serde(default)]
    pub allow_repeats: bool,
    /// The page's study config form of the code: `{"completion": {"code": "..."}}`.
    #[serde(default, skip_serializing)]
    completion: Option<Completion>,
}

#[derive(Clone, Debug, Default, Deserialize)]
struct Completion {
    #[serde(default)]
    code: Option<String>,
}

/// The studies the collector accepts. With none configured it accepts any study id, with no
/// completion code and no repeats.
#[derive(Clone, Debug, Default)]
pub struct Studies {
    by_id: BTreeMap<String, Study>,
}

impl Studies {
    /// Reads each file; an error names the file and the field.
    pub fn load(paths: &[impl AsRef<Path>]) -> Result<Studies, String> {
        let mut by_id = BTreeMap::new();
        for p in paths {
            let p = p.as_ref();
            let text = std::fs::read_to_string(p)
                .map_err(|e| format!("cannot read study file {}: {e}", p.display()))?;
            let mut study: Study =
                parse(&text).map_err(|e| format!("study file {}: {e}", p.display()))?;
            if study.completion_code.is_none() {
                study.completion_code = study.completion.take().and_then(|c| c.code);
            }
            study.completion_code = study.completion_code.filter(|c| !c.is_empty());
            if let Err(e) = super::api::check_study_id(&study.study_id) {
                return Err(format!("study file {}: {}", p.display(), e.error));
            }
            if by_id.insert(study.study_id.clone(), study).is_some() {
                return Err(format!("study file {}: duplicate study_id", p.display()));
            }
        }
        Ok(Studies { by_id })
    }

    /// The settings for `study_id`: 422 naming `study_id` if studies are configured and it is
    /// not one of them.
    pub fn get(&self, study_id: &str) -> Result<Study, ApiError> {
        if self.by_id.is_empty() {
            return Ok(Study {
                study_id: study_id.to_string(),
                completion_code: None,
                allow_repeats: false,
                completion: None,
            });
        }
        self.by_id.get(study_id).cloned().ok_or_else(|| {
            ApiError::field(
                axum::http::StatusCode::UNPROCESSABLE_ENTITY,
                "study_id",
                format!("unknown study {study_id:?}"),
            )
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn load(texts: &[&str]) -> Result<Studies, String> {
        static N: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
        let n = N.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
        let dir =
            std::env::temp_dir().join(format!("trustaware-study-unit-{}-{n}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let paths: Vec<_> = texts
            .iter()
            .enumerate()
            .map(|(i, t)| {
                let p = dir.join(format!("study{i}.json"));
                std::fs::write(&p, t).unwrap();
                p
            })
            .collect();
        let out = Studies::load(&paths);
        let _ = std::fs::remove_dir_all(&dir);
        out
    }

    #[test]
    fn a_study_file_error_names_the_file_and_the_field() {
        let e = load(&[r#"{"study_id": "s", "allow_repeats": "yes"}"#]).unwrap_err();
        assert!(e.starts_with("study file "), "{e}");
        assert!(e.contains("study0.json: invalid `allow_repeats`: "), "{e}");
        let e = load(&[r#"{"study_id": "s"} {"second": 1}"#]).unwrap_err();
        assert!(e.contains("expected one JSON value"), "{e}");
        let e = load(&["not json"]).unwrap_err();
        assert!(e.contains(": invalid JSON input: "), "{e}");
        let e = load(&[r#"{"study_id": "a b"}"#]).unwrap_err();
        assert!(
            e.ends_with("invalid `study_id`: must be 1 to 128 characters of A-Z a-z 0-9 . _ -"),
            "{e}"
        );
        let e = load(&[r#"{"study_id": "s"}"#, r#"{"study_id": "s"}"#]).unwrap_err();
        assert!(e.ends_with("study1.json: duplicate study_id"), "{e}");
    }

    #[test]
    fn the_completion_code_comes_from_either_form_and_unknown_studies_are_refused() {
        let studies = load(&[
            r#"{"study_id": "a", "completion_code": "TOP", "completion": {"code": "NESTED"}}"#,
            r#"{"study_id": "b", "completion": {"code": "NESTED"}, "title": "ignored"}"#,
            r#"{"study_id": "c", "completion_code": ""}"#,
        ])
        .unwrap();
        assert_eq!(
            studies.get("a").unwrap().completion_code.as_deref(),
            Some("TOP")
        );
        assert_eq!(
            studies.get("b").unwrap().completion_code.as_deref(),
            Some("NESTED")
        );
        assert_eq!(
            studies.get("c").unwrap().completion_code,
            None,
            "empty is none"
        );
        let e = studies.get("d").unwrap_err();
        assert_eq!(e.status, axum::http::StatusCode::UNPROCESSABLE_ENTITY);
        assert_eq!(e.field.as_deref(), Some("study_id"));
        // With no study files, any study id is accepted, without code or repeats.
        let open = Studies::default().get("anything").unwrap();
        assert_eq!((open.completion_code, open.allow_repeats), (None, false));
    }
}
