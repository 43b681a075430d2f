//! The browser suite: the wasm module through its real JS-facing API, in headless Chromium
//! (`wasm-pack test --headless --chrome crate --test browser`). It checks that the agent handle
//! reproduces a seeded native mission step by step (`tests/fixtures/seeded-mission.json`,
//! pinned by `stability::seeded_mission_trace_is_pinned`), that a study's mission played through
//! the `Study`, `Mission` and `SimulatedHuman` handles gives the native records bit for bit and
//! survives snapshot/restore through JSON (`tests/fixtures/seeded-study-mission.json`), and that
//! bad input reaches JS as an `Error` naming the problem (its `field` property the path). The
//! analysis module's handles (the sweeps, the power analysis) have their suite in analysis.rs.
#![cfg(all(target_arch = "wasm32", not(feature = "analysis")))]

use js_sys::{JSON, Reflect};
use serde_json::{Value, json};
use trustaware::wasm::{Agent, SimulatedHuman, Study, random_seed};
use wasm_bindgen::JsValue;
use wasm_bindgen_test::*;

wasm_bindgen_test_configure!(run_in_browser);

const FIXTURE: &str = include_str!("../fixtures/seeded-mission.json");

/// Wasm and native agree bit for bit: every number in the core goes through `libm` (see
/// `crate::special`; rand_distr too, since nothing in the workspace turns on num-traits' `std`),
/// which is the same code on both platforms. So the comparison is exact.
#[path = "../support/js_values.rs"]
mod js_values;
use js_values::{js, message, rs};

#[path = "../support/json_compare.rs"]
mod json_compare;
use json_compare::assert_same as close;

fn pinned_spec() -> Value {
    // The same scenario as tests/native/stability.rs::pinned_spec.
    json!({
        "agent": {"strategy": "adaptive", "num_sites": 40, "robot_health_weight": 0.5, "threat_prior": 0.575},
        "human_health_weight": 0.8,
        "schedule": {"kind": "fixed", "count": 23}
    })
}

/// Replays the pinned native trace through the Agent handle: same recommendations, Q-values and
/// beliefs at every site, bit for bit.
#[wasm_bindgen_test]
fn agent_handle_reproduces_the_native_trace() {
    let pinned: Value = serde_json::from_str(FIXTURE).unwrap();
    let config = pinned_spec()["agent"].clone();
    let mut agent = Agent::new(js(&config)).unwrap();
    agent
        .rate(pinned["initial_rating"].as_f64().unwrap())
        .unwrap();
    for (i, trial) in pinned["trials"].as_array().unwrap().iter().enumerate() {
        assert_eq!(agent.site(), i);
        let rec = rs(&agent.recommend(trial["reading"].as_f64().unwrap()).unwrap());
        assert_eq!(rec["recommendation"], trial["recommendation"], "site {i}");
        close(&format!("site {i} q"), &rec["q"], &trial["agent"]["q"]);
        close(
            &format!("site {i} beliefs"),
            &rec["beliefs"],
            &trial["agent"],
        );
        let outcome = json!({"action": trial["action"], "threat": trial["threat"]});
        let seen = rs(&agent
            .observe(js(&outcome), trial["trust_rating"].as_f64())
            .unwrap());
        assert_eq!(seen["followed"], trial["followed"], "site {i}");
        assert_eq!(seen["fit"]["converged"], Value::Bool(true), "site {i}");
    }
    assert_eq!(agent.site(), 40);
    let err = agent.recommend(0.5).err().map(message).unwrap();
    assert!(err.contains("mission is over"), "{err}");
}

#[wasm_bindgen_test]
fn bad_input_throws_errors_that_name_the_problem() {
    let bad = [
        (
            json!({"strategy": "adaptive", "robot_health_weight": 0.5, "threat_prior": 0.5}),
            "num_sites",
        ),
        (
            json!({"strategy": "greedy", "num_sites": 40, "robot_health_weight": 0.5, "threat_prior": 0.5}),
            "strategy",
        ),
        (
            json!({"strategy": "adaptive", "num_sites": 40, "robot_health_weight": 1.5, "threat_prior": 0.5}),
            "robot_health_weight",
        ),
        (
            json!({"strategy": "adaptive", "num_sites": 40, "robot_health_weight": 0.5, "threat_prior": 0.5, "costs": {"health": "a lot", "time": 1}}),
            "costs.health",
        ),
        (
            json!({"strategy": "adaptive", "num_sites": 40, "robot_health_weight": 0.5, "threat_prior": 0.5, "colour": 3}),
            "colour",
        ),
    ];
    for (config, field) in bad {
        let e = match Agent::new(js(&config)) {
            Ok(_) => panic!("config {config} was accepted"),
            Err(e) => message(e),
        };
        assert!(e.contains(field), "`{e}` should name `{field}`");
    }
    let mut agent = Agent::new(js(&pinned_spec()["agent"])).unwrap();
    assert!(message(agent.recommend(1.5).err().unwrap()).contains("reading"));
    assert!(
        message(
            agent
                .observe(js(&json!({"action": 1, "threat": true})), None)
                .err()
                .unwrap()
        )
        .contains("no recommendation")
    );
    agent.recommend(0.5).unwrap();
    let e = message(
        agent
            .observe(js(&json!({"action": 2, "threat": true})), None)
            .err()
            .unwrap(),
    );
    assert!(e.contains("action"), "{e}");
    let e = message(
        agent
            .observe(js(&json!({"action": 1, "threat": true})), Some(1.3))
            .err()
            .unwrap(),
    );
    assert!(e.contains("rating"), "{e}");
    // A study's settings: the error is an Error whose `field` is the study config's path.
    let settings = json!({
        "mission": {"num_sites": 40, "threats_per_mission": 41},
        "practice": {"num_sites": 0, "threats": 0, "seed": 1, "strategy": "adaptive"},
        "agent": {"robot_health_weight": 0.5}
    });
    let e = Study::new(js(&settings)).err().unwrap();
    assert_eq!(
        Reflect::get(&e, &"field".into())
            .unwrap()
            .as_string()
            .unwrap(),
        "mission.threats_per_mission"
    );
    assert!(message(e).contains("41"));
    let mut settings = settings;
    settings["mission"]["threats_per_mission"] = json!(4);
    settings["agent"]["kapa"] = json!(1);
    let e = Study::new(js(&settings)).err().unwrap();
    assert_eq!(
        Reflect::get(&e, &"field".into())
            .unwrap()
            .as_string()
            .unwrap(),
        "agent.kapa"
    );
    settings["agent"] = json!({"robot_health_weight": 0.5});
    let study = Study::new(js(&settings)).unwrap();
    assert!(
        message(
            study
                .mission(JsValue::from(0), "adaptive", -1.0)
                .err()
                .unwrap()
        )
        .contains("seed")
    );
    assert!(
        message(
            study
                .mission(JsValue::from(3), "adaptive", 1.0)
                .err()
                .unwrap()
        )
        .contains("position")
    );
}

#[wasm_bindgen_test]
fn sites_and_humans_are_seeded() {
    let seed = random_seed().unwrap();
    assert!((0.0..9_007_199_254_740_992.0).contains(&seed) && seed.fract() == 0.0);
    // One person per seed: the same theta and weight in every mission, the same draws for
    // the same mission, reports within the noise of the weight; a bad mission is refused.
    let study = Study::new(js(&json!({
        "mission": {"num_sites": 5, "threats_per_mission": 2},
        "practice": {"num_sites": 1, "threats": 1, "seed": 1, "strategy": "non-learner"},
        "agent": {"robot_health_weight": 0.7}
    })))
    .unwrap();
    let mut h1 = SimulatedHuman::new(&study, 5.0, JsValue::from(0), None, None).unwrap();
    let mut h2 = SimulatedHuman::new(&study, 5.0, JsValue::from(0), None, None).unwrap();
    let practice = SimulatedHuman::new(&study, 5.0, JsValue::from("practice"), None, None).unwrap();
    assert_eq!(rs(&h1.params().unwrap()), rs(&practice.params().unwrap()));
    assert_eq!(h1.health_weight(), practice.health_weight());
    for _ in 0..10 {
        assert_eq!(h1.choose(0.8, 1).unwrap(), h2.choose(0.8, 1).unwrap());
        assert_eq!(h1.rate(), h2.rate());
    }
    for k in 0..3 {
        let v = SimulatedHuman::reported_preference(5.0, k).unwrap();
        assert!((v / 100.0 - h1.health_weight()).abs() <= 0.055, "{v}");
    }
    assert_ne!(
        SimulatedHuman::mission_seed(5.0, 0).unwrap(),
        SimulatedHuman::mission_seed(5.0, 1).unwrap()
    );
    assert!(SimulatedHuman::reported_preference(5.0, 3).is_err());
    assert!(SimulatedHuman::new(&study, 5.0, JsValue::from(3), None, None).is_err());
    assert!(SimulatedHuman::new(&study, -1.0, JsValue::from(0), None, None).is_err());
    // A snapshot through JSON continues with exactly the draws the original makes.
    h1.experience(1, true, 0.8).unwrap();
    let stored = String::from(JSON::stringify(&h1.snapshot().unwrap()).unwrap());
    let mut h3 = SimulatedHuman::restore(JSON::parse(&stored).unwrap()).unwrap();
    assert_eq!(h3.trust(), h1.trust());
    for _ in 0..10 {
        assert_eq!(h3.choose(0.3, 0).unwrap(), h1.choose(0.3, 0).unwrap());
        assert_eq!(h3.rate(), h1.rate());
    }
    // Its snapshot is 25 numbers: the human's 11 parts, then the generator's words.
    let mut bad = rs(&h1.snapshot().unwrap());
    bad.as_array_mut().unwrap().truncate(20);
    assert!(message(SimulatedHuman::restore(js(&bad)).err().unwrap()).contains("25 numbers"));
    let mut bad = rs(&h1.snapshot().unwrap());
    bad[6] = json!(3.0);
    assert!(message(SimulatedHuman::restore(js(&bad)).err().unwrap()).contains("health_weight"));
    let mut bad = rs(&h1.snapshot().unwrap());
    bad[12] = json!(0.5);
    assert!(message(SimulatedHuman::restore(js(&bad)).err().unwrap()).contains("32-bit word"));
    // The next mission's human carries trust from the one before as the memory says (the
    // pilot's rule, trustaware::trust::TrustParams::carried); the first mission never does; a
    // memory outside [0, 1] is refused naming it.
    let mut first = SimulatedHuman::new(&study, 5.0, JsValue::from(0), None, Some(1.0)).unwrap();
    for threat in [true, false, true] {
        first.experience(0, threat, 0.8).unwrap();
    }
    let ended = first.trust();
    let fresh = SimulatedHuman::new(&study, 5.0, JsValue::from(1), None, Some(1.0)).unwrap();
    assert_ne!(ended, fresh.trust());
    let second =
        SimulatedHuman::new(&study, 5.0, JsValue::from(1), Some(first), Some(1.0)).unwrap();
    assert_eq!(second.trust(), ended, "memory 1 keeps all");
    let mut again = SimulatedHuman::new(&study, 5.0, JsValue::from(0), None, Some(1.0)).unwrap();
    again.experience(0, true, 0.8).unwrap();
    let restart =
        SimulatedHuman::new(&study, 5.0, JsValue::from(0), Some(again), Some(1.0)).unwrap();
    assert_eq!(
        restart.trust(),
        fresh.trust(),
        "the first mission starts afresh"
    );
    assert_eq!(
        SimulatedHuman::default_trust_memory(),
        trustaware::sim::TRUST_MEMORY
    );
    let err = SimulatedHuman::new(&study, 5.0, JsValue::from(1), None, Some(1.5))
        .err()
        .unwrap();
    assert!(message(err).contains("trust_memory"));
}

const STUDY_FIXTURE: &str = include_str!("../fixtures/seeded-study-mission.json");

fn get(v: &JsValue, key: &str) -> JsValue {
    Reflect::get(v, &key.into()).unwrap()
}

/// The mission engine and the simulated person in the browser give the native records bit for
/// bit: the pinned study mission of `tests/native/stability.rs::seeded_study_mission_is_pinned`
/// (the simulated participant of seed 11 in its second mission), played through the
/// wasm `Study`, `Mission` and `SimulatedHuman` handles in the order web/app/simulate.js and
/// web/app/flow.js call them (response time, choice, outcome, rating), restored from its
/// snapshot halfway.
#[wasm_bindgen_test]
fn study_mission_matches_the_native_build() {
    let pinned: Value = serde_json::from_str(STUDY_FIXTURE).unwrap();
    let settings = json!({
        "mission": {"num_sites": 40, "threats_per_mission": 23, "time_limit_s": 1500,
                    "initial_health": 100, "health_loss": 5, "search_time_s": 20, "rarv_deploy_s": 15},
        "practice": {"num_sites": 3, "threats": 2, "seed": 20240601, "strategy": "non-learner"},
        "agent": {"robot_health_weight": 0.7, "costs": {"health": 10, "time": 10}}
    });
    let study = Study::new(js(&settings)).unwrap();
    let mut human = SimulatedHuman::new(&study, 11.0, JsValue::from(1), None, None).unwrap();
    let reported = SimulatedHuman::reported_preference(11.0, 1).unwrap() / 100.0;
    let initial = human.rate();
    let mut mission = study.mission(JsValue::from(1), "adaptive", 7.0).unwrap();
    mission.begin(Some(reported), Some(initial)).unwrap();
    let mut trials = vec![];
    loop {
        if trials.len() == 20 {
            let stored = String::from(JSON::stringify(&mission.snapshot().unwrap()).unwrap());
            mission = study.restore(JSON::parse(&stored).unwrap()).unwrap();
        }
        let view = mission.decide().unwrap();
        if get(&view, "phase").as_string().unwrap() == "ended" {
            break;
        }
        let reading = get(&view, "reading").as_f64().unwrap();
        let rec = get(&view, "recommendation").as_f64().unwrap() as u8;
        let rt = human.response_time_ms();
        let action = human.choose(reading, rec).unwrap();
        let view = mission.choose(action, rt, Some(rt)).unwrap();
        if get(&view, "phase").as_string().unwrap() == "ended" {
            break;
        }
        let threat = get(&get(&view, "outcome"), "threat").as_bool().unwrap();
        human.experience(rec, threat, reading).unwrap();
        trials.push(rs(&mission.rate(human.rate()).unwrap()));
        if get(&mission.view().unwrap(), "phase").as_string().unwrap() == "ended" {
            break;
        }
    }
    let got = json!({
        "reported_preference": reported,
        "initial_rating": initial,
        "trials": trials,
        "summary": rs(&mission.summary().unwrap()),
    });
    close("study mission", &got, &pinned);
    // A snapshot the rules refuse names the step.
    let mut snap = rs(&mission.snapshot().unwrap());
    snap["log"][3]["rate"]["rating"] = json!(7);
    let e = study.restore(js(&snap)).err().unwrap();
    assert_eq!(get(&e, "field").as_string().unwrap(), "log[3].rating");
}

/// `Study.briefing()` through the JS API: the numbers the page fills the instructions with, as
/// the native `StudyMissions::briefing` computes them (hand-checked in `study::tests`), and a
/// bad `mission.hidden_tab` refused naming the field.
#[wasm_bindgen_test]
fn briefing_reaches_js_with_the_native_numbers() {
    let settings = json!({
        "mission": {"num_sites": 10, "threats_per_mission": 4, "time_limit_s": 600, "search_time_s": 30, "rarv_deploy_s": 30,
                    "initial_health": 80, "health_loss": 20, "hidden_tab": "run"},
        "practice": {"num_sites": 2, "threats": 1, "seed": 1, "strategy": "adaptive"},
        "agent": {"robot_health_weight": 0.5}
    });
    let study = Study::new(js(&settings)).unwrap();
    let b = rs(&study.briefing().unwrap());
    let native: trustaware::study::StudyMissions =
        serde_json::from_value(settings.clone()).unwrap();
    close(
        "briefing",
        &b,
        &serde_json::to_value(native.briefing()).unwrap(),
    );
    let num = |k: &str| b[k].as_f64().unwrap();
    assert_eq!(num("all_sites_with_rarv_s"), 600.0);
    assert_eq!(num("spare_per_site_without_rarv_s"), 30.0);
    assert_eq!(num("example_score"), 35.0);
    assert_eq!(b["hidden_tab"], json!("run"));
    let mut bad = settings;
    bad["mission"]["hidden_tab"] = json!("stop");
    let e = Study::new(js(&bad)).err().unwrap();
    assert_eq!(
        Reflect::get(&e, &"field".into())
            .unwrap()
            .as_string()
            .unwrap(),
        "mission.hidden_tab"
    );
}
