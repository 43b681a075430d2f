//! The power analysis' files: the CSV (one row per N x measure x test) and the SVG power
//! curves of a [`PowerEstimate`], the bytes `trustaware power --format csv|svg` writes and the
//! simulation page's "Plan a study" view downloads (docs/planning.md).

use std::fmt::Write;

use super::{PowerEstimate, PowerSpec};

/// The CSV's columns (docs/planning.md, "The CSV"): one row per design x measure x test.
pub const CSV_COLUMNS: [&str; 13] = [
    "participants",
    "measure",
    "test",
    "hypothesis",
    "power",
    "mc_se",
    "sign_errors",
    "any_direction",
    "mean_difference",
    "effect_size",
    "effect_size_low",
    "effect_size_high",
    "replications",
];

/// The CSV: [`CSV_COLUMNS`], one row per design x measure x test (designs ascending, measures
/// and tests in the estimate's order). `hypothesis` is the one whose direction the row's
/// `power` counts (empty: either direction counts); the effect columns are the pair's
/// (`first - second` of the test's name; empty for the omnibus), the same for every design.
pub fn csv(estimate: &PowerEstimate) -> String {
    let mut csv = csv::Writer::from_writer(Vec::new());
    csv.write_record(CSV_COLUMNS)
        .expect("writing to memory cannot fail");
    let opt = |x: Option<f64>| x.map_or(String::new(), |x| x.to_string());
    for (i, &n) in estimate.participants.iter().enumerate() {
        for m in &estimate.measures {
            for t in &m.tests {
                let p = &t.power[i];
                let e = t.effect.as_ref();
                csv.write_record([
                    n.to_string(),
                    m.measure.to_string(),
                    t.test.clone(),
                    t.hypothesis.clone().unwrap_or_default(),
                    p.power.to_string(),
                    p.mc_se.to_string(),
                    p.sign_errors.to_string(),
                    p.any_direction.to_string(),
                    opt(e.map(|e| e.mean_difference)),
                    opt(e.and_then(|e| e.effect_size)),
                    opt(e.and_then(|e| e.effect_size_low)),
                    opt(e.and_then(|e| e.effect_size_high)),
                    estimate.replications.to_string(),
                ])
                .expect("writing to memory cannot fail");
            }
        }
    }
    let bytes = csv.into_inner().expect("writing to memory cannot fail");
    String::from_utf8(bytes).expect("the fields are UTF-8")
}

/// The power curves as an SVG: one panel per measure (power 0-1 over N), one line per test
/// (the legend's colours), the targets dashed.
pub fn svg(study_id: &str, spec: &PowerSpec, estimate: &PowerEstimate) -> String {
    let mut out = String::new();
    draw_svg(&mut out, study_id, spec, estimate).expect("writing to a String cannot fail");
    out
}

fn draw_svg(
    out: &mut String,
    study_id: &str,
    spec: &PowerSpec,
    estimate: &PowerEstimate,
) -> std::fmt::Result {
    const COLOURS: [&str; 4] = ["#000000", "#0072b2", "#d55e00", "#009e73"];
    const W: f64 = 320.0;
    const H: f64 = 220.0;
    const PAD: f64 = 40.0;
    let ns = &estimate.participants;
    let (lo, hi) = (ns[0] as f64, ns[ns.len() - 1] as f64);
    let x = |n: usize| {
        PAD + (W - 1.5 * PAD)
            * if hi > lo {
                (n as f64 - lo) / (hi - lo)
            } else {
                0.5
            }
    };
    let y = |p: f64| H - PAD - (H - 1.6 * PAD) * p;
    let width = W * estimate.measures.len() as f64;
    writeln!(
        out,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{}" font-family="sans-serif" font-size="11">"#,
        H + 20.0 * 4.0
    )?;
    writeln!(
        out,
        r#"<title>Power of {} by simulation: {} replications per N, alpha {}, seed {}; a pair a hypothesis names counts only in its direction</title>"#,
        study_id, spec.replications, spec.alpha, spec.seed
    )?;
    for (i, m) in estimate.measures.iter().enumerate() {
        writeln!(out, r#"<g transform="translate({})">"#, W * i as f64)?;
        writeln!(
            out,
            r#"<text x="{}" y="16" text-anchor="middle">{}</text>"#,
            W / 2.0,
            m.label
        )?;
        let (x0, x1) = (x(ns[0]), x(ns[ns.len() - 1]));
        writeln!(
            out,
            r##"<path d="M{x0},{} V{} H{x1}" fill="none" stroke="#888"/>"##,
            y(1.0),
            y(0.0)
        )?;
        for p in [0.0, 0.5, 1.0] {
            writeln!(
                out,
                r#"<text x="{}" y="{}" text-anchor="end">{p}</text>"#,
                x0 - 4.0,
                y(p) + 4.0
            )?;
        }
        for &n in [ns[0], ns[ns.len() - 1]].iter() {
            writeln!(
                out,
                r#"<text x="{}" y="{}" text-anchor="middle">{n}</text>"#,
                x(n),
                y(0.0) + 14.0
            )?;
        }
        writeln!(
            out,
            r#"<text x="{}" y="{}" text-anchor="middle">participants</text>"#,
            (x0 + x1) / 2.0,
            y(0.0) + 28.0
        )?;
        for &t in &spec.targets {
            writeln!(
                out,
                r##"<path d="M{x0},{0} H{x1}" stroke="#bbb" stroke-dasharray="4 3"/>"##,
                y(t)
            )?;
        }
        for (t, colour) in m.tests.iter().zip(COLOURS) {
            let points: Vec<String> = t
                .power
                .iter()
                .map(|p| format!("{:.1},{:.1}", x(p.participants), y(p.power)))
                .collect();
            writeln!(
                out,
                r#"<polyline points="{}" fill="none" stroke="{colour}" stroke-width="1.5"/>"#,
                points.join(" ")
            )?;
        }
        writeln!(out, "</g>")?;
    }
    for (k, (t, colour)) in estimate.measures[0].tests.iter().zip(COLOURS).enumerate() {
        let ly = H + 14.0 + 18.0 * k as f64;
        writeln!(
            out,
            r#"<path d="M{PAD},{ly} h24" stroke="{colour}" stroke-width="1.5"/><text x="{}" y="{}">{}</text>"#,
            PAD + 30.0,
            ly + 4.0,
            t.test
        )?;
    }
    writeln!(out, "</svg>")
}
