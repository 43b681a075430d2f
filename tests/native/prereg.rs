//! `trustaware prereg`: the draft's numbers are the tools' own. Its power table is what
//! `trustaware power` gives for the command the draft prints (run here, its JSON compared row
//! by row), its hash is the config's, its completion rule names every instrument the page
//! asks, its hypotheses are the config's; bad input exits 2 naming the flag or the entry.

use serde_json::Value;

use crate::support::run;

const STUDY: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../web/studies/default.json");

/// The cells of the draft's section-7 table row of `hypothesis`.
fn row<'a>(draft: &'a str, hypothesis: &str) -> Vec<&'a str> {
    let line = draft
        .lines()
        .find(|l| l.starts_with(&format!("| `{hypothesis}` |")))
        .unwrap_or_else(|| panic!("no row for {hypothesis}:\n{draft}"));
    line.trim_matches('|').split('|').map(str::trim).collect()
}

#[test]
fn the_drafts_numbers_are_what_power_gives_for_its_command() {
    let flags = [
        "--participants",
        "9",
        "--grid",
        "6,12",
        "--replications",
        "30",
        "--seed",
        "4",
    ];
    let (code, draft, err) = run(&[&["prereg", "--study", STUDY], &flags[..]].concat(), "");
    assert_eq!(code, 0, "{err}");
    for q in 1..=9 {
        assert!(
            draft.contains(&format!("\n## {q}. ")),
            "question {q}:\n{draft}"
        );
    }
    // The command the draft quotes, run with JSON out.
    let command = draft
        .lines()
        .find(|l| l.starts_with("trustaware power "))
        .expect("the power command");
    assert!(
        command.contains("--participants 6,9,12 --replications 30"),
        "{command}"
    );
    let args: Vec<&str> = command.split_whitespace().skip(1).collect();
    let (code, json, err) = run(&[&args[..], &["--format", "json", "--quiet"]].concat(), "");
    assert_eq!(code, 0, "{err}");
    let v: Value = serde_json::from_str(&json).unwrap();
    let estimate = &v["estimate"];
    let at = estimate["participants"]
        .as_array()
        .unwrap()
        .iter()
        .position(|n| n == 9)
        .unwrap();
    let hypotheses = estimate["hypotheses"].as_array().unwrap();
    assert_eq!(hypotheses.len(), 14, "the paper's");
    let mut simulated = 0;
    for h in hypotheses {
        let name = h["hypothesis"].as_str().unwrap();
        let cells = row(&draft, name);
        if h["test"].is_null() {
            assert_eq!(cells[1], "not simulated", "{name}");
            continue;
        }
        simulated += 1;
        let measure = estimate["measures"]
            .as_array()
            .unwrap()
            .iter()
            .find(|m| m["measure"] == h["measure"])
            .unwrap();
        let test = measure["tests"]
            .as_array()
            .unwrap()
            .iter()
            .find(|t| t["test"] == h["test"])
            .unwrap();
        let p = &test["power"][at];
        let f = |v: &Value, d: usize| format!("{:.d$}", v.as_f64().unwrap());
        assert_eq!(
            cells[1],
            format!("{} +- {}", f(&p["power"], 3), f(&p["mc_se"], 3)),
            "{name}"
        );
        assert_eq!(cells[2], f(&p["sign_errors"], 3), "{name}");
        let e = &h["effect"];
        assert_eq!(
            cells[3],
            format!(
                "{} ({} to {})",
                f(&e["effect_size"], 2),
                f(&e["effect_size_low"], 2),
                f(&e["effect_size_high"], 2)
            ),
            "{name}"
        );
        let smallest = &h["smallest_n"][0]["participants"];
        let want = if !h["in_direction"].as_bool().unwrap() {
            "runs the other way".to_string()
        } else if smallest.is_null() {
            "not reached by N = 12".to_string()
        } else {
            smallest.to_string()
        };
        assert_eq!(cells[4], want, "{name}");
    }
    assert_eq!(simulated, 8);
    // The config's hash, the planned N, the completion rule with every instrument.
    let text = std::fs::read_to_string(STUDY).unwrap();
    assert!(draft.contains(&trustaware::collector::sha256(&text)));
    assert!(
        draft.contains("\n9 participants who complete the study"),
        "{draft}"
    );
    for instrument in [
        "demographics",
        "propensity_to_trust",
        "personality",
        "decision_style",
        "muir_trust",
        "reliance_intentions",
        "nasa_tlx",
    ] {
        assert!(draft.contains(&format!("`{instrument}`")), "{instrument}");
    }
}

#[test]
fn a_study_with_its_own_hypotheses_preregisters_those_and_bad_input_is_refused() {
    let dir = std::env::temp_dir().join(format!("trustaware-prereg-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut config: Value = serde_json::from_str(&std::fs::read_to_string(STUDY).unwrap()).unwrap();
    config["hypotheses"] = serde_json::json!(["agreements: adaptive > non-adaptive"]);
    let own = dir.join("own.json");
    std::fs::write(&own, config.to_string()).unwrap();
    let quick = ["--grid", "6", "--participants", "6", "--replications", "5"];
    let (code, draft, err) = run(
        &[&["prereg", "--study", own.to_str().unwrap()], &quick[..]].concat(),
        "",
    );
    assert_eq!(code, 0, "{err}");
    assert!(draft.contains("- H1. `agreements` is higher with the adaptive learner than with the non-adaptive learner"), "{draft}");
    assert!(!draft.contains("- H2."), "{draft}");
    config["hypotheses"] = serde_json::json!(["agreements: adaptive > adaptive"]);
    let bad = dir.join("bad.json");
    std::fs::write(&bad, config.to_string()).unwrap();
    let (code, out, err) = run(
        &[&["prereg", "--study", bad.to_str().unwrap()], &quick[..]].concat(),
        "",
    );
    assert_eq!(code, 2, "{err}");
    assert!(out.is_empty());
    assert!(
        err.contains("hypotheses[0]") && err.contains("with itself"),
        "{err}"
    );
    for (args, needle) in [
        (&["--grid", "2"][..], "--grid"),
        (&["--participants", "2"][..], "--participants"),
        (&["--replications", "0"][..], "--replications"),
        (&["--target", "1.5"][..], "--target"),
    ] {
        let (code, out, err) = run(&[&["prereg", "--study", STUDY], args].concat(), "");
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(out.is_empty(), "{args:?}");
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}
