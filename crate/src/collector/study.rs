//! The study file passed with `--study FILE`: the collector's own, server-side settings.
//!
//! ```json
//! {"study_id": "trust-2024", "completion_code": "C1A2B3", "allow_repeats": false,
//!  "allow_simulation": false, "pilot_completion_code": null,
//!  "page_config": "../../web/studies/default.json",
//!  "completion_rule": {"mission_summaries": 3,
//!                      "questionnaires": ["demographics", "propensity_to_trust"],
//!                      "per_mission_questionnaires": ["muir_trust", "nasa_tlx"]}}
//! ```
//!
//! It is the one place a collector study's completion code lives. It must not be a file the
//! static site serves (the collector refuses a study file under `--web`), and it is not the
//! page's public config: that one is refused here by name, and a page config it points to
//! (`page_config`) must not carry a `completion.code` of its own. Unknown fields are errors, so
//! a misspelt setting never falls back to its default silently.
//!
//! The completion rule is what `/complete` checks before it gives the code, and what makes a
//! completed session count for the Latin-square balance: `completion_rule` if given, else
//! derived from `page_config` (3 mission summaries, one questionnaire record per pre-study
//! instrument and one per post-mission instrument and mission), else 3 mission summaries.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Deserialize;
use serde_json::Value;

use super::error::ApiError;
use crate::error::deserialize_at;
use crate::record::Instrument;

/// Keys only the page's public config has: a study file holding them is that config.
const PAGE_CONFIG_KEYS: [&str; 4] = ["endpoint", "consent", "completion", "mission"];

/// One JSON value, naming the offending field's path; trailing text is an error, not ignored.
fn parse_json(text: &str) -> Result<Value, String> {
    let de = &mut serde_json::Deserializer::from_str(text);
    let value = Value::deserialize(&mut *de).map_err(|e| format!("invalid JSON input: {e}"))?;
    de.end()
        .map_err(|e| format!("invalid JSON input: expected one JSON value, then {e}"))?;
    Ok(value)
}

fn parse(text: &str) -> Result<StudyFile, String> {
    let value = parse_json(text)?;
    if let Some(key) = PAGE_CONFIG_KEYS.iter().find(|k| value.get(**k).is_some()) {
        return Err(format!(
            "this is the page's public study config (it has `{key}`), which the static site \
             serves to anyone: give the collector its own study file, outside the site \
             (docs/collector.md, e.g. crate/studies/default.json)"
        ));
    }
    deserialize_at(&value, "").map_err(|e| {
        if e.field.is_empty() {
            format!("invalid JSON input: {}", e.reason)
        } else {
            e.message()
        }
    })
}

/// The file as written.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct StudyFile {
    study_id: String,
    #[serde(default)]
    completion_code: Option<String>,
    #[serde(default)]
    allow_repeats: bool,
    #[serde(default)]
    allow_simulation: bool,
    #[serde(default)]
    pilot_completion_code: Option<String>,
    #[serde(default)]
    page_config: Option<PathBuf>,
    #[serde(default)]
    completion_rule: Option<CompletionRule>,
}

/// What a session's stored records must hold before `/complete` gives the code.
#[derive(Clone, Debug, PartialEq, Eq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CompletionRule {
    /// A `mission_summary` for each mission `0..mission_summaries`.
    #[serde(default = "three")]
    pub mission_summaries: u32,
    /// A `questionnaire` record of each of these instruments (once, any mission).
    #[serde(default)]
    pub questionnaires: Vec<Instrument>,
    /// A `questionnaire` record of each of these instruments for each mission
    /// `0..mission_summaries`.
    #[serde(default)]
    pub per_mission_questionnaires: Vec<Instrument>,
    /// Per instrument name, the ids of its required items (the page config's items without
    /// `required: false`): a record of the instrument counts only with each of them answered.
    /// Taken from `page_config`, never written in the study file.
    #[serde(skip)]
    pub required_items: BTreeMap<String, Vec<String>>,
}

fn three() -> u32 {
    3
}

impl Default for CompletionRule {
    /// The three missions' summaries, nothing else.
    fn default() -> Self {
        CompletionRule {
            mission_summaries: 3,
            questionnaires: Vec::new(),
            per_mission_questionnaires: Vec::new(),
            required_items: BTreeMap::new(),
        }
    }
}

/// The parts of the page's config the default rule and the code check read.
#[derive(Deserialize)]
struct PageConfig {
    #[serde(default)]
    endpoint: Option<PageEndpoint>,
    #[serde(default)]
    completion: Option<PageCompletion>,
    #[serde(default)]
    demographics: Option<PageQuestionnaire>,
    #[serde(default)]
    pre_questionnaires: Vec<PageQuestionnaire>,
    #[serde(default)]
    post_mission_questionnaires: Vec<PageQuestionnaire>,
    #[serde(default)]
    mission: Option<crate::study::MissionSettings>,
    #[serde(default)]
    practice: Option<crate::study::PracticeSettings>,
    #[serde(default)]
    agent: Option<crate::study::AgentSettings>,
    #[serde(default)]
    conditions: Option<PageConditions>,
    /// The study's directional hypotheses ([`crate::hypothesis`]), checked at start-up so a
    /// study does not go live with one `power` and `prereg` would refuse.
    #[serde(default)]
    hypotheses: Option<Vec<String>>,
}

impl PageConfig {
    /// The missions the page would play, checked as the page checks them (`None` when the
    /// page config has none of them, as a test's minimal one may not).
    fn missions(&self) -> Result<Option<crate::study::StudyMissions>, String> {
        match (&self.mission, &self.practice, &self.agent) {
            (None, None, None) => Ok(None),
            (Some(mission), Some(practice), Some(agent)) => {
                let m = crate::study::StudyMissions {
                    mission: mission.clone(),
                    practice: practice.clone(),
                    agent: agent.clone(),
                };
                m.validate()
                    .map_err(|e| format!("invalid {}", e.message()))?;
                Ok(Some(m))
            }
            _ => Err("needs all of mission, practice and agent, or none".into()),
        }
    }
}

#[derive(Deserialize)]
struct PageEndpoint {
    #[serde(rename = "type")]
    kind: String,
}

#[derive(Deserialize)]
struct PageCompletion {
    #[serde(default)]
    code: Option<String>,
}

#[derive(Deserialize)]
struct PageQuestionnaire {
    instrument: Instrument,
    #[serde(default)]
    items: Vec<PageItem>,
}

#[derive(Deserialize)]
struct PageItem {
    id: String,
    /// Items are required unless they say `false` (as the page reads them).
    #[serde(default)]
    required: Option<bool>,
}

/// The page config's `conditions`: with `counterbalance: "fixed"` every participant plays
/// `strategies` in that order (the page ignores the collector's row).
#[derive(Deserialize)]
struct PageConditions {
    #[serde(default)]
    strategies: Option<Vec<crate::strategy::Strategy>>,
    #[serde(default)]
    counterbalance: Option<String>,
}

impl CompletionRule {
    /// The rule `serve` applies to a study whose server file sets none: the one the page config
    /// `text`'s flow satisfies (every mission's summary, the demographics and each pre-study questionnaire
    /// once, each post-mission questionnaire after every mission); the error says what is wrong
    /// with the config.
    pub fn of_page_config(text: &str) -> Result<CompletionRule, String> {
        let page: PageConfig = parse_json(text)
            .and_then(|v| deserialize_at(&v, "").map_err(|e| format!("invalid {}", e.message())))?;
        Ok(CompletionRule::from_page(&page))
    }

    /// The rule in words: what a session must hold to count as complete.
    pub fn describe(&self) -> String {
        let mut parts = vec![format!(
            "a mission summary of each of its {} missions",
            self.mission_summaries
        )];
        if !self.questionnaires.is_empty() {
            parts.push(format!(
                "the answers of {} (once)",
                self.questionnaires
                    .iter()
                    .map(|i| format!("`{}`", i.name()))
                    .collect::<Vec<_>>()
                    .join(", ")
            ));
        }
        if !self.per_mission_questionnaires.is_empty() {
            parts.push(format!(
                "the answers of {} after every mission",
                self.per_mission_questionnaires
                    .iter()
                    .map(|i| format!("`{}`", i.name()))
                    .collect::<Vec<_>>()
                    .join(", ")
            ));
        }
        parts.join(", and ")
    }

    /// The rule the page's flow satisfies: every mission's summary, the demographics and each
    /// pre-study questionnaire once, each post-mission questionnaire after every mission.
    fn from_page(page: &PageConfig) -> CompletionRule {
        CompletionRule {
            required_items: required_items(page),
            mission_summaries: 3,
            questionnaires: page
                .demographics
                .iter()
                .chain(&page.pre_questionnaires)
                .map(|q| q.instrument)
                .collect(),
            per_mission_questionnaires: page
                .post_mission_questionnaires
                .iter()
                .map(|q| q.instrument)
                .collect(),
        }
    }

    /// What the stored records (`(kind, data)`) lack, in words; empty when the rule is met. A
    /// questionnaire record counts only with every required item answered (not `null`).
    pub fn missing<'a>(
        &self,
        records: impl IntoIterator<Item = (&'a str, &'a str)>,
    ) -> Vec<String> {
        let mut summaries = std::collections::BTreeSet::new();
        let mut answered = std::collections::BTreeSet::new();
        let mut partial: BTreeMap<(String, Option<u64>), Vec<String>> = BTreeMap::new();
        for (kind, data) in records {
            let Ok(v) = serde_json::from_str::<Value>(data) else {
                continue;
            };
            let mission = v.get("mission").and_then(Value::as_u64);
            match kind {
                "mission_summary" => {
                    if let Some(m) = mission {
                        summaries.insert(m);
                    }
                }
                "questionnaire" => {
                    if let Some(i) = v.get("instrument").and_then(Value::as_str) {
                        let unanswered = self.unanswered(i, &v);
                        if unanswered.is_empty() {
                            answered.insert((i.to_string(), mission));
                        } else {
                            partial.insert((i.to_string(), mission), unanswered);
                        }
                    }
                }
                _ => {}
            }
        }
        let name = |i: &Instrument| {
            serde_json::to_value(i)
                .ok()
                .and_then(|v| v.as_str().map(str::to_string))
                .unwrap_or_default()
        };
        let mut missing = Vec::new();
        for m in 0..u64::from(self.mission_summaries) {
            if !summaries.contains(&m) {
                missing.push(format!("mission_summary of mission {m}"));
            }
        }
        let items = |key: &(String, Option<u64>)| {
            partial
                .get(key)
                .map(|ids| format!(" (required items unanswered: {})", ids.join(", ")))
                .unwrap_or_default()
        };
        for i in &self.questionnaires {
            let i = name(i);
            if !answered.iter().any(|(a, _)| *a == i) {
                let key = partial
                    .keys()
                    .find(|(a, _)| *a == i)
                    .cloned()
                    .unwrap_or((i.clone(), None));
                missing.push(format!("questionnaire {i}{}", items(&key)));
            }
        }
        for m in 0..u64::from(self.mission_summaries) {
            for i in &self.per_mission_questionnaires {
                let i = name(i);
                let key = (i.clone(), Some(m));
                if !answered.contains(&key) {
                    missing.push(format!("questionnaire {i} of mission {m}{}", items(&key)));
                }
            }
        }
        missing
    }

    /// The required items of instrument `instrument` that the record `v` leaves unanswered.
    fn unanswered(&self, instrument: &str, v: &Value) -> Vec<String> {
        let Some(required) = self.required_items.get(instrument) else {
            return Vec::new();
        };
        let items = v.get("items").and_then(Value::as_array);
        required
            .iter()
            .filter(|id| {
                !items.is_some_and(|items| {
                    items.iter().any(|it| {
                        it.get("id").and_then(Value::as_str) == Some(id.as_str())
                            && it.get("value").is_some_and(|x| !x.is_null())
                    })
                })
            })
            .cloned()
            .collect()
    }
}

/// Per instrument name, its required items' ids in the page config (demographics, pre-study
/// and post-mission questionnaires).
fn required_items(page: &PageConfig) -> BTreeMap<String, Vec<String>> {
    let mut out: BTreeMap<String, Vec<String>> = BTreeMap::new();
    for q in page
        .demographics
        .iter()
        .chain(&page.pre_questionnaires)
        .chain(&page.post_mission_questionnaires)
    {
        let ids: Vec<String> = q
            .items
            .iter()
            .filter(|i| i.required != Some(false))
            .map(|i| i.id.clone())
            .collect();
        if !ids.is_empty() {
            out.entry(q.instrument.name().to_string())
                .or_default()
                .extend(ids);
        }
    }
    out
}

/// One study's collector settings.
#[derive(Clone, Debug)]
pub struct Study {
    /// Given by `/complete` once the completion rule is met (a Prolific or SONA completion
    /// code); never to a simulated or pilot session.
    pub completion_code: Option<String>,
    /// Whether a participant id that already has a session may start another participation.
    pub allow_repeats: bool,
    /// Whether simulated sessions (`participant.simulated`) are accepted (a pilot setting).
    pub allow_simulation: bool,
    /// Given to a simulated (pilot) session that meets the rule instead of the live code, so a
    /// pilot sees the whole end of the study; none by default.
    pub pilot_completion_code: Option<String>,
    /// What `/complete` checks.
    pub rule: CompletionRule,
    /// `sha256:<hex>` of the page config file's text, the hash the study page sends as
    /// `config_hash` when it loaded that file; none without a `page_config`.
    pub page_config_hash: Option<String>,
    /// What in the page config's missions works against the design
    /// ([`crate::study::StudyMissions::warnings`]), told at start.
    pub design_warnings: Vec<crate::study::StudyWarning>,
    /// The page config's missions, practice and agent: what `/complete` replays a session's
    /// missions on ([`super::replay`]) and what the session's seeds are drawn for. `None`
    /// without a `page_config` that has them: such a study's sessions are not replayed.
    pub missions: Option<crate::study::StudyMissions>,
    /// The page config's strategies when it fixes their order (`conditions.counterbalance`
    /// `fixed`): every session plays them so, whatever its Latin-square row.
    pub fixed_order: Option<[crate::strategy::Strategy; 3]>,
}

impl Study {
    /// The settings of a study no file configures.
    fn open() -> Study {
        Study {
            completion_code: None,
            allow_repeats: false,
            allow_simulation: false,
            pilot_completion_code: None,
            rule: CompletionRule::default(),
            page_config_hash: None,
            design_warnings: Vec::new(),
            missions: None,
            fixed_order: None,
        }
    }
}

/// The studies the collector accepts. With none configured it accepts any study id, with no
/// completion code, no repeats, no simulation and the default completion rule.
#[derive(Clone, Debug, Default)]
pub struct Studies {
    by_id: BTreeMap<String, Study>,
}

/// `sha256:<hex>` of `text`, as the study page writes its config's hash (and as the database
/// keeps a session token, `db`).
pub fn sha256(text: &str) -> String {
    use sha2::Digest;
    let digest = sha2::Sha256::digest(text.as_bytes());
    let hex: String = digest.iter().map(|b| format!("{b:02x}")).collect();
    format!("sha256:{hex}")
}

/// `p` made absolute and free of `..` where it exists (else as given).
fn canonical(p: &Path) -> PathBuf {
    std::fs::canonicalize(p).unwrap_or_else(|_| p.to_path_buf())
}

impl Studies {
    /// Reads each file; an error names the file and the field. A study file inside `web` (the
    /// directory the collector serves) is refused: anyone could download its code.
    pub fn load(paths: &[impl AsRef<Path>], web: &Path) -> Result<Studies, String> {
        let web = canonical(web);
        let mut by_id = BTreeMap::new();
        for p in paths {
            let p = p.as_ref();
            let at = |e: String| format!("study file {}: {e}", p.display());
            let text = std::fs::read_to_string(p)
                .map_err(|e| format!("cannot read study file {}: {e}", p.display()))?;
            if web.is_dir() && canonical(p).starts_with(&web) {
                return Err(at(format!(
                    "is inside the served site {}, so anyone could download it and its \
                     completion code; keep it outside (e.g. crate/studies/)",
                    web.display()
                )));
            }
            let file = parse(&text).map_err(at)?;
            if let Err(e) = super::api::check_study_id(&file.study_id) {
                return Err(at(e.error));
            }
            let page = match &file.page_config {
                None => None,
                Some(rel) => {
                    let path = p.parent().unwrap_or(Path::new("")).join(rel);
                    let text = std::fs::read_to_string(&path).map_err(|e| {
                        at(format!("page_config {}: cannot read: {e}", path.display()))
                    })?;
                    let page: PageConfig = parse_json(&text)
                        .and_then(|v| {
                            deserialize_at(&v, "").map_err(|e| format!("invalid {}", e.message()))
                        })
                        .map_err(|e| at(format!("page_config {}: {e}", path.display())))?;
                    Some((path, page, sha256(&text)))
                }
            };
            if let Some((path, page, _)) = &page
                && let Some(h) = &page.hypotheses
            {
                crate::hypothesis::parse_list("hypotheses", h).map_err(|e| {
                    at(format!(
                        "page_config {}: invalid {}",
                        path.display(),
                        e.message()
                    ))
                })?;
            }
            let design_warnings = match &page {
                Some((path, page, _)) => page
                    .missions()
                    .map_err(|e| at(format!("page_config {}: {e}", path.display())))?
                    .map(|m| m.warnings())
                    .unwrap_or_default(),
                None => Vec::new(),
            };
            if let Some((path, page, _)) = &page {
                let collector = page.endpoint.as_ref().is_none_or(|e| e.kind == "collector");
                let code = page.completion.as_ref().and_then(|c| c.code.as_deref());
                if collector && code.is_some_and(|c| !c.is_empty()) {
                    return Err(at(format!(
                        "page_config {} sets completion.code, which the static site serves to \
                         anyone; a collector study's code belongs only in this file's \
                         completion_code (set the page's to \"\")",
                        path.display()
                    )));
                }
            }
            let rule = match (file.completion_rule, &page) {
                (Some(rule), Some((_, page, _))) => CompletionRule {
                    required_items: required_items(page),
                    ..rule
                },
                (Some(rule), None) => rule,
                (None, Some((_, page, _))) => CompletionRule::from_page(page),
                (None, None) => CompletionRule::default(),
            };
            let missions = match &page {
                Some((path, page, _)) => page
                    .missions()
                    .map_err(|e| at(format!("page_config {}: {e}", path.display())))?,
                None => None,
            };
            let fixed_order = page.as_ref().and_then(|(_, p, _)| {
                let c = p.conditions.as_ref()?;
                if c.counterbalance.as_deref() != Some("fixed") {
                    return None;
                }
                <[crate::strategy::Strategy; 3]>::try_from(c.strategies.clone()?).ok()
            });
            let study = Study {
                completion_code: file.completion_code.filter(|c| !c.is_empty()),
                allow_repeats: file.allow_repeats,
                allow_simulation: file.allow_simulation,
                pilot_completion_code: file.pilot_completion_code.filter(|c| !c.is_empty()),
                rule,
                page_config_hash: page.map(|(_, _, hash)| hash),
                design_warnings,
                missions,
                fixed_order,
            };
            if by_id.insert(file.study_id, study).is_some() {
                return Err(at("duplicate study_id".into()));
            }
        }
        Ok(Studies { by_id })
    }

    /// The settings for `study_id`: 422 naming `study_id` if studies are configured and it is
    /// not one of them.
    pub fn get(&self, study_id: &str) -> Result<Study, ApiError> {
        if self.by_id.is_empty() {
            return Ok(Study::open());
        }
        self.by_id.get(study_id).cloned().ok_or_else(|| {
            ApiError::field(
                axum::http::StatusCode::UNPROCESSABLE_ENTITY,
                "study_id",
                format!("unknown study {study_id:?}"),
            )
        })
    }

    /// What to tell the operator at start: each live study (simulation off) whose file gives
    /// no completion code, so a paid platform's participants would finish with nothing to
    /// enter.
    /// Also each design warning of a study's page config (a decision scale set apart from the
    /// score's), naming the field.
    pub fn warnings(&self) -> Vec<String> {
        let codes = self
            .by_id
            .iter()
            .filter(|(_, s)| s.completion_code.is_none() && !s.allow_simulation)
            .map(|(id, _)| {
                format!(
                    "study {id:?} gives no completion code (completion_code is empty in its \
                     study file): participants who finish get none, so a platform that pays \
                     per code (Prolific, MTurk, SONA) needs a redirect in the page config"
                )
            });
        let design = self.by_id.iter().flat_map(|(id, s)| {
            s.design_warnings
                .iter()
                .map(move |w| format!("study {id:?}: page_config {}: {}", w.field, w.message))
        });
        let unverified = self
            .by_id
            .iter()
            .filter(|(_, s)| s.completion_code.is_some() && s.missions.is_none())
            .map(|(id, _)| {
                format!(
                    "study {id:?} gives a completion code but has no page_config with its \
                     missions: /complete cannot replay its sessions, so any records that meet \
                     the completion rule earn the code (docs/collector.md, \"The replay\")"
                )
            });
        codes.chain(design).chain(unverified).collect()
    }

    /// The study ids of the study files.
    pub fn ids(&self) -> impl Iterator<Item = String> + '_ {
        self.by_id.keys().cloned()
    }

    /// The completion rule of `study_id` (the default for a study no file configures).
    pub fn rule(&self, study_id: &str) -> CompletionRule {
        self.by_id
            .get(study_id)
            .map(|s| s.rule.clone())
            .unwrap_or_default()
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn a_page_config_s_design_is_checked_at_start() {
        let dir = std::env::temp_dir().join(format!("ta-study-design-{}", std::process::id()));
        std::fs::create_dir_all(dir.join("web")).unwrap();
        let shipped: serde_json::Value =
            serde_json::from_str(include_str!("../../../web/studies/default.json")).unwrap();
        let write = |name: &str, page: &serde_json::Value| {
            std::fs::write(dir.join(format!("{name}.page.json")), page.to_string()).unwrap();
            let p = dir.join(format!("{name}.json"));
            std::fs::write(
                &p,
                format!(
                    r#"{{"study_id": "{name}", "completion_code": "C", "page_config": "{name}.page.json"}}"#
                ),
            )
            .unwrap();
            p
        };
        // The shipped default: one scale, nothing to say.
        let ok = write("shipped", &shipped);
        let studies = super::Studies::load(&[&ok], &dir.join("web")).unwrap();
        assert!(studies.warnings().is_empty(), "{:?}", studies.warnings());
        // The agent on another scale than the score: said, with both break-even weights.
        let mut apart = shipped.clone();
        apart["agent"]["costs"] = serde_json::json!({"health": 15, "time": 5});
        let file = write("apart", &apart);
        let w = super::Studies::load(&[&file], &dir.join("web"))
            .unwrap()
            .warnings();
        assert_eq!(w.len(), 1, "{w:?}");
        assert!(
            w[0].contains("\"apart\"") && w[0].contains("agent.costs") && w[0].contains("at 0.25"),
            "{w:?}"
        );
        // A mission the engine refuses: no start, the field named.
        let mut bad = shipped;
        bad["mission"]["health_loss"] = serde_json::json!(-5);
        let file = write("bad", &bad);
        let e = super::Studies::load(&[&file], &dir.join("web")).unwrap_err();
        assert!(e.contains("mission.health_loss"), "{e}");
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn a_live_study_without_a_code_is_warned_about_and_a_pilot_or_coded_one_is_not() {
        let dir = std::env::temp_dir().join(format!("ta-study-warn-{}", std::process::id()));
        std::fs::create_dir_all(dir.join("web")).unwrap();
        let write = |name: &str, text: &str| {
            let p = dir.join(name);
            std::fs::write(&p, text).unwrap();
            p
        };
        let files = [
            write("a.json", r#"{"study_id": "live-nocode"}"#),
            write(
                "b.json",
                r#"{"study_id": "live-code", "completion_code": "C1"}"#,
            ),
            write(
                "c.json",
                r#"{"study_id": "pilot", "allow_simulation": true}"#,
            ),
        ];
        let studies = super::Studies::load(&files, &dir.join("web")).unwrap();
        let w = studies.warnings();
        assert_eq!(w.len(), 2, "{w:?}");
        assert!(w[0].contains("\"live-nocode\""), "{w:?}");
        // A code without the missions to replay: said, since made-up records would earn it.
        assert!(
            w[1].contains("\"live-code\"") && w[1].contains("cannot replay"),
            "{w:?}"
        );
        let _ = std::fs::remove_dir_all(&dir);
    }

    use super::*;

    /// Writes `texts` as study0.json, study1.json, ... (and `extra` files by name) into a fresh
    /// directory beside an empty `web/`, and loads the study files.
    fn load_with(texts: &[&str], extra: &[(&str, &str)]) -> Result<Studies, String> {
        static N: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
        let n = N.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
        let dir =
            std::env::temp_dir().join(format!("trustaware-study-unit-{}-{n}", std::process::id()));
        std::fs::create_dir_all(dir.join("web")).unwrap();
        for (name, text) in extra {
            let p = dir.join(name);
            std::fs::create_dir_all(p.parent().unwrap()).unwrap();
            std::fs::write(p, text).unwrap();
        }
        let paths: Vec<_> = texts
            .iter()
            .enumerate()
            .map(|(i, t)| {
                let p = dir.join(format!("study{i}.json"));
                std::fs::write(&p, t).unwrap();
                p
            })
            .collect();
        let out = Studies::load(&paths, &dir.join("web"));
        let _ = std::fs::remove_dir_all(&dir);
        out
    }

    fn load(texts: &[&str]) -> Result<Studies, String> {
        load_with(texts, &[])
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
        let e = load(&[r#"{"study_id": "s", "completion_kode": "X"}"#]).unwrap_err();
        assert!(
            e.contains("completion_kode"),
            "a misspelt key is an error: {e}"
        );
        let e = load(&[r#"{"study_id": "s", "completion_rule": {"questionnaires": ["iq"]}}"#])
            .unwrap_err();
        assert!(e.contains("completion_rule.questionnaires"), "{e}");
    }

    #[test]
    fn the_page_config_is_refused_as_a_study_file() {
        // What scripts/serve used to pass: the public config, `completion.code` and all.
        let e = load(&[r#"{"study_id": "s", "completion": {"code": "FREE"}, "title": "t"}"#])
            .unwrap_err();
        assert!(e.contains("the page's public study config"), "{e}");
    }

    #[test]
    fn a_study_file_inside_the_served_site_is_refused() {
        let dir = std::env::temp_dir().join(format!("trustaware-study-web-{}", std::process::id()));
        std::fs::create_dir_all(dir.join("web/studies")).unwrap();
        let p = dir.join("web/studies/server.json");
        std::fs::write(&p, r#"{"study_id": "s", "completion_code": "C"}"#).unwrap();
        let e = Studies::load(&[&p], &dir.join("web")).unwrap_err();
        let _ = std::fs::remove_dir_all(&dir);
        assert!(e.contains("is inside the served site"), "{e}");
    }

    #[test]
    fn one_code_only_the_page_config_may_not_hold_one_for_a_collector_study() {
        let page = |code: &str, endpoint: &str| {
            format!(
                r#"{{"endpoint": {{"type": "{endpoint}"}}, "completion": {{"code": "{code}"}},
                    "demographics": {{"instrument": "demographics"}},
                    "pre_questionnaires": [{{"instrument": "personality"}}],
                    "post_mission_questionnaires": [{{"instrument": "nasa_tlx"}}]}}"#
            )
        };
        let study =
            r#"{"study_id": "s", "completion_code": "SERVER", "page_config": "web/p.json"}"#;
        let e = load_with(&[study], &[("web/p.json", &page("PAGE", "collector"))]).unwrap_err();
        assert!(e.contains("sets completion.code"), "{e}");
        // An empty page code is none; the rule then follows the page's questionnaires.
        let studies = load_with(&[study], &[("web/p.json", &page("", "collector"))]).unwrap();
        let s = studies.get("s").unwrap();
        assert_eq!(s.completion_code.as_deref(), Some("SERVER"));
        assert_eq!(
            s.rule,
            CompletionRule {
                mission_summaries: 3,
                questionnaires: vec![Instrument::Demographics, Instrument::Personality],
                per_mission_questionnaires: vec![Instrument::NasaTlx],
                ..Default::default()
            }
        );
        // A page that ends with a download or DataPipe shows its own code: not a conflict.
        assert!(load_with(&[study], &[("web/p.json", &page("PAGE", "datapipe"))]).is_ok());
    }

    #[test]
    fn settings_default_to_no_code_no_repeats_no_simulation_and_three_summaries() {
        let studies = load(&[
            r#"{"study_id": "a", "completion_code": "TOP", "allow_simulation": true}"#,
            r#"{"study_id": "c", "completion_code": ""}"#,
        ])
        .unwrap();
        let a = studies.get("a").unwrap();
        assert_eq!(a.completion_code.as_deref(), Some("TOP"));
        assert!(a.allow_simulation && !a.allow_repeats);
        assert_eq!(a.rule, CompletionRule::default());
        assert_eq!(
            studies.get("c").unwrap().completion_code,
            None,
            "empty is none"
        );
        let e = studies.get("d").unwrap_err();
        assert_eq!(e.status, axum::http::StatusCode::UNPROCESSABLE_ENTITY);
        assert_eq!(e.field.as_deref(), Some("study_id"));
        let open = Studies::default().get("anything").unwrap();
        assert_eq!(
            (
                open.completion_code,
                open.allow_repeats,
                open.allow_simulation
            ),
            (None, false, false)
        );
    }

    #[test]
    fn the_rule_names_what_is_missing() {
        let rule = CompletionRule {
            mission_summaries: 2,
            questionnaires: vec![Instrument::Demographics],
            per_mission_questionnaires: vec![Instrument::MuirTrust],
            ..Default::default()
        };
        let records = [
            ("mission_summary", r#"{"mission": 0}"#),
            (
                "questionnaire",
                r#"{"instrument": "muir_trust", "mission": 1}"#,
            ),
            ("trial", r#"{"mission": 1}"#),
        ];
        assert_eq!(
            rule.missing(records),
            [
                "mission_summary of mission 1",
                "questionnaire demographics",
                "questionnaire muir_trust of mission 0",
            ]
        );
        let done = [
            ("mission_summary", r#"{"mission": 0}"#),
            ("mission_summary", r#"{"mission": 1}"#),
            ("questionnaire", r#"{"instrument": "demographics"}"#),
            (
                "questionnaire",
                r#"{"instrument": "muir_trust", "mission": 0}"#,
            ),
            (
                "questionnaire",
                r#"{"instrument": "muir_trust", "mission": 1}"#,
            ),
        ];
        assert!(rule.missing(done).is_empty());
    }
}
