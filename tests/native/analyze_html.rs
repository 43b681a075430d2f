//! `trustaware analyze --format html` and the per-site numbers behind its figures.
//!
//! References: the hand-solved export of `analyze.rs` (participant `p` follows the first
//! `a[p][k]` of 10 sites under strategy `k` and rates every site `a / 10`), so each site's
//! agreement rate and trust are counted here by hand; the 95% interval's t quantile for 2 df
//! in closed form (`a sqrt(2) / sqrt(1 - a^2)`, `a = 2q - 1`). Tolerance 1e-12 on plain
//! arithmetic, 1e-9 where statrs' inverse t enters. The page is checked against the text
//! report: every cell of its table and every test's numbers appear in the HTML as the text
//! writes them.

use crate::analyze::{HAND_AGREEMENTS, export, hand_export};
use crate::support::run;

use serde_json::{Value, json};
use trustaware::stats;

fn analyze(export: &Value, format: &str) -> String {
    let (code, out, err) = run(&["analyze", "-", "--format", format], &export.to_string());
    assert_eq!(code, 0, "{err}");
    out
}

fn near(got: &Value, want: f64, tol: f64, what: &str) {
    let got = got.as_f64().unwrap_or(f64::NAN);
    assert!((got - want).abs() <= tol, "{what}: got {got}, want {want}");
}

#[test]
fn per_site_trust_and_agreement_are_counted_as_by_hand() {
    let v: Value = serde_json::from_str(&analyze(&hand_export(), "json")).unwrap();
    let sites = v["per_site"].as_array().unwrap();
    assert_eq!(sites.len(), 3);
    for (k, strategy) in sites.iter().enumerate() {
        let a: Vec<f64> = HAND_AGREEMENTS.iter().map(|r| f64::from(r[k])).collect();
        let ratings: Vec<f64> = a.iter().map(|a| a / 10.0).collect();
        let (mean, sd) = stats::mean_sd(&ratings);
        let points = strategy["sites"].as_array().unwrap();
        assert_eq!(points.len(), 10);
        for (s, p) in points.iter().enumerate() {
            assert_eq!(p["site"], s);
            assert_eq!((&p["n"], &p["n_rated"]), (&json!(3), &json!(3)));
            let followed = a.iter().filter(|a| **a > s as f64).count() as f64;
            near(
                &p["agreement_rate"],
                followed / 3.0,
                1e-12,
                "agreement rate",
            );
            near(&p["trust_mean"], mean, 1e-12, "trust mean");
            near(&p["trust_sd"], sd, 1e-12, "trust sd");
        }
    }
    for (p, row) in HAND_AGREEMENTS.iter().enumerate() {
        for (k, a) in row.iter().enumerate() {
            let want = vec![json!(f64::from(*a) / 10.0); 10];
            assert_eq!(v["per_participant"][p]["trust_by_site"][k], json!(want));
        }
    }
    // Agreements under the non-learner: 1, 2, 3: mean 2, SD 1, SE 1/sqrt(3); the 95% interval
    // is 2 -+ t se with t the .975 quantile of t(2).
    let d = &v["measures"][2]["descriptives"][0];
    let t = 0.95 * 2f64.sqrt() / (1.0f64 - 0.95 * 0.95).sqrt();
    let se = 1.0 / 3f64.sqrt();
    near(&d["se"], se, 1e-12, "se");
    near(&d["ci_low"], 2.0 - t * se, 1e-9, "ci low");
    near(&d["ci_high"], 2.0 + t * se, 1e-9, "ci high");
}

/// The text table's rows: label, the three `mean ± SD` cells, n.
fn text_table(text: &str) -> Vec<Vec<String>> {
    text.lines()
        .skip_while(|l| !l.starts_with("Measure (mean ± SD)"))
        .skip(1)
        .take_while(|l| !l.starts_with("Trust on the ratings'"))
        .map(|l| {
            l.split("  ")
                .map(str::trim)
                .filter(|c| !c.is_empty())
                .map(str::to_string)
                .collect()
        })
        .collect()
}

/// Each measure's reported test as the text writes it: `(df1, df2, F, p, ηp², ηG²)`.
fn text_tests(text: &str) -> Vec<[String; 6]> {
    text.lines()
        .filter_map(|l| l.strip_prefix("  F("))
        .map(|l| {
            let (dfs, rest) = l.split_once(") = ").unwrap();
            let (df1, df2) = dfs.split_once(", ").unwrap();
            let (f, rest) = rest.split_once(", p ").unwrap();
            let (p, rest) = rest.split_once(", ηp² = ").unwrap();
            let (np2, rest) = rest.split_once(", ηG² = ").unwrap();
            let ng2 = rest.split_once(' ').unwrap().0;
            let p = p.trim_start_matches("= ");
            [df1, df2, f, p, np2, ng2].map(str::to_string)
        })
        .collect()
}

/// The significance mark, as the table's legend states it.
fn mark(p: f64) -> &'static str {
    if p < 0.001 {
        "***"
    } else if p < 0.01 {
        "**"
    } else if p < 0.05 {
        "*"
    } else {
        ""
    }
}

fn check_page(export: &Value) -> String {
    let text = analyze(export, "text");
    let page = analyze(export, "html");
    let json: Value = serde_json::from_str(&analyze(export, "json")).unwrap();
    let measures = json["measures"].as_array().unwrap();
    let rows = text_table(&text);
    assert_eq!(rows.len(), measures.len(), "{text}");
    for row in &rows {
        assert_eq!(row.len(), 5, "{row:?}");
        for cell in &row[1..4] {
            assert!(
                page.contains(&format!("<td>{cell}</td>")),
                "{cell} of {row:?}"
            );
        }
        assert!(
            page.contains(&format!("<td>{}</td>", row[4])),
            "n of {row:?}"
        );
    }
    let tests = text_tests(&text);
    assert_eq!(tests.len(), measures.len());
    for (t, m) in tests.iter().zip(measures) {
        let [df1, df2, f, p, np2, ng2] = t;
        let stars = mark(m["reported"]["p"].as_f64().unwrap());
        let row = format!("<td>{df1}, {df2}");
        assert!(page.contains(&row), "{row} ({})", m["measure"]);
        let cells = format!(
            "<td>{f}</td><td>{}<span class=\"stars\">{stars}</span></td><td>{np2}</td><td>{ng2}</td>",
            p.replace('<', "&lt;")
        );
        assert!(page.contains(&cells), "{cells} ({})", m["measure"]);
    }
    // One bar chart per measure, each figure titled and described.
    assert_eq!(
        page.matches("<svg viewBox").count(),
        page.matches("<title id=").count()
    );
    assert_eq!(
        page.matches("<svg viewBox").count(),
        page.matches("<desc id=").count()
    );
    for i in 0..measures.len() {
        assert!(page.contains(&format!("aria-labelledby=\"bar{i}-t bar{i}-d\"")));
    }
    assert!(!page.contains(&format!("bar{}-t", measures.len())));
    assert!(page.contains("Error bars: 95% CI of the mean"));
    // Self-contained: no script, no address to fetch.
    let lower = page.to_lowercase();
    assert!(!lower.contains("<script"), "a script in the page");
    assert!(!lower.contains("http"), "an address in the page");
    for fetch in ["<img", "<link", "<iframe", "<object", "url(", "@import"] {
        assert!(!lower.contains(fetch), "{fetch}: a fetched resource");
    }
    page
}

#[test]
fn the_html_report_has_the_text_reports_numbers_and_a_chart_per_measure() {
    let (sim, _) = export();
    let page = check_page(&sim);
    // The simulated export's exclusions are counted on the page.
    assert!(page.contains("<th scope=\"row\">Skipped: simulated</th><td>1</td>"));
    assert!(
        page.contains("<th scope=\"row\">Excluded listwise: missing a strategy</th><td>1</td>")
    );
    assert!(page.contains("<th scope=\"row\">In the tests</th><td>6</td>"));
    // The hand-solved export has the questionnaires' measures too.
    let page = check_page(&hand_export());
    assert!(page.contains("Muir trust"));
    assert!(page.contains("propensity_to_trust"));
}

#[test]
fn a_hostile_export_cannot_inject_markup() {
    let mut hand = hand_export();
    let id = "</h3><script>alert(\"id\")</script>";
    let session = "\"><img src=x onerror=alert(1)>";
    // A custom instrument's subscale names its measure (`custom_<subscale>`).
    let instrument = "<svg onload=alert(2)>";
    hand["sessions"][0]["participant"]["id"] = json!(id);
    hand["sessions"][1]["session_id"] = json!(session);
    for s in hand["sessions"].as_array_mut().unwrap() {
        for r in s["records"].as_array_mut().unwrap() {
            if r["data"]["instrument"] == "reliance_intentions" {
                r["data"]["instrument"] = json!("custom");
                for item in r["data"]["items"].as_array_mut().unwrap() {
                    item["subscale"] = json!(instrument);
                }
            }
        }
    }
    let page = check_page(&hand);
    assert!(page.contains("&lt;/h3&gt;&lt;script&gt;alert(&quot;id&quot;)&lt;/script&gt;"));
    assert!(page.contains("&quot;&gt;&lt;img src=x onerror=alert(1)&gt;"));
    assert!(
        page.contains("&lt;svg onload=alert(2)&gt;"),
        "the custom subscale"
    );
    for raw in [id, session, instrument, "<img", "onload=alert(2)>"] {
        assert!(!page.contains(raw), "{raw} unescaped");
    }
}
