//! The browser suite: the wasm module through its real JS-facing API, in headless Chromium
//! (`wasm-pack test --headless --chrome crate --test browser`). It checks that a seeded
//! mission gives the same numbers as the native build (`tests/fixtures/seeded-mission.json`,
//! pinned by the native test `stability::seeded_mission_trace_is_pinned`), that the agent
//! handle reproduces it step by step and survives snapshot/restore through JSON, and that bad
//! input reaches JS as an `Error` naming the problem.
#![cfg(target_arch = "wasm32")]

use js_sys::{JSON, Reflect};
use serde_json::{Value, json};
use trustaware::wasm::{
    Agent, SimulatedHuman, Simulation, generate_sites_js, random_seed, simulate_mission_js,
};
use wasm_bindgen::JsValue;
use wasm_bindgen_test::*;

wasm_bindgen_test_configure!(run_in_browser);

const FIXTURE: &str = include_str!("../fixtures/seeded-mission.json");

/// A serde_json value as the JS object a page would pass.
fn js(v: &Value) -> JsValue {
    JSON::parse(&v.to_string()).unwrap()
}

/// Wasm and native agree bit for bit: every number in the core goes through `libm` (see
/// `crate::special`; rand_distr too, since nothing in the workspace turns on num-traits' `std`),
/// which is the same code on both platforms. So the comparison is exact.
#[path = "../support/json_compare.rs"]
mod json_compare;
use json_compare::assert_same as close;

/// A JS value back as serde_json, through `JSON.stringify` as a page would store it.
fn rs(v: &JsValue) -> Value {
    serde_json::from_str(&String::from(JSON::stringify(v).unwrap())).unwrap()
}

fn message(e: JsValue) -> String {
    Reflect::get(&e, &"message".into())
        .unwrap()
        .as_string()
        .unwrap()
}

fn pinned_spec() -> Value {
    // The same scenario as tests/native/stability.rs::pinned_spec.
    json!({
        "agent": {"strategy": "adaptive", "num_sites": 40, "robot_health_weight": 0.5, "threat_prior": 0.575},
        "human_health_weight": 0.8,
        "schedule": {"kind": "fixed", "count": 23}
    })
}

#[wasm_bindgen_test]
fn seeded_mission_matches_the_native_build() {
    let trace = simulate_mission_js(js(&pinned_spec()), 42.0).unwrap();
    let pinned: Value = serde_json::from_str(FIXTURE).unwrap();
    close("trace", &rs(&trace), &pinned);
}

/// Replays the pinned trace through the Agent handle: same recommendations, Q-values and
/// beliefs at every site, with a snapshot -> JSON -> restore in the middle.
#[wasm_bindgen_test]
fn agent_handle_reproduces_the_trace_across_a_restore() {
    let pinned: Value = serde_json::from_str(FIXTURE).unwrap();
    let config = pinned_spec()["agent"].clone();
    let mut agent = Agent::new(js(&config)).unwrap();
    agent
        .rate(pinned["initial_rating"].as_f64().unwrap())
        .unwrap();
    for (i, trial) in pinned["trials"].as_array().unwrap().iter().enumerate() {
        if i == 17 {
            let stored = String::from(JSON::stringify(&agent.snapshot().unwrap()).unwrap());
            agent = Agent::restore(JSON::parse(&stored).unwrap()).unwrap();
        }
        assert_eq!(agent.site(), i);
        let rec = rs(&agent
            .recommend(trial["threat_level"].as_f64().unwrap())
            .unwrap());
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
    assert!(message(Agent::restore(js(&json!({"site": 3}))).err().unwrap()).contains("snapshot"));
    // A tampered snapshot is refused, naming what does not add up.
    let mut snap = rs(&agent.snapshot().unwrap());
    snap["successes"] = json!(7);
    let e = message(Agent::restore(js(&snap)).err().unwrap());
    assert!(e.contains("snapshot") && e.contains("successes"), "{e}");
    assert!(
        message(
            generate_sites_js(js(&json!({"kind": "fixed", "count": 41})), 40, 1.0)
                .err()
                .unwrap()
        )
        .contains("41")
    );
    assert!(
        message(
            generate_sites_js(js(&json!({"kind": "fixed", "count": 4})), 40, -1.0)
                .err()
                .unwrap()
        )
        .contains("seed")
    );
}

#[wasm_bindgen_test]
fn sites_and_humans_are_seeded() {
    let schedule = js(&json!({"kind": "fixed", "count": 23}));
    let a = rs(&generate_sites_js(schedule.clone(), 40, 7.0).unwrap());
    let b = rs(&generate_sites_js(schedule.clone(), 40, 7.0).unwrap());
    let c = rs(&generate_sites_js(schedule, 40, 8.0).unwrap());
    assert_eq!(a, b);
    assert_ne!(a, c);
    assert_eq!(
        a.as_array()
            .unwrap()
            .iter()
            .filter(|s| s["threat"] == json!(true))
            .count(),
        23
    );
    let seed = random_seed().unwrap();
    assert!((0.0..9_007_199_254_740_992.0).contains(&seed) && seed.fract() == 0.0);
    let mut h1 =
        SimulatedHuman::new(0.7, JsValue::UNDEFINED, None, JsValue::UNDEFINED, 5.0).unwrap();
    let mut h2 =
        SimulatedHuman::new(0.7, JsValue::UNDEFINED, None, JsValue::UNDEFINED, 5.0).unwrap();
    assert_eq!(rs(&h1.params().unwrap()), rs(&h2.params().unwrap()));
    for _ in 0..10 {
        assert_eq!(h1.choose(0.8, 1).unwrap(), h2.choose(0.8, 1).unwrap());
        assert_eq!(h1.rate(), h2.rate());
    }
    assert!(
        SimulatedHuman::new(
            0.7,
            JsValue::UNDEFINED,
            Some("sceptic".into()),
            JsValue::UNDEFINED,
            5.0
        )
        .is_err()
    );
    // A snapshot through JSON continues with exactly the draws the original makes.
    h1.experience(1, true, 0.8).unwrap();
    let stored = String::from(JSON::stringify(&h1.snapshot().unwrap()).unwrap());
    let mut h3 = SimulatedHuman::restore(JSON::parse(&stored).unwrap()).unwrap();
    assert_eq!(h3.trust(), h1.trust());
    for _ in 0..10 {
        assert_eq!(h3.choose(0.3, 0).unwrap(), h1.choose(0.3, 0).unwrap());
        assert_eq!(h3.rate(), h1.rate());
    }
    let mut bad = rs(&h1.snapshot().unwrap());
    bad["seed"] = json!([1, 2, 3]);
    assert!(message(SimulatedHuman::restore(js(&bad)).err().unwrap()).contains("seed"));
    let mut bad = rs(&h1.snapshot().unwrap());
    bad["human"]["health_weight"] = json!(3.0);
    assert!(message(SimulatedHuman::restore(js(&bad)).err().unwrap()).contains("health_weight"));
}

#[wasm_bindgen_test]
fn simulation_runs_in_chunks_with_the_native_numbers() {
    let spec = json!({
        "strategies": ["non-adaptive", "adaptive"], "threat_levels": [0.7],
        "robot_health_weights": [0.5], "human_health_weights": [0.2, 0.9],
        "sims": 3, "num_sites": 12, "seed": 11,
        "agent": {"strategy": "adaptive", "num_sites": 12, "robot_health_weight": 0.5, "threat_prior": 0.5}
    });
    let sim = Simulation::new(js(&spec)).unwrap();
    assert_eq!(sim.num_cells(), 4);
    assert_eq!(sim.total_missions(), 12);
    let first = rs(&sim.run_cells(0, 1).unwrap());
    let rest = rs(&sim.run_cells(1, 4).unwrap());
    let all = rs(&sim.run_cells(0, 4).unwrap());
    assert_eq!(all[0], first[0]);
    assert_eq!(all[3], rest[2]);
    assert_eq!(all[0]["sims"], json!(3));
    assert!(message(sim.run_cells(3, 9).err().unwrap()).contains("range"));
    let mut bad = spec.clone();
    bad["human_health_weights"] = json!([]);
    assert!(message(Simulation::new(js(&bad)).err().unwrap()).contains("human_health_weights"));
}
