//! `trustaware pilot` as a user runs it: its export goes through `trustaware analyze`
//! unchanged, the seed fixes the file whatever the number of threads, and bad input exits 2
//! naming the problem.

use crate::support::run;
use serde_json::Value;

const STUDY: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../web/studies/default.json");

fn pilot(args: &[&str]) -> (i32, String, String) {
    let study = if args.contains(&"--study") {
        &[][..]
    } else {
        &["--study", STUDY][..]
    };
    run(&[&["pilot"], study, args].concat(), "")
}

/// The issue's command: 24 participants, seed 7, analyzed with `--include-simulated`: all 24
/// analyzed with the three strategies; without the flag they are all skipped as simulated.
#[test]
fn a_pilot_export_is_analyzed_unchanged() {
    let (code, out, err) = pilot(&["--participants", "24", "--seed", "7"]);
    assert_eq!(code, 0, "{err}");
    let export: Value = serde_json::from_str(&out).unwrap();
    let sessions = export["sessions"].as_array().unwrap();
    assert_eq!(sessions.len(), 24);
    assert!(
        sessions
            .iter()
            .all(|s| s["participant"]["simulated"] == true)
    );
    let (code, report, err) = run(
        &["analyze", "-", "--format", "json", "--include-simulated"],
        &out,
    );
    assert_eq!(code, 0, "{err}");
    let v: Value = serde_json::from_str(&report).unwrap();
    assert_eq!(v["participants"], 24);
    assert_eq!(v["excluded_missing_strategy"], 0);
    for m in v["measures"].as_array().unwrap() {
        assert_eq!(m["n"], 24, "{}", m["measure"]);
        let names: Vec<&str> = m["descriptives"]
            .as_array()
            .unwrap()
            .iter()
            .map(|d| d["strategy"].as_str().unwrap())
            .collect();
        assert_eq!(names, ["non-learner", "non-adaptive", "adaptive"]);
    }
    let (code, report, err) = run(&["analyze", "-", "--format", "json"], &out);
    assert_eq!(code, 0, "{err}");
    let v: Value = serde_json::from_str(&report).unwrap();
    assert_eq!(v["skipped_sessions"]["simulated"], 24);
}

/// The same seed gives the same bytes on one thread and on two; another seed another file.
#[test]
fn the_seed_fixes_the_file_whatever_the_threads() {
    let one = pilot(&["--participants", "5", "--seed", "11", "--threads", "1"]);
    let two = pilot(&["--participants", "5", "--seed", "11", "--threads", "2"]);
    assert_eq!((one.0, two.0), (0, 0), "{} {}", one.2, two.2);
    assert!(one.1 == two.1, "the files differ between 1 and 2 threads");
    let other = pilot(&["--participants", "5", "--seed", "12", "--threads", "2"]);
    assert_ne!(one.1, other.1);
}

#[test]
fn bad_input_exits_2_naming_the_problem() {
    let dir = std::env::temp_dir().join(format!("trustaware-pilot-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad_json = dir.join("bad.json");
    std::fs::write(&bad_json, "{not json").unwrap();
    let mut v: Value = serde_json::from_str(&std::fs::read_to_string(STUDY).unwrap()).unwrap();
    v["mission"]["threats_per_mission"] = 41.into();
    let bad_field = dir.join("field.json");
    std::fs::write(&bad_field, v.to_string()).unwrap();
    let missing = dir.join("missing.json");
    let cases: [(Vec<&str>, &str); 8] = [
        (
            vec!["--study", missing.to_str().unwrap()],
            "cannot read --study",
        ),
        (vec!["--study", bad_json.to_str().unwrap()], "invalid JSON"),
        (
            vec!["--study", bad_field.to_str().unwrap()],
            "mission.threats_per_mission",
        ),
        (vec!["--participants", "0"], "--participants"),
        (vec!["--health-weight", "beta:0,2"], "beta"),
        (vec!["--health-weight", "1.5"], "health weight"),
        (vec!["--preference-noise", "-0.1"], "--preference-noise"),
        (vec!["--threads", "0"], "--threads"),
    ];
    for (args, needle) in cases {
        let (code, out, err) = pilot(&args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(out.is_empty(), "{args:?}");
        assert!(
            err.contains(needle),
            "{args:?}: `{err}` should name `{needle}`"
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `--participants-file`: every person draws `theta` from the file's members (here one), as
/// each `simulated_participant` event records; an empty file exits 2 naming the flag.
#[test]
fn a_population_file_is_whom_the_people_are_drawn_from() {
    let dir = std::env::temp_dir().join(format!("trustaware-pilot-pop-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let one = dir.join("one.json");
    let member = serde_json::json!({"alpha0": 7.5, "beta0": 2.5, "ws": 11.0, "wf": 13.0});
    std::fs::write(
        &one,
        serde_json::json!({"groups": {"me": [member]}}).to_string(),
    )
    .unwrap();
    let (code, out, err) = pilot(&[
        "--participants",
        "3",
        "--participants-file",
        one.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let export: Value = serde_json::from_str(&out).unwrap();
    let mut events = 0;
    for s in export["sessions"].as_array().unwrap() {
        for r in s["records"].as_array().unwrap() {
            if r["data"]["name"] == "simulated_participant" {
                assert_eq!(r["data"]["trust_params"], member);
                events += 1;
            }
        }
    }
    assert_eq!(events, 3 * 4, "practice and three missions per person");
    let empty = dir.join("empty.json");
    std::fs::write(&empty, r#"{"groups": {"me": []}}"#).unwrap();
    let (code, _, err) = pilot(&["--participants-file", empty.to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--participants-file"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}
