//! The report ([`trustaware::report::Report`]) as text (a results section, each test written
//! as a paper writes it) and CSV (one row per measure).

use std::fmt::Write as _;

use trustaware::report::format::{fmt_df, fmt_f, fmt_num, fmt_p, fmt_unit};
use trustaware::report::{Measure, MeasureResult, Report};
use trustaware::stats::{Corrected, RmAnova};

use crate::cli::CliError;

fn fmt_corrected(a: &RmAnova, c: &Corrected) -> String {
    format!(
        "ε = {}: {}",
        fmt_num(c.epsilon, 3),
        fmt_f(a.f, c.df_condition, c.df_error, c.p)
    )
}

fn plural(n: usize, word: &str) -> String {
    format!("{n} {word}{}", if n == 1 { "" } else { "s" })
}

/// The report as a results section.
pub fn text(r: &Report) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "Study {}: {} analyzed ({} in the export; skipped: {} simulated, {} incomplete, {} of other studies, {} excluded by the researcher).",
        r.study_id.as_deref().unwrap_or("(none)"),
        plural(r.participants, "participant"),
        plural(r.sessions_in_export, "session"),
        r.skipped_sessions.simulated,
        r.skipped_sessions.incomplete,
        r.skipped_sessions.other_study,
        r.skipped_sessions.excluded,
    );
    for x in &r.excluded_sessions {
        let _ = writeln!(
            out,
            "  excluded by the researcher: session {} (participant {}): {}.",
            x.session_id,
            x.participant_id.as_deref().unwrap_or("unknown"),
            x.reason
        );
    }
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
    for res in &r.measures {
        let cells: Vec<String> = res
            .descriptives
            .iter()
            .map(|d| {
                if res.n == 0 {
                    "-".into()
                } else {
                    format!(
                        "{} ± {}",
                        fmt_num(d.mean, res.decimals),
                        fmt_num(d.sd, res.decimals)
                    )
                }
            })
            .collect();
        let _ = writeln!(
            out,
            "{:<22}{:>18}{:>18}{:>18}{:>6}",
            res.label, cells[0], cells[1], cells[2], res.n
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
    let scored = r.measures.len() > Measure::ALL.len() || !r.pre_study.is_empty();
    if scored {
        let _ = writeln!(
            out,
            "Questionnaires: the mean of each score's items (reverse-keyed ones as min + max - value) when at least {}% are answered, else missing.",
            fmt_num(100.0 * r.missing_item_rule.min_answered, 0)
        );
    }
    if !r.pre_study.is_empty() {
        let _ = writeln!(out);
        let _ = writeln!(
            out,
            "{:<40}{:>10}{:>10}{:>6}",
            "Pre-study score", "mean", "SD", "n"
        );
        for s in &r.pre_study {
            let _ = writeln!(
                out,
                "{:<40}{:>10}{:>10}{:>6}",
                s.measure,
                fmt_num(s.mean, 2),
                fmt_num(s.sd, 2),
                s.n
            );
        }
    }
    for res in &r.measures {
        let _ = writeln!(out);
        measure_text(&mut out, res);
    }
    out
}

/// One measure's tests, as a results section writes them.
fn measure_text(out: &mut String, res: &MeasureResult) {
    let mut head = format!("{} (n = {}", res.label, res.n);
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
        return;
    };
    let mau = &a.mauchly;
    let verdict = if mau.p.is_nan() {
        "not testable"
    } else if a.sphericity_violated {
        "violated"
    } else {
        "holds"
    };
    let _ = writeln!(
        out,
        "  Mauchly's W = {}, χ²({}) = {}, p {}: sphericity {verdict}.",
        fmt_num(mau.w, 3),
        fmt_df(mau.df),
        fmt_num(mau.chi_square, 2),
        fmt_p(mau.p),
    );
    let which = if rep.correction == "greenhouse-geisser" {
        "Greenhouse-Geisser corrected"
    } else {
        "sphericity assumed"
    };
    let _ = writeln!(
        out,
        "  {}, ηp² = {}, ηG² = {} ({which}).",
        fmt_f(a.f, rep.df_condition, rep.df_error, rep.p),
        fmt_unit(a.partial_eta_squared),
        fmt_unit(a.generalized_eta_squared),
    );
    let _ = writeln!(
        out,
        "  Sphericity assumed {}; Greenhouse-Geisser {}; Huynh-Feldt {}; lower bound {}.",
        fmt_f(a.f, a.df_condition, a.df_error, a.p),
        fmt_corrected(a, &a.greenhouse_geisser),
        fmt_corrected(a, &a.huynh_feldt),
        fmt_corrected(a, &a.lower_bound),
    );
    let _ = writeln!(
        out,
        "  Pairwise paired t-tests, Bonferroni-corrected over {} pairs (95% CI Bonferroni-adjusted):",
        res.pairwise.len()
    );
    let d = res.decimals + 1;
    for p in &res.pairwise {
        let _ = writeln!(
            out,
            "    {:<28} diff = {}, SE = {}, 95% CI [{}, {}], t({}) = {}, p {} (uncorrected p {}), d_z = {}",
            format!("{} - {}", p.a, p.b),
            fmt_num(p.mean_difference, d),
            fmt_num(p.se, d),
            fmt_num(p.ci_low, d),
            fmt_num(p.ci_high, d),
            fmt_df(p.df),
            fmt_num(p.t, 2),
            fmt_p(p.p_bonferroni),
            fmt_p(p.p),
            fmt_num(p.d_z, 2)
        );
    }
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
        "generalized_eta_squared",
        "mauchly_w",
        "mauchly_chi_square",
        "mauchly_df",
        "mauchly_p",
        "sphericity_violated",
        "gg_epsilon",
        "gg_df_condition",
        "gg_df_error",
        "gg_p",
        "hf_epsilon",
        "hf_df_condition",
        "hf_df_error",
        "hf_p",
        "lb_epsilon",
        "lb_df_condition",
        "lb_df_error",
        "lb_p",
        "correction",
        "reported_p",
    ] {
        header.push(h.into());
    }
    for a in 0..3 {
        for b in a + 1..3 {
            let pair = format!("{}_vs_{}", short(r.strategies[a]), short(r.strategies[b]));
            for h in [
                "diff",
                "se",
                "ci_low",
                "ci_high",
                "t",
                "df",
                "p",
                "p_bonferroni",
                "d_z",
            ] {
                header.push(format!("{h}_{pair}"));
            }
        }
    }
    let mut w = csv::Writer::from_writer(Vec::new());
    let err = |e: csv::Error| CliError::Runtime(e.to_string());
    w.write_record(&header).map_err(err)?;
    for res in &r.measures {
        let mut row: Vec<String> = vec![
            res.measure.clone(),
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
                for x in [
                    a.f,
                    a.df_condition,
                    a.df_error,
                    a.p,
                    a.partial_eta_squared,
                    a.generalized_eta_squared,
                    m.w,
                    m.chi_square,
                    m.df,
                    m.p,
                ] {
                    row.push(csv_cell(Some(x)));
                }
                row.push(a.sphericity_violated.to_string());
                for c in [&a.greenhouse_geisser, &a.huynh_feldt, &a.lower_bound] {
                    for x in [c.epsilon, c.df_condition, c.df_error, c.p] {
                        row.push(csv_cell(Some(x)));
                    }
                }
                row.push(rep.correction.into());
                row.push(csv_cell(Some(rep.p)));
                for p in &res.pairwise {
                    for x in [
                        p.mean_difference,
                        p.se,
                        p.ci_low,
                        p.ci_high,
                        p.t,
                        p.df,
                        p.p,
                        p.p_bonferroni,
                        p.d_z,
                    ] {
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
