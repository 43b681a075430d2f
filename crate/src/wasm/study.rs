//! The user study's side of the wasm boundary: the study's design, its missions and the
//! mission engine that `web/app/mission-player.js` drives for the study page and the jsPsych
//! plugin. Nothing here computes: it converts.
//!
//! ```js
//! const study = new Study({ mission: c.mission, practice: c.practice, agent: c.agent });
//! const m = study.mission(0, 'adaptive', study.seed(0, randomSeed()));
//! m.begin(0.6, 0.5);                       // reported preference, initial trust rating
//! let view = m.decide();                   // { phase: 'deciding', reading, recommendation, ... }
//! view = m.choose(1, decidingMs, responseTimeMs);  // { phase: 'rating', outcome, ... }
//! const trial = m.rate(0.7);               // the TrialRecord of the site
//! localStorage.mission = JSON.stringify(m.snapshot());  // later: study.restore(JSON.parse(...))
//! ```

use super::{field_error, from_js, into_error, seed, to_js};
use crate::mission::{Mission as CoreMission, MissionError, MissionSnapshot};
use crate::reward::Action;
use crate::strategy::Strategy;
use crate::study::{MissionSlot, StudyDesign, StudyMissions, fallback_order};
use wasm_bindgen::prelude::*;

fn mission_error(e: MissionError) -> JsValue {
    match e {
        MissionError::Input(f) => field_error(f, ""),
        other => into_error(other),
    }
}

fn action(value: u8) -> Result<Action, JsValue> {
    Action::from_index(value)
        .ok_or_else(|| super::js_error("action", &format!("action must be 0 or 1, got {value}")))
}

fn strategy(name: &str) -> Result<Strategy, JsValue> {
    Strategy::from_name(name).ok_or_else(|| {
        super::js_error(
            "strategy",
            &format!("unknown strategy {name:?}: must be non-learner, non-adaptive or adaptive"),
        )
    })
}

/// `"practice"` or a mission position 0, 1, 2.
pub(super) fn slot(value: &JsValue) -> Result<MissionSlot, JsValue> {
    if value.as_string().as_deref() == Some("practice") {
        return Ok(MissionSlot::Practice);
    }
    match value.as_f64() {
        Some(p) if (0.0..3.0).contains(&p) && p.fract() == 0.0 => {
            Ok(MissionSlot::Position(p as u32))
        }
        _ => Err(super::js_error(
            "mission",
            "the mission must be \"practice\" or a position 0, 1 or 2",
        )),
    }
}

/// The study's design: `{strategies, latin_square}` (the strategy names and the three
/// counterbalanced mission orders), the same the collector assigns.
#[wasm_bindgen(js_name = studyDesign, unchecked_return_type = "StudyDesign")]
pub fn study_design() -> Result<JsValue, JsValue> {
    to_js(&StudyDesign::get())
}

/// The mission order of a participant no endpoint assigned one: a Latin-square row from their
/// id.
#[wasm_bindgen(js_name = fallbackOrder, unchecked_return_type = "[Strategy, Strategy, Strategy]")]
pub fn fallback_order_js(participant_id: &str) -> Result<JsValue, JsValue> {
    to_js(&fallback_order(participant_id))
}

/// A study's missions, from its config's `{mission, practice, agent}`; throws an `Error` whose
/// `field` names the bad config field (`mission.num_sites`, `agent.kappa`).
#[wasm_bindgen]
pub struct Study {
    inner: StudyMissions,
}

#[wasm_bindgen]
impl Study {
    /// Checks and keeps the settings.
    #[wasm_bindgen(constructor)]
    pub fn new(
        #[wasm_bindgen(unchecked_param_type = "StudyMissions")] settings: JsValue,
    ) -> Result<Study, JsValue> {
        let inner: StudyMissions = from_js("study config", settings)?;
        inner.validate().map_err(|e| field_error(e, ""))?;
        Ok(Study { inner })
    }

    /// The settings (for the simulated participant's costs).
    pub(super) fn missions(&self) -> &StudyMissions {
        &self.inner
    }

    /// The seed of mission `slot` (`"practice"` or 0-2): the study's, or `fresh`.
    pub fn seed(&self, slot_value: JsValue, fresh: f64) -> Result<f64, JsValue> {
        Ok(self.inner.seed(slot(&slot_value)?, seed(fresh)?) as f64)
    }

    /// The numbers the instructions state (`Briefing`): the settings and what follows from
    /// them (every site's searches with and without the robot, the deciding time to spare, a
    /// worked score), for the page's text placeholders.
    #[wasm_bindgen(unchecked_return_type = "Briefing")]
    pub fn briefing(&self) -> Result<JsValue, JsValue> {
        to_js(&self.inner.briefing())
    }

    /// What in the valid settings works against the study (`StudyWarning[]`: a field and a
    /// sentence), for the researcher's "Not ready to go live" list: a decision scale set apart
    /// from the score's, each break-even weight named.
    #[wasm_bindgen(unchecked_return_type = "StudyWarning[]")]
    pub fn warnings(&self) -> Result<JsValue, JsValue> {
        to_js(&self.inner.warnings())
    }

    /// A new mission `slot` (`"practice"` or 0-2) with `strategy` over the sites of `seed`.
    pub fn mission(
        &self,
        slot_value: JsValue,
        strategy_name: &str,
        seed_value: f64,
    ) -> Result<Mission, JsValue> {
        let inner = self
            .inner
            .mission(
                slot(&slot_value)?,
                strategy(strategy_name)?,
                seed(seed_value)?,
            )
            .map_err(|e| field_error(e, ""))?;
        Ok(Mission { inner })
    }

    /// The mission a `snapshot()` was taken of, made again and its log replayed: bit for bit
    /// the same; a log the rules refuse throws naming the step (`log[3].rating`).
    pub fn restore(
        &self,
        #[wasm_bindgen(unchecked_param_type = "MissionSnapshot")] snapshot: JsValue,
    ) -> Result<Mission, JsValue> {
        let snap: MissionSnapshot = from_js("mission snapshot", snapshot)?;
        let inner = self.inner.restore(&snap).map_err(|e| field_error(e, ""))?;
        Ok(Mission { inner })
    }
}

/// One mission: the engine of `trustaware::mission::Mission`.
#[wasm_bindgen]
pub struct Mission {
    inner: CoreMission,
}

#[wasm_bindgen]
impl Mission {
    /// Starts it with the reported preference and the initial trust rating (both in [0, 1],
    /// `undefined` for the practice); returns the `mission_start` event's data.
    #[wasm_bindgen(unchecked_return_type = "MissionStart")]
    pub fn begin(
        &mut self,
        reported_health_weight: Option<f64>,
        initial_trust_rating: Option<f64>,
    ) -> Result<JsValue, JsValue> {
        let start = self
            .inner
            .begin(reported_health_weight, initial_trust_rating)
            .map_err(mission_error)?;
        to_js(&start)
    }

    /// The `mission_start` event's data.
    #[wasm_bindgen(js_name = startRecord, unchecked_return_type = "MissionStart")]
    pub fn start_record(&self) -> Result<JsValue, JsValue> {
        to_js(&self.inner.start_record())
    }

    /// The next site's recommendation (idempotent while deciding); the view.
    #[wasm_bindgen(unchecked_return_type = "MissionView")]
    pub fn decide(&mut self) -> Result<JsValue, JsValue> {
        let view = self.inner.decide().map_err(mission_error)?;
        to_js(&view)
    }

    /// The participant chose `action` (0 or 1) after deciding for `deciding_ms` mission
    /// milliseconds, `response_time_ms` after the recommendation appeared; the view.
    #[wasm_bindgen(unchecked_return_type = "MissionView")]
    pub fn choose(
        &mut self,
        action_value: u8,
        deciding_ms: f64,
        response_time_ms: Option<f64>,
    ) -> Result<JsValue, JsValue> {
        let view = self
            .inner
            .choose(action(action_value)?, deciding_ms, response_time_ms)
            .map_err(mission_error)?;
        to_js(&view)
    }

    /// The clock ran out while deciding; the view.
    #[wasm_bindgen(js_name = timeOut, unchecked_return_type = "MissionView")]
    pub fn time_out(&mut self) -> Result<JsValue, JsValue> {
        let view = self.inner.time_out().map_err(mission_error)?;
        to_js(&view)
    }

    /// The trust rating after the search, in [0, 1]; returns the site's `TrialRecord`.
    #[wasm_bindgen(unchecked_return_type = "TrialRecord")]
    pub fn rate(&mut self, rating: f64) -> Result<JsValue, JsValue> {
        let trial = self.inner.rate(rating).map_err(mission_error)?;
        to_js(&trial)
    }

    /// The sites played so far (`SiteDone[]`), to draw the map after a reload.
    #[wasm_bindgen(unchecked_return_type = "SiteDone[]")]
    pub fn history(&self) -> Result<JsValue, JsValue> {
        to_js(&self.inner.history())
    }

    /// What to show now (`MissionView`).
    #[wasm_bindgen(unchecked_return_type = "MissionView")]
    pub fn view(&self) -> Result<JsValue, JsValue> {
        to_js(&self.inner.view())
    }

    /// Seconds left on the clock after deciding for `deciding_ms` (`undefined` without a
    /// limit).
    #[wasm_bindgen(js_name = timeLeft)]
    pub fn time_left(&self, deciding_ms: f64) -> Option<f64> {
        self.inner.time_left_s(deciding_ms)
    }

    /// The `MissionSummary` record, once the mission has ended.
    #[wasm_bindgen(unchecked_return_type = "MissionSummary")]
    pub fn summary(&self) -> Result<JsValue, JsValue> {
        let summary = self.inner.summary().map_err(mission_error)?;
        to_js(&summary)
    }

    /// The agent's configuration in this mission (`AgentConfig`): the study's agent settings
    /// with the strategy, the mission's length and its threat prior.
    #[wasm_bindgen(js_name = agentConfig, unchecked_return_type = "AgentConfig")]
    pub fn agent_config(&self) -> Result<JsValue, JsValue> {
        to_js(self.inner.agent().config())
    }

    /// Which mission, its seed and its log (`MissionSnapshot`), a plain JSON-safe object for
    /// `Study.restore`.
    #[wasm_bindgen(unchecked_return_type = "MissionSnapshot")]
    pub fn snapshot(&self) -> Result<JsValue, JsValue> {
        to_js(&self.inner.snapshot())
    }
}
