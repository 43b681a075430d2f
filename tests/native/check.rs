//! `trustaware check`, the design check (docs/planning.md, "The design check"): it checks the
//! study config's own `hypotheses` (else the paper's), each with its direction, power and
//! warnings; a bad hypothesis exits 2 naming its entry, with nothing on stdout.

use serde_json::Value;

use crate::support::run;

const STUDY: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../web/studies/default.json");

/// A small check: few people and replications, so the debug binary is quick.
const QUICK: [&str; 10] = [
    "--participants",
    "6",
    "--grid",
    "6,12",
    "--replications",
    "4",
    "--pilot-participants",
    "60",
    "--seed",
    "3",
];

fn config_with(hypotheses: Value) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("trustaware-check-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut config: Value = serde_json::from_str(&std::fs::read_to_string(STUDY).unwrap()).unwrap();
    config["hypotheses"] = hypotheses;
    let file = dir.join(format!(
        "study-{}.json",
        config["hypotheses"].to_string().len()
    ));
    std::fs::write(&file, config.to_string()).unwrap();
    file
}

fn check_json(study: &str, extra: &[&str]) -> Value {
    let (code, out, err) = run(
        &[
            &["check", "--study", study, "--format", "json"],
            &QUICK[..],
            extra,
        ]
        .concat(),
        "",
    );
    assert_eq!(code, 0, "{err}");
    serde_json::from_str(&out).unwrap()
}

/// The config's hypotheses are the ones checked, in their order and no others; one that the
/// simulated study runs against (the default's adaptive learner performs best, so "the
/// non-learner performs better" runs the other way) gets a warning naming its entry, and the
/// text says the same in words.
#[test]
fn the_config_hypotheses_are_checked() {
    let study = config_with(serde_json::json!([
        "end_trust: adaptive > non-adaptive",
        "performance: non-learner > adaptive",
        "workload: adaptive < non-learner"
    ]));
    let study = study.to_str().unwrap();
    let c = check_json(study, &[]);
    assert_eq!(c["hypotheses_source"], "config");
    let hs = c["hypotheses"].as_array().unwrap();
    let names: Vec<&str> = hs
        .iter()
        .map(|h| h["hypothesis"].as_str().unwrap())
        .collect();
    assert_eq!(
        names,
        [
            "end_trust: adaptive > non-adaptive",
            "performance: non-learner > adaptive",
            "workload: adaptive < non-learner"
        ]
    );
    // The first runs its way in the pilot, the second the other way: the effect is
    // `strategy - versus` of each.
    let diff = |h: &Value| h["effect"]["mean_difference"].as_f64().unwrap();
    assert!(
        diff(&hs[0]) > 0.0 && hs[0]["in_direction"] == true,
        "{}",
        hs[0]
    );
    assert!(
        diff(&hs[1]) < 0.0 && hs[1]["in_direction"] == false,
        "{}",
        hs[1]
    );
    // The third is a questionnaire's: not simulated, no power.
    assert_eq!(hs[2]["simulated"], false);
    assert!(hs[2]["power_at_planned"].is_null());
    // Power and sign errors at each N of the grid, and the planned one, are shares of 4.
    for h in &hs[..2] {
        let ns: Vec<u64> = h["power"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| p[0].as_u64().unwrap())
            .collect();
        assert_eq!(ns, [6, 12]);
        for p in h["power"]
            .as_array()
            .unwrap()
            .iter()
            .chain(h["sign_errors"].as_array().unwrap())
        {
            let x = p[1].as_f64().unwrap() * 4.0;
            assert!(
                (x - x.round()).abs() < 1e-12 && (0.0..=4.0).contains(&x),
                "{p}"
            );
        }
    }
    let warnings = c["warnings"].as_array().unwrap();
    let other_way: Vec<&Value> = warnings
        .iter()
        .filter(|w| {
            w["message"]
                .as_str()
                .unwrap()
                .contains("runs the other way")
        })
        .collect();
    assert_eq!(other_way.len(), 1, "{warnings:?}");
    assert_eq!(other_way[0]["field"], "hypotheses[1]");
    assert!(
        other_way[0]["message"]
            .as_str()
            .unwrap()
            .starts_with("`performance: non-learner > adaptive`"),
        "{}",
        other_way[0]
    );
    // No warning names a hypothesis the config does not declare.
    for w in warnings {
        let m = w["message"].as_str().unwrap();
        assert!(
            !m.contains("average_trust") && !m.contains("agreements"),
            "{m}"
        );
    }
    // The text: one line per declared hypothesis, with its verdict, and the warnings.
    let (code, out, err) = run(&[&["check", "--study", study], &QUICK[..]].concat(), "");
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("Hypotheses (the study config's;"), "{out}");
    assert!(
        out.contains(
            "\n  performance: non-learner > adaptive  the simulated effect runs the other way"
        ),
        "{out}"
    );
    assert!(
        out.contains("\n  workload: adaptive < non-learner     not simulated"),
        "{out}"
    );
    assert!(!out.contains("\n  average_trust: adaptive"), "{out}");
    assert!(
        out.contains("\n  hypotheses[1]: `performance: non-learner > adaptive`"),
        "{out}"
    );
}

/// Without `hypotheses` the paper's fourteen are checked; a target no N of the grid reaches
/// gets a warning per simulated hypothesis that runs its way, naming the grid's end.
#[test]
fn without_hypotheses_the_papers_and_unreached_targets_are_warned() {
    let c = check_json(STUDY, &["--target", "1"]);
    assert_eq!(c["hypotheses_source"], "paper");
    let hs = c["hypotheses"].as_array().unwrap();
    assert_eq!(hs.len(), 14);
    let expected: Vec<String> = trustaware::hypothesis::paper()
        .iter()
        .map(ToString::to_string)
        .collect();
    let got: Vec<&str> = hs
        .iter()
        .map(|h| h["hypothesis"].as_str().unwrap())
        .collect();
    assert_eq!(got, expected);
    let unreached: Vec<&Value> = hs
        .iter()
        .filter(|h| {
            h["simulated"] == true && h["in_direction"] == true && h["n_for_target"].is_null()
        })
        .collect();
    assert!(
        !unreached.is_empty(),
        "4 replications of 12 people rarely all reject"
    );
    let warned = c["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|w| {
            w["field"] == "participants"
                && w["message"]
                    .as_str()
                    .unwrap()
                    .contains("not reached by N = 12")
        })
        .count();
    assert_eq!(warned, unreached.len());
    // Its joint claim per measure is still there, four measures.
    assert_eq!(c["measures"].as_array().unwrap().len(), 4);
}

/// A hypothesis naming an unknown measure (or malformed) is refused naming its entry, exit 2,
/// nothing on stdout.
#[test]
fn a_bad_hypothesis_is_refused_by_its_entry() {
    for (entry, needle) in [
        (
            serde_json::json!([
                "end_trust: adaptive > non-adaptive",
                "trust: adaptive > non-learner"
            ]),
            "unknown measure `trust`",
        ),
        (
            serde_json::json!(["agreements: adaptive > robot"]),
            "unknown strategy `robot`",
        ),
    ] {
        let index = entry.as_array().unwrap().len() - 1;
        let study = config_with(entry);
        let (code, out, err) = run(
            &[&["check", "--study", study.to_str().unwrap()], &QUICK[..]].concat(),
            "",
        );
        assert_eq!(code, 2, "{err}");
        assert!(out.is_empty(), "{out}");
        assert!(
            err.contains(&format!("hypotheses[{index}]")) && err.contains(needle),
            "{err}"
        );
    }
}

/// `--hypothesis` flags replace the config's hypotheses, as in `power`: the flags' are checked,
/// in their order, and said to be given; a bad one exits 2 quoting the flag.
#[test]
fn hypothesis_flags_replace_the_configs() {
    let study = config_with(serde_json::json!(["end_trust: adaptive > non-adaptive"]));
    let c = check_json(
        study.to_str().unwrap(),
        &[
            "--hypothesis",
            "agreements: adaptive > non-learner",
            "--hypothesis",
            "workload: adaptive < non-adaptive",
        ],
    );
    let checked: Vec<&str> = c["hypotheses"]
        .as_array()
        .unwrap()
        .iter()
        .map(|h| h["hypothesis"].as_str().unwrap())
        .collect();
    assert_eq!(
        checked,
        [
            "agreements: adaptive > non-learner",
            "workload: adaptive < non-adaptive"
        ]
    );
    assert_eq!(c["hypotheses_source"], "given");
    let (code, out, err) = run(
        &[
            &[
                "check",
                "--study",
                STUDY,
                "--hypothesis",
                "trust: adaptive > robot",
            ],
            &QUICK[..],
        ]
        .concat(),
        "",
    );
    assert_eq!((code, out.as_str()), (2, ""), "{err}");
    assert!(
        err.contains("invalid --hypothesis `trust: adaptive > robot`"),
        "{err}"
    );
}

/// The browser suite's fixtures (tests/browser/analysis.rs, `check_plan_in_ranges_is_the_clis_check`)
/// are this binary's check, JSON and text: re-made here, so they cannot drift from the CLI.
#[test]
fn the_browser_fixtures_are_the_binarys_check() {
    let args = [
        "check",
        "--study",
        "../web/studies/default.json",
        "--participants",
        "9",
        "--grid",
        "9,15",
        "--replications",
        "4",
        "--pilot-participants",
        "30",
        "--seed",
        "2",
    ];
    let fixtures = concat!(env!("CARGO_MANIFEST_DIR"), "/../tests/fixtures/");
    for (format, file) in [("json", "check-small.json"), ("text", "check-small.txt")] {
        let (code, out, err) = run(&[&args[..], &["--format", format]].concat(), "");
        assert_eq!(code, 0, "{err}");
        let pinned = std::fs::read_to_string(format!("{fixtures}{file}")).unwrap();
        assert_eq!(out, pinned, "tests/fixtures/{file}");
    }
}

/// The check's share of people who judge fewer than 3 recommendations a failure is the share
/// `trustaware fit` cannot fit or flags `few_outcomes` on wf, on the pilot of the same people
/// (`pilot --seed 1`, the check's pilot, 120 people): two implementations, the check judging by
/// the true weight and the fit by the weights the reports allow, so they may differ by a
/// person or two whose reports straddle a break-even. In the default study it is over a
/// quarter, and warned about.
#[test]
fn the_check_counts_the_people_fit_cannot_fit() {
    let n = "120";
    let (code, out, err) = run(
        &[
            "check",
            "--study",
            STUDY,
            "--format",
            "json",
            "--participants",
            "6",
            "--grid",
            "6",
            "--replications",
            "1",
            "--pilot-participants",
            n,
            "--seed",
            "1",
        ],
        "",
    );
    assert_eq!(code, 0, "{err}");
    let check: Value = serde_json::from_str(&out).unwrap();
    let share = check["few_failures"].as_f64().unwrap();
    let (code, pilot, err) = run(
        &[
            "pilot",
            "--study",
            STUDY,
            "--participants",
            n,
            "--seed",
            "1",
        ],
        "",
    );
    assert_eq!(code, 0, "{err}");
    let (code, fits, err) = run(
        &["fit", "-", "--include-simulated", "--config", STUDY],
        &pilot,
    );
    assert_eq!(code, 0, "{err}");
    let fits: Value = serde_json::from_str(&fits).unwrap();
    let unfit = fits["fits"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|f| {
            f["fitted"] != true
                || f["flags"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .any(|flag| flag["flag"] == "few_outcomes" && flag["parameter"] == "wf")
        })
        .count();
    let counted = (share * 120.0).round() as i64;
    assert!(
        (counted - unfit as i64).abs() <= 2,
        "check {counted} of 120, fit {unfit}"
    );
    assert!(share > 0.25, "{share}");
    let warned = check["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .find(|w| w["field"] == "mission")
        .expect("a warning on the mission");
    assert!(
        warned["message"]
            .as_str()
            .unwrap()
            .contains("trustaware fit"),
        "{warned}"
    );
}
