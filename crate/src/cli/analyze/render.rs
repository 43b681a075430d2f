//! The report as text (a results section) and CSV (one row per measure).

use std::fmt::Write as _;

use super::report::{Measure, Report};
use crate::cli::CliError;

/// APA style: `= .024`, `< .001`; `= n/a` when undefined.
fn fmt_p(p: f64) -> String {
    if p.is_nan() {
        "= n/a".into()
    } else if p < 0.001 {
        "< .001".into()
    } else {
        let s = format!("{p:.3}");
        format!("= {}", s.strip_prefix('0').unwrap_or(&s))
    }
}

fn fmt_num(x: f64, decimals: usize) -> String {
    if x.is_nan() {
        "n/a".into()
    } else {
        format!("{x:.decimals$}")
    }
}

/// Degrees of freedom: integers as such, corrected ones with two decimals.
fn fmt_df(df: f64) -> String {
    if (df - df.round()).abs() < 1e-9 {
        format!("{}", df.round())
    } else {
        format!("{df:.2}")
    }
}

fn plural(n: usize, word: &str) -> String {
    format!("{n} {word}{}", if n == 1 { "" } else { "s" })
}

/// The report as a results section.
pub fn text(r: &Report) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "Study {}: {} analyzed ({} in the export; skipped: {} simulated, {} incomplete, {} of other studies).",
        r.study_id.as_deref().unwrap_or("(none)"),
        plural(r.participants, "participant"),
        plural(r.sessions_in_export, "session"),
        r.skipped_sessions.simulated,
        r.skipped_sessions.incomplete,
        r.skipped_sessions.other_study,
    );
    let _ = writeln!(
        out,
        "Excluded listwise for missing a strategy: {}.",
        plural(r.excluded_missing_strategy, "participant")
    );
    if !r.excluded_missions.is_empty() {
        let _ = writeln!(
            out,
            "Missions excluded (their participant then lacks that strategy):"
        );
        for x in &r.excluded_missions {
            let _ = writeln!(
                out,
                "  session {}, mission {} ({}): {}.",
                x.session_id,
                x.mission,
                x.strategy.unwrap_or("mixed"),
                x.reason
            );
        }
    }
    if !r.failed_attention_checks.is_empty() {
        let list: Vec<String> = r
            .failed_attention_checks
            .iter()
            .map(|x| format!("{} ({} of {})", x.session_id, x.failed, x.checks))
            .collect();
        let _ = writeln!(
            out,
            "Failed attention checks (reported, not excluded): {}.",
            list.join(", ")
        );
    }
    if !r.restarted_sessions.is_empty() {
        let _ = writeln!(
            out,
            "Restarted on another device or browser (only the last attempt analyzed): {}.",
            r.restarted_sessions.join(", ")
        );
    }
    if !r.repeated_participants.is_empty() {
        let _ = writeln!(
            out,
            "Warning: more than one session analyzed for {} (each counted as a participant).",
            r.repeated_participants.join(", ")
        );
    }
    let _ = writeln!(out);
    let _ = writeln!(
        out,
        "{:<22}{:>18}{:>18}{:>18}{:>6}",
        "Measure (mean ± SD)", r.strategies[0], r.strategies[1], r.strategies[2], "n"
    );
    for (m, res) in Measure::ALL.iter().zip(&r.measures) {
        let cells: Vec<String> = res
            .descriptives
            .iter()
            .map(|d| {
                if res.n == 0 {
                    "-".into()
                } else {
                    format!(
                        "{} ± {}",
                        fmt_num(d.mean, m.decimals()),
                        fmt_num(d.sd, m.decimals())
                    )
                }
            })
            .collect();
        let _ = writeln!(
            out,
            "{:<22}{:>18}{:>18}{:>18}{:>6}",
            m.label(),
            cells[0],
            cells[1],
            cells[2],
            res.n
        );
    }
    let _ = writeln!(
        out,
        "Trust on the ratings' 0-1 scale; agreements: sites where the recommendation was followed;"
    );
    let _ = writeln!(
        out,
        "performance: w * health left % + (1 - w) * (100 - time spent %), w the reported preference."
    );
    for (m, res) in Measure::ALL.iter().zip(&r.measures) {
        let _ = writeln!(out);
        let mut head = format!("{} (n = {}", m.label(), res.n);
        if res.excluded_missing_value > 0 {
            let _ = write!(
                head,
                "; {} without a value left out",
                res.excluded_missing_value
            );
        }
        head.push(')');
        let _ = writeln!(out, "{head}");
        let (Some(a), Some(rep)) = (&res.anova, &res.reported) else {
            let _ = writeln!(out, "  Not tested: fewer than 2 participants.");
            continue;
        };
        let mau = &a.mauchly;
        let gg = &a.greenhouse_geisser;
        let verdict = if mau.p.is_nan() {
            "not testable"
        } else if a.sphericity_violated {
            "violated"
        } else {
            "holds"
        };
        let _ = writeln!(
            out,
            "  Mauchly's W = {}, χ²({}) = {}, p {}: sphericity {verdict}; Greenhouse-Geisser ε = {}.",
            fmt_num(mau.w, 3),
            fmt_df(mau.df),
            fmt_num(mau.chi_square, 2),
            fmt_p(mau.p),
            fmt_num(gg.epsilon, 3)
        );
        let note = if rep.correction == "greenhouse-geisser" {
            format!(
                "Greenhouse-Geisser corrected; uncorrected F({}, {}), p {}",
                fmt_df(a.df_condition),
                fmt_df(a.df_error),
                fmt_p(a.p)
            )
        } else {
            format!(
                "sphericity assumed; Greenhouse-Geisser F({}, {}), p {}",
                fmt_df(gg.df_condition),
                fmt_df(gg.df_error),
                fmt_p(gg.p)
            )
        };
        let _ = writeln!(
            out,
            "  F({}, {}) = {}, p {}, ηp² = {} ({note}).",
            fmt_df(rep.df_condition),
            fmt_df(rep.df_error),
            fmt_num(a.f, 2),
            fmt_p(rep.p),
            fmt_num(a.partial_eta_squared, 3)
        );
        let _ = writeln!(
            out,
            "  Pairwise paired t-tests, Bonferroni-corrected over {} pairs:",
            res.pairwise.len()
        );
        for p in &res.pairwise {
            let _ = writeln!(
                out,
                "    {:<28} diff = {:>8}, t({}) = {:>6}, p {} (uncorrected p {})",
                format!("{} - {}", p.a, p.b),
                fmt_num(p.mean_difference, m.decimals() + 1),
                fmt_df(p.df),
                fmt_num(p.t, 2),
                fmt_p(p.p_bonferroni),
                fmt_p(p.p)
            );
        }
    }
    out
}

fn csv_cell(x: Option<f64>) -> String {
    match x {
        Some(v) if v.is_finite() => v.to_string(),
        _ => String::new(),
    }
}

/// The report as one CSV row per measure.
pub fn csv(r: &Report) -> Result<String, CliError> {
    let short = |s: &str| s.replace('-', "_");
    let mut header: Vec<String> = vec![
        "measure".into(),
        "n".into(),
        "excluded_missing_strategy".into(),
        "excluded_missing_value".into(),
        "excluded_missions".into(),
    ];
    for s in r.strategies {
        header.push(format!("mean_{}", short(s)));
        header.push(format!("sd_{}", short(s)));
    }
    for h in [
        "f",
        "df_condition",
        "df_error",
        "p",
        "partial_eta_squared",
        "mauchly_w",
        "mauchly_chi_square",
        "mauchly_df",
        "mauchly_p",
        "sphericity_violated",
        "gg_epsilon",
        "gg_df_condition",
        "gg_df_error",
        "gg_p",
        "correction",
        "reported_p",
    ] {
        header.push(h.into());
    }
    for a in 0..3 {
        for b in a + 1..3 {
            let pair = format!("{}_vs_{}", short(r.strategies[a]), short(r.strategies[b]));
            for h in ["diff", "t", "df", "p", "p_bonferroni"] {
                header.push(format!("{h}_{pair}"));
            }
        }
    }
    let mut w = csv::Writer::from_writer(Vec::new());
    let err = |e: csv::Error| CliError::Runtime(e.to_string());
    w.write_record(&header).map_err(err)?;
    for res in &r.measures {
        let mut row: Vec<String> = vec![
            res.measure.into(),
            res.n.to_string(),
            r.excluded_missing_strategy.to_string(),
            res.excluded_missing_value.to_string(),
            r.excluded_missions.len().to_string(),
        ];
        for d in &res.descriptives {
            let has = res.n > 0;
            row.push(csv_cell(has.then_some(d.mean)));
            row.push(csv_cell(has.then_some(d.sd)));
        }
        match (&res.anova, &res.reported) {
            (Some(a), Some(rep)) => {
                let m = &a.mauchly;
                let g = &a.greenhouse_geisser;
                for x in [
                    a.f,
                    a.df_condition,
                    a.df_error,
                    a.p,
                    a.partial_eta_squared,
                    m.w,
                    m.chi_square,
                    m.df,
                    m.p,
                ] {
                    row.push(csv_cell(Some(x)));
                }
                row.push(a.sphericity_violated.to_string());
                for x in [g.epsilon, g.df_condition, g.df_error, g.p] {
                    row.push(csv_cell(Some(x)));
                }
                row.push(rep.correction.into());
                row.push(csv_cell(Some(rep.p)));
                for p in &res.pairwise {
                    for x in [p.mean_difference, p.t, p.df, p.p, p.p_bonferroni] {
                        row.push(csv_cell(Some(x)));
                    }
                }
            }
            _ => row.resize(header.len(), String::new()),
        }
        w.write_record(&row).map_err(err)?;
    }
    let bytes = w
        .into_inner()
        .map_err(|e| CliError::Runtime(e.to_string()))?;
    String::from_utf8(bytes).map_err(|e| CliError::Runtime(e.to_string()))
}
