//! The `trustaware` command as a user runs it: `plan` and `simulate`.

use crate::support::run;
use trustaware::sim::sweep::{CellSummary, HumanRow};

fn plan(input: &str) -> (i32, String, String) {
    run(&["plan"], input)
}

const EXAMPLE: &str = r#"{"num_sites": 40, "site": 0, "trust": {"alpha": 10, "beta": 5, "ws": 20, "wf": 30},
 "robot_health_weight": 0.5, "human_health_weight": 0.7, "threat_prior": 0.7,
 "threat_reading": 0.85, "kappa": 0.2, "discount": 0.9, "health_cost": 10, "time_cost": 10}"#;

#[test]
fn plan_answers_the_design_example() {
    let (code, out, err) = plan(EXAMPLE);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let q = v["q"].as_array().unwrap();
    let (q0, q1) = (q[0].as_f64().unwrap(), q[1].as_f64().unwrap());
    assert_eq!(v["recommendation"].as_u64().unwrap(), u64::from(q1 > q0));
    assert!(q0 < 0.0 && q1 < 0.0);
    assert_eq!(v["horizon"], 40);
}

#[test]
fn plan_rejects_bad_input_naming_the_field() {
    let two = format!("{EXAMPLE} {EXAMPLE}");
    let trailing = format!("{EXAMPLE} x");
    let cases: [(&str, &str); 13] = [
        (&two, "one JSON value"),
        (&trailing, "one JSON value"),
        (
            &EXAMPLE.replace("\"num_sites\": 40", "\"num_sites\": 1000000000000"),
            "num_sites",
        ),
        (&EXAMPLE.replace("\"site\": 0", "\"site\": -1"), "site"),
        ("not json", "JSON"),
        (&EXAMPLE.replace("\"site\": 0", "\"site\": 40"), "site"),
        (
            &EXAMPLE.replace("\"alpha\": 10", "\"alpha\": -1"),
            "trust.alpha",
        ),
        (
            &EXAMPLE.replace("\"threat_reading\": 0.85", "\"threat_reading\": 1.5"),
            "threat_reading",
        ),
        (
            &EXAMPLE.replace("\"threat_reading\": 0.85,", ""),
            "threat_reading",
        ),
        (
            &EXAMPLE.replace("\"kappa\": 0.2", "\"kappa\": \"high\""),
            "kappa",
        ),
        (
            &EXAMPLE.replace("\"discount\": 0.9", "\"discount\": 1.2"),
            "discount",
        ),
        (
            &EXAMPLE.replace("\"time_cost\": 10}", "\"time_cost\": 10, \"colour\": 1}"),
            "colour",
        ),
        (&EXAMPLE.replace("\"ws\": 20", "\"ws\": 0"), "trust.ws"),
    ];
    for (input, field) in cases {
        let (code, out, err) = plan(input);
        assert_eq!(code, 2, "input {input}: stdout {out} stderr {err}");
        assert!(out.is_empty());
        assert!(err.contains(field), "message `{err}` should name `{field}`");
        assert!(!err.contains("panicked"));
    }
}

fn simulate(args: &[&str]) -> (i32, String, String) {
    run(&[&["simulate"], args].concat(), "")
}

/// 2 strategies x 2 threat levels x 3 human weights = 12 cells of 3 missions each.
const GRID: [&str; 14] = [
    "--strategy",
    "non-adaptive,adaptive",
    "--robot-health-weight",
    "0.5",
    "--human-health-weight",
    "0:0.5:1",
    "--threat-level",
    "0.3,0.7",
    "--sims",
    "3",
    "--sites",
    "10",
    "--seed",
    "9",
];

#[test]
fn simulate_prints_one_row_per_cell_with_the_documented_columns() {
    let (code, out, err) = simulate(&GRID);
    assert_eq!(code, 0, "{err}");
    // The `#` provenance lines first (see simulate_csv_starts_with_its_provenance), then the table.
    let lines: Vec<&str> = out.lines().filter(|l| !l.starts_with('#')).collect();
    let header: Vec<&str> = lines[0].split(',').collect();
    for col in [
        "strategy",
        "threat_level",
        "robot_health_weight",
        "human_health_weight",
        "sims",
        "end_trust_mean",
        "end_trust_sd",
        "avg_trust_mean",
        "agreements_mean",
        "health_mean",
        "time_mean",
    ] {
        assert!(header.contains(&col), "missing column {col}");
    }
    assert_eq!(lines.len(), 1 + 2 * 3 * 2);
    assert!(err.contains("36/36 missions"), "progress on stderr: {err}");
    // JSON lines carry the same numbers.
    let (_, json, _) = simulate(&[&GRID[..], &["--format", "json", "--quiet"]].concat());
    let rows: Vec<serde_json::Value> = json
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(rows.len(), 12);
    let first: Vec<&str> = lines[1].split(',').collect();
    let end_col = header.iter().position(|c| *c == "end_trust_mean").unwrap();
    assert_eq!(
        first[end_col].parse::<f64>().unwrap(),
        rows[0]["end_trust_mean"].as_f64().unwrap()
    );
}

/// The CSV byte for byte: the header is `CellSummary::COLUMNS` and numbers print in Rust's
/// shortest round-trip form (`0`, `75`, not the `csv` crate's `0.0`, `75.0`). Pins a seeded
/// row, so a change to the model or the format shows here (`time_mean` 100: 5 searches of the
/// mission's default 20 s).
#[test]
fn simulate_csv_header_and_a_row_are_pinned() {
    let (code, out, err) = simulate(&[
        "--strategy",
        "adaptive",
        "--human-health-weight",
        "0.2",
        "--sims",
        "1",
        "--sites",
        "5",
        "--seed",
        "3",
        "--quiet",
    ]);
    assert_eq!(code, 0, "{err}");
    let table: String = out
        .lines()
        .filter(|l| !l.starts_with('#'))
        .map(|l| format!("{l}\n"))
        .collect();
    assert_eq!(
        table,
        "strategy,threat_level,robot_health_weight,human_health_weight,sims,\
end_trust_mean,end_trust_sd,avg_trust_mean,avg_trust_sd,agreements_mean,health_mean,time_mean\n\
adaptive,0.7,0.5,0.2,1,0.7162401930146872,0,0.6041942900211683,0,5,75,100\n"
    );
    let header = table.lines().next().unwrap();
    assert_eq!(header, CellSummary::COLUMNS.join(","));
}

/// The CSV carries what made it: the version, the settings a reader needs to re-run it and each
/// column's unit, as `#` lines before the header (so R's `comment.char = "#"` and pandas'
/// `comment="#"` read the table), and nothing else before the header.
#[test]
fn simulate_csv_starts_with_its_provenance() {
    let (code, out, err) = simulate(&[
        "--strategy",
        "non-adaptive,adaptive",
        "--threat-level",
        "0.3,0.7",
        "--sims",
        "2",
        "--sites",
        "4",
        "--seed",
        "11",
        "--kappa",
        "0.5",
        "--discount",
        "0.8",
        "--health-cost",
        "7",
        "--time-cost",
        "3",
        "--group",
        "disbeliever",
        "--quiet",
    ]);
    assert_eq!(code, 0, "{err}");
    let comments: Vec<&str> = out.lines().take_while(|l| l.starts_with('#')).collect();
    let rest: Vec<&str> = out.lines().skip(comments.len()).collect();
    assert_eq!(
        rest[0],
        CellSummary::COLUMNS.join(","),
        "the header follows the comments"
    );
    assert!(
        rest.iter().all(|l| !l.starts_with('#')),
        "no comment after the header"
    );
    assert_eq!(rest.len(), 1 + 4);
    assert!(comments[0].starts_with(&format!(
        "# trustaware {} simulate",
        env!("CARGO_PKG_VERSION")
    )));
    for line in [
        "# strategies: non-adaptive,adaptive",
        "# threat_levels: 0.3,0.7",
        "# sims: 2",
        "# sites: 4",
        "# seed: 11",
        "# kappa: 0.5",
        "# discount: 0.8",
        "# health_cost: 7 (reward units)",
        "# time_cost: 3 (reward units)",
        "# participants: disbeliever of the 45 fitted participants in crate/data/trust-params-bhat2022.json",
        "# column time_mean: mean mission time spent (seconds)",
    ] {
        assert!(
            comments.contains(&line),
            "missing {line:?} in {comments:#?}"
        );
    }
    for column in CellSummary::COLUMNS {
        let prefix = format!("# column {column}: ");
        assert!(
            comments.iter().any(|l| l.starts_with(&prefix)),
            "no unit for {column}"
        );
    }
}

/// `--per-human`: one row per simulated human, `sims` per cell in cell order, under its own
/// provenance line; each cell's mean and SD of those rows are the per-cell table's numbers
/// (recomputed here from the per-human rows, to 1e-12).
#[test]
fn simulate_per_human_rows_average_to_the_cells() {
    let grid = [
        "--strategy",
        "non-adaptive,adaptive",
        "--human-health-weight",
        "0.2,0.9",
        "--sims",
        "5",
        "--sites",
        "8",
        "--seed",
        "4",
        "--quiet",
    ];
    let table = |out: &str| -> Vec<Vec<String>> {
        out.lines()
            .filter(|l| !l.starts_with('#'))
            .map(|l| l.split(',').map(String::from).collect())
            .collect()
    };
    let (code, cells_out, err) = simulate(&grid);
    assert_eq!(code, 0, "{err}");
    let (code, humans_out, err) = simulate(&[&grid[..], &["--per-human"]].concat());
    assert_eq!(code, 0, "{err}");
    assert!(humans_out.starts_with(&format!(
        "# trustaware {} simulate: one row per simulated human (mission)\n",
        env!("CARGO_PKG_VERSION")
    )));
    assert!(humans_out.contains("# column alpha0: "));
    let cells = table(&cells_out);
    let humans = table(&humans_out);
    assert_eq!(humans[0].join(","), HumanRow::COLUMNS.join(","));
    assert_eq!(humans.len() - 1, (cells.len() - 1) * 5);
    let col = |t: &[Vec<String>], name: &str| t[0].iter().position(|c| c == name).unwrap();
    let (end, sim) = (col(&humans, "end_trust"), col(&humans, "sim"));
    let (mean, sd) = (col(&cells, "end_trust_mean"), col(&cells, "end_trust_sd"));
    for (i, cell) in cells[1..].iter().enumerate() {
        let rows = &humans[1 + 5 * i..1 + 5 * (i + 1)];
        for (k, row) in rows.iter().enumerate() {
            assert_eq!(row[..4], cell[..4], "cell {i}: the same coordinates");
            assert_eq!(row[sim], k.to_string());
        }
        let v: Vec<f64> = rows.iter().map(|r| r[end].parse().unwrap()).collect();
        let m = v.iter().sum::<f64>() / 5.0;
        let s = (v.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / 4.0).sqrt();
        assert!(
            (m - cell[mean].parse::<f64>().unwrap()).abs() < 1e-12,
            "cell {i} mean"
        );
        assert!(
            (s - cell[sd].parse::<f64>().unwrap()).abs() < 1e-12,
            "cell {i} sd"
        );
    }
}

#[test]
fn simulate_is_identical_whatever_the_thread_count() {
    let with = |seed: &str, threads: &str| {
        let (code, out, err) = simulate(&[
            "--strategy",
            "adaptive",
            "--human-health-weight",
            "0.2,0.9",
            "--sims",
            "6",
            "--sites",
            "15",
            "--seed",
            seed,
            "--threads",
            threads,
            "--quiet",
        ]);
        // Every run must succeed: a refused command prints nothing, and two empty outputs
        // would compare equal (or a refused one unequal) for the wrong reason.
        assert_eq!(code, 0, "seed {seed}, {threads} threads: {err}");
        assert_eq!(
            out.lines().filter(|l| !l.starts_with('#')).count(),
            1 + 2,
            "a header and one row per cell: {out}"
        );
        out
    };
    let one = with("3", "1");
    assert_eq!(one, with("3", "2"), "the thread count does not matter");
    assert_ne!(one, with("4", "1"), "the seed matters");
}

#[test]
fn simulate_rejects_bad_grids_with_exit_2() {
    for (args, needle) in [
        (vec!["--threat-level", ""], "threat-level"),
        (vec!["--threat-level", "1.5"], "threat-level"),
        (
            vec!["--human-health-weight", "0:0:1"],
            "human-health-weight",
        ),
        (vec!["--strategy", "greedy"], "strategy"),
        (vec!["--sims", "0"], "sims"),
        (vec!["--sites", "0"], "sites"),
        (vec!["--kappa", "-1"], "kappa"),
        (vec!["--sims", "ten"], "sims"),
        (vec!["--human-kappa", "-1"], "--human-kappa"),
        (vec!["--human-rule", "lenient"], "human-rule"),
        (vec!["--performance-rule", "lenient"], "performance-rule"),
        (vec!["--rating-noise", "normal:x"], "rating-noise"),
        (vec!["--rating-noise", "normal:3"], "rating-noise"),
        (vec!["--prior-scale", "0"], "--prior-scale"),
        (vec!["--reading-clear", "4"], "reading-clear"),
        (vec!["--reading-threat", "0,4"], "reading-threat"),
    ] {
        let (code, out, err) = simulate(&args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(out.is_empty(), "{args:?}");
        assert!(
            err.contains(needle),
            "{args:?}: `{err}` should name {needle}"
        );
    }
}

/// The modelling choices of the sensitivity study (docs/reproduction.md) change what they say:
/// an aligned risk-averse pair (0.9, 0.9) at low risk (d = 0.1) loses trust under the observed
/// rule, because the robot deploys at empty sites whose reading exceeds its threshold 1/9, and
/// keeps it when the human judges by the expected reward at the reading (the robot's own rule).
/// Seeded, 40 humans; the two means differ by about 0.45, against an SE of about 0.03 each.
#[test]
fn simulate_sensitivity_flags_change_the_model() {
    let base = [
        "--robot-health-weight",
        "0.9",
        "--human-health-weight",
        "0.9",
        "--threat-level",
        "0.1",
        "--sims",
        "40",
        "--seed",
        "3",
        "--format",
        "json",
        "--quiet",
    ];
    let end_trust = |extra: &[&str]| -> f64 {
        let (code, out, err) = simulate(&[&base[..], extra].concat());
        assert_eq!(code, 0, "{err}");
        let row: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
        row["end_trust_mean"].as_f64().unwrap()
    };
    let observed = end_trust(&[]);
    let expected = end_trust(&["--human-rule", "expected"]);
    assert!(
        expected > observed + 0.25,
        "observed {observed}, expected {expected}"
    );
    // Without rating noise the same humans rate their mean: a different number, same picture.
    let quiet = end_trust(&["--rating-noise", "none"]);
    assert!(
        quiet != observed && (quiet - observed).abs() < 0.1,
        "{quiet} vs {observed}"
    );
    // The defaults spelled out are the defaults.
    let spelled = end_trust(&[
        "--human-rule",
        "observed",
        "--human-kappa",
        "1",
        "--rating-noise",
        "beta",
        "--prior-scale",
        "1",
        "--reading-threat",
        "28,4",
        "--reading-clear",
        "4,28",
    ]);
    assert_eq!(spelled, observed);
}

/// docs/codebook.md is what `trustaware codebook` prints today (regenerate it with
/// `target/release/trustaware codebook > docs/codebook.md` when a column changes).
#[test]
fn the_committed_codebook_is_current() {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_trustaware"))
        .args(["codebook", "--format", "md"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let committed = std::fs::read_to_string(root.join("docs/codebook.md")).unwrap();
    assert!(
        String::from_utf8(out.stdout).unwrap() == committed,
        "docs/codebook.md is stale: regenerate it with `trustaware codebook > docs/codebook.md`"
    );
}
