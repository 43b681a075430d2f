//! The browser suite of the analysis module (the `analysis` feature, web/pkg-analysis), in
//! headless Chromium (`wasm-pack test --headless --chrome crate --test browser_analysis
//! --features analysis`): a sweep run in chunks gives the native numbers
//! (`tests/fixtures/seeded-sweep.json`), and a power analysis run in ranges of replications and
//! merged writes `trustaware power`'s CSV byte for byte (`tests/fixtures/power-small.csv`).
#![cfg(all(target_arch = "wasm32", feature = "analysis"))]

use serde_json::{Value, json};
use trustaware::wasm_analysis::{PowerPlan, Simulation};
use wasm_bindgen_test::*;

wasm_bindgen_test_configure!(run_in_browser);

#[path = "../support/js_values.rs"]
mod js_values;
use js_values::{js, message, rs};

#[path = "../support/json_compare.rs"]
mod json_compare;
use json_compare::assert_same as close;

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
    // The native numbers: tests/native/stability.rs::seeded_sweep_is_pinned runs this spec.
    let native: Value =
        serde_json::from_str(include_str!("../fixtures/seeded-sweep.json")).unwrap();
    close("sweep", &all, &native);
    assert_eq!(all[0], first[0]);
    assert_eq!(all[3], rest[2]);
    assert_eq!(all[0]["sims"], json!(3));
    assert!(message(sim.run_cells(3, 9).err().unwrap()).contains("range"));
    let mut bad = spec.clone();
    bad["human_health_weights"] = json!([]);
    assert!(message(Simulation::new(js(&bad)).err().unwrap()).contains("human_health_weights"));
}

const STUDY: &str = include_str!("../../web/studies/default.json");

/// `trustaware power --study web/studies/default.json --participants 6,9 --replications 4
/// --seed 2 --format csv` is tests/fixtures/power-small.csv; the plan run in two uneven ranges,
/// merged in the other order, writes it byte for byte; a range twice or a bad grid is refused.
#[wasm_bindgen_test]
fn power_plan_in_ranges_writes_the_clis_csv() {
    let options = json!({
        "participants": "6,9", "replications": 4, "alpha": 0.05, "targets": [0.8, 0.9],
        "seed": 2, "health_weight": "uniform", "preference_noise": 0.05, "null": null
    });
    let mut plan = PowerPlan::new(STUDY, js(&options)).unwrap();
    assert!(plan.csv().is_err(), "nothing counted yet");
    let late = plan.run_replications(1, 4).unwrap();
    let early = plan.run_replications(0, 1).unwrap();
    assert_eq!(late.len(), 2 * 16);
    plan.add(1, 4, &late).unwrap();
    assert!(message(plan.add(3, 4, &early).err().unwrap()).contains("counted already"));
    plan.add(0, 1, &early).unwrap();
    assert_eq!(plan.done(), 4);
    assert_eq!(
        plan.csv().unwrap(),
        include_str!("../fixtures/power-small.csv")
    );
    let mut bad = options.clone();
    bad["participants"] = json!("2:1:4");
    let e = PowerPlan::new(STUDY, js(&bad)).err().unwrap();
    assert!(message(e).contains("participants"));
}
