//! The report ([`Report`]) as one self-contained HTML page (docs/analysis.md, "The HTML
//! report"): who was analyzed and who was excluded, the paper's results table, one bar chart
//! per measure with 95% intervals and the Bonferroni pairs that differ, trust and agreement
//! per site, and each participant's ratings. Inline CSS and SVG only: no script, no network.
//! Every number is the report's, written by [`super::format`] as the text report writes it;
//! every string from the export is escaped ([`esc`]). Plain `std`, so a browser build can
//! render the same page.

use std::fmt::Write as _;

use super::format::{SIGNIFICANCE, fmt_df, fmt_num, fmt_p, fmt_unit, stars};
use super::{MeasureResult, ParticipantOut, Report, StrategySites};

/// The strategies' colours (Okabe-Ito: told apart with colour-blindness) and line dashes
/// (told apart in grey print), in [`Report::strategies`] order.
const COLOURS: [&str; 3] = ["#0072B2", "#D55E00", "#009E73"];
const DASHES: [&str; 3] = ["", "6 3", "2 2"];

const STYLE: &str = "
body{font:15px/1.45 system-ui,sans-serif;color:#1a1a1a;background:#fff;margin:0}
main{max-width:60rem;margin:0 auto;padding:1rem 1.5rem 3rem}
h1{font-size:1.6rem}h2{font-size:1.25rem;margin-top:2.2rem;border-bottom:1px solid #ccc}
h3{font-size:.85rem;margin:.2rem 0;overflow-wrap:anywhere}
table{border-collapse:collapse;margin:.6rem 0;font-variant-numeric:tabular-nums}
caption{text-align:left;font-weight:600;padding:.3rem 0}
th,td{padding:.2rem .6rem;text-align:right;vertical-align:top}
th:first-child,td:first-child,.words th,.words td{text-align:left}
.results thead th{border-bottom:1px solid #1a1a1a}.results{border-top:2px solid #1a1a1a;border-bottom:2px solid #1a1a1a}.results td{white-space:nowrap}
.note{font-size:.85rem;color:#333}
.figures{display:flex;flex-wrap:wrap;gap:1rem 1.5rem}
figure{margin:0;break-inside:avoid}figcaption{font-size:.85rem;color:#333;max-width:40rem}
.bar{width:300px}.bar figcaption{max-width:300px}
svg{display:block;max-width:100%;height:auto}svg.swatch{display:inline}svg text{font:11px system-ui,sans-serif;fill:#1a1a1a}svg .mark{font-size:14px}
.multiples{display:grid;grid-template-columns:repeat(auto-fill,minmax(11rem,1fr));gap:.6rem}
details{margin:.3rem 0}summary{cursor:pointer;color:#1a4d8c}
.scroll{overflow-x:auto;max-width:100%}
@media print{body{font-size:10pt}main{max-width:none;padding:0}details{display:none}
.results{font-size:8.5pt}.results th,.results td{padding:.15rem .3rem}
h2{break-after:avoid}figure,table{break-inside:avoid}
*{-webkit-print-color-adjust:exact;print-color-adjust:exact}@page{margin:15mm}}
";

/// The Content-Security-Policy source that allows the page's one `<style>` element and nothing
/// else inline: the SHA-256 of the stylesheet, base64. The collector's policy lists it, so the
/// analysis page it serves can show the report in a frame (which inherits the page's policy).
/// Change it with the stylesheet: `tests/e2e/analyze-report.test.mjs` fails otherwise, with
/// Chromium's message naming the hash it wants.
pub const STYLE_CSP_SOURCE: &str = "'sha256-Wgzg9dnKvlgjvAsC+4EbRVP1LnI5ahvW5ubbbLqwZUw='";

/// `s` safe in HTML text and in a quoted attribute.
pub fn esc(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

/// The whole page.
pub fn html(r: &Report) -> String {
    let study = esc(r.study_id.as_deref().unwrap_or("(none)"));
    let mut out = String::new();
    let _ = write!(
        out,
        "<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\
         <title>Results of study {study}</title><style>{STYLE}</style></head>\n<body><main>\n\
         <h1>Results of study {study}</h1>\n"
    );
    sample(&mut out, r);
    results_table(&mut out, r);
    pre_study(&mut out, r);
    bar_charts(&mut out, r);
    site_charts(&mut out, r);
    participants(&mut out, r);
    out.push_str("</main></body></html>\n");
    out
}

// ---- the sample ------------------------------------------------------------------------

fn sample(out: &mut String, r: &Report) {
    let s = &r.skipped_sessions;
    let tested = r.participants - r.excluded_missing_strategy;
    let _ = writeln!(
        out,
        "<section aria-labelledby=\"h-sample\"><h2 id=\"h-sample\">Participants</h2>\
         <table><caption>Sessions, analyzed and excluded</caption><tbody>\
         <tr><th scope=\"row\">Sessions in the export</th><td>{}</td></tr>\
         <tr><th scope=\"row\">Skipped: excluded by the researcher</th><td>{}</td></tr>\
         <tr><th scope=\"row\">Skipped: simulated</th><td>{}</td></tr>\
         <tr><th scope=\"row\">Skipped: not completed</th><td>{}</td></tr>\
         <tr><th scope=\"row\">Skipped: other studies</th><td>{}</td></tr>\
         <tr><th scope=\"row\">Analyzed (one participant per session)</th><td>{}</td></tr>\
         <tr><th scope=\"row\">Excluded listwise: missing a strategy</th><td>{}</td></tr>\
         <tr><th scope=\"row\">In the tests</th><td>{tested}</td></tr>\
         </tbody></table>",
        r.sessions_in_export,
        s.excluded,
        s.simulated,
        s.incomplete,
        s.other_study,
        r.participants,
        r.excluded_missing_strategy,
    );
    if !r.excluded_sessions.is_empty() {
        out.push_str(
            "<table class=\"words\"><caption>Sessions excluded by the researcher</caption>\
             <thead><tr><th scope=\"col\">Session</th><th scope=\"col\">Participant</th>\
             <th scope=\"col\">Reason</th></tr></thead><tbody>",
        );
        for x in &r.excluded_sessions {
            let _ = write!(
                out,
                "<tr><td>{}</td><td>{}</td><td>{}</td></tr>",
                esc(&x.session_id),
                esc(x.participant_id.as_deref().unwrap_or("")),
                esc(&x.reason)
            );
        }
        out.push_str("</tbody></table>\n");
    }
    if !r.excluded_missions.is_empty() {
        out.push_str(
            "<table class=\"words\"><caption>Missions excluded (their participant then lacks that strategy)</caption>\
             <thead><tr><th scope=\"col\">Session</th><th scope=\"col\">Mission</th>\
             <th scope=\"col\">Strategy</th><th scope=\"col\">Reason</th></tr></thead><tbody>",
        );
        for x in &r.excluded_missions {
            let _ = write!(
                out,
                "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
                esc(&x.session_id),
                x.mission,
                esc(x.strategy.unwrap_or("mixed")),
                esc(&x.reason)
            );
        }
        out.push_str("</tbody></table>\n");
    }
    let lists: [(&str, Vec<String>); 3] = [
        (
            "Failed attention checks (reported, not excluded)",
            r.failed_attention_checks
                .iter()
                .map(|x| format!("{} ({} of {})", esc(&x.session_id), x.failed, x.checks))
                .collect(),
        ),
        (
            "Restarted on another device or browser (only the last attempt analyzed)",
            r.restarted_sessions.iter().map(|s| esc(s)).collect(),
        ),
        (
            "More than one session analyzed (each counted as a participant)",
            r.repeated_participants.iter().map(|s| esc(s)).collect(),
        ),
    ];
    for (what, items) in lists.iter().filter(|(_, items)| !items.is_empty()) {
        let _ = writeln!(out, "<p>{what}: {}.</p>", items.join(", "));
    }
    out.push_str("</section>\n");
}

// ---- the results table -----------------------------------------------------------------

/// The table's cells after the descriptives: df, F, p (with its mark), ηp², ηG².
fn test_cells(res: &MeasureResult) -> String {
    let (Some(a), Some(rep)) = (&res.anova, &res.reported) else {
        return "<td colspan=\"5\">not tested (n &lt; 2)</td>".into();
    };
    let corrected = if rep.correction == "greenhouse-geisser" {
        "<sup>a</sup>"
    } else {
        ""
    };
    let p = fmt_p(rep.p);
    format!(
        "<td>{}, {}{corrected}</td><td>{}</td><td>{}<span class=\"stars\">{}</span></td><td>{}</td><td>{}</td>",
        fmt_df(rep.df_condition),
        fmt_df(rep.df_error),
        fmt_num(a.f, 2),
        esc(p.trim_start_matches("= ")),
        stars(rep.p),
        fmt_unit(a.partial_eta_squared),
        fmt_unit(a.generalized_eta_squared),
    )
}

fn legend() -> String {
    format!(
        "{}. <sup>a</sup> Greenhouse-Geisser corrected df (Mauchly's test rejected sphericity, p &lt; .05); \
         otherwise sphericity assumed. ηp²: partial, ηG²: generalized eta squared.",
        legend_marks()
    )
}

/// A sideways-scrolling box for a wide table, reachable by keyboard.
fn scroll_box(label: &str) -> String {
    format!(
        "<div class=\"scroll\" tabindex=\"0\" role=\"region\" aria-label=\"{}\">",
        esc(label)
    )
}

fn results_table(out: &mut String, r: &Report) {
    let _ = write!(
        out,
        "<section aria-labelledby=\"h-table\"><h2 id=\"h-table\">Results</h2>\
         {}<table class=\"results\"><caption>Measures by strategy (mean ± SD) and \
         one-way repeated-measures ANOVA</caption><thead><tr><th scope=\"col\">Measure</th>",
        scroll_box("Results table")
    );
    for s in r.strategies {
        let _ = write!(out, "<th scope=\"col\">{}</th>", esc(s));
    }
    out.push_str(
        "<th scope=\"col\">n</th><th scope=\"col\">df</th><th scope=\"col\">F</th>\
         <th scope=\"col\">p</th><th scope=\"col\">ηp²</th><th scope=\"col\">ηG²</th></tr></thead><tbody>",
    );
    for res in &r.measures {
        let _ = write!(out, "<tr><th scope=\"row\">{}</th>", esc(&res.label));
        for d in &res.descriptives {
            if res.n == 0 {
                out.push_str("<td>-</td>");
            } else {
                let _ = write!(
                    out,
                    "<td>{} ± {}</td>",
                    fmt_num(d.mean, res.decimals),
                    fmt_num(d.sd, res.decimals)
                );
            }
        }
        let _ = write!(out, "<td>{}</td>{}</tr>", res.n, test_cells(res));
    }
    let _ = writeln!(
        out,
        "</tbody></table></div><p class=\"note\">{} Trust on the ratings' 0-1 scale; agreements: \
         sites where the recommendation was followed; performance: w × health left % + (1 - w) × \
         (100 - time spent %), w the reported preference. Questionnaires: the mean of each score's \
         items when at least {}% are answered. Each test's Huynh-Feldt and lower-bound corrections, \
         Mauchly's test and the pairwise comparisons are in the text and JSON reports.</p></section>",
        legend(),
        fmt_num(100.0 * r.missing_item_rule.min_answered, 0)
    );
}

fn pre_study(out: &mut String, r: &Report) {
    if r.pre_study.is_empty() {
        return;
    }
    out.push_str(
        "<section aria-labelledby=\"h-pre\"><h2 id=\"h-pre\">Pre-study scores</h2><table>\
         <caption>Participants in the tests</caption><thead><tr><th scope=\"col\">Score</th>\
         <th scope=\"col\">Mean</th><th scope=\"col\">SD</th><th scope=\"col\">n</th></tr></thead><tbody>",
    );
    for s in &r.pre_study {
        let _ = write!(
            out,
            "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            esc(&s.measure),
            fmt_num(s.mean, 2),
            fmt_num(s.sd, 2),
            s.n
        );
    }
    out.push_str("</tbody></table></section>\n");
}

// ---- charts: scales and axes -----------------------------------------------------------

/// "Nice" ticks (steps of 1, 2 or 5 times a power of ten) covering `[lo, hi]`, and their
/// decimals.
fn ticks(lo: f64, hi: f64, count: f64) -> (Vec<f64>, usize) {
    let raw = ((hi - lo) / count).max(1e-12);
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * mag);
    let first = (lo / step).floor() as i64;
    let last = (hi / step).ceil() as i64;
    let decimals = (-step.log10().floor()).max(0.0) as usize;
    ((first..=last).map(|i| i as f64 * step).collect(), decimals)
}

/// A plot area inside an SVG of `w x h` with margins, and its data ranges.
struct Frame {
    w: f64,
    h: f64,
    left: f64,
    right: f64,
    top: f64,
    bottom: f64,
    x: (f64, f64),
    y: (f64, f64),
}

impl Frame {
    fn px(&self, x: f64) -> f64 {
        self.left + (x - self.x.0) / (self.x.1 - self.x.0) * (self.w - self.left - self.right)
    }

    fn py(&self, y: f64) -> f64 {
        let y = y.clamp(self.y.0, self.y.1);
        self.h
            - self.bottom
            - (y - self.y.0) / (self.y.1 - self.y.0) * (self.h - self.top - self.bottom)
    }

    /// Opens the SVG with its title and description.
    fn open(&self, out: &mut String, id: &str, title: &str, desc: &str) {
        let _ = write!(
            out,
            "<svg viewBox=\"0 0 {} {}\" width=\"{}\" height=\"{}\" role=\"img\" \
             aria-labelledby=\"{id}-t {id}-d\"><title id=\"{id}-t\">{}</title><desc id=\"{id}-d\">{}</desc>",
            self.w,
            self.h,
            self.w,
            self.h,
            esc(title),
            esc(desc)
        );
    }

    /// The y axis with gridlines and its label.
    fn y_axis(&self, out: &mut String, ticks: &(Vec<f64>, usize), label: &str) {
        let (values, decimals) = ticks;
        for &v in values {
            let y = self.py(v);
            let _ = write!(
                out,
                "<line x1=\"{:.1}\" x2=\"{:.1}\" y1=\"{y:.1}\" y2=\"{y:.1}\" stroke=\"#ddd\"/>\
                 <text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"end\">{}</text>",
                self.left,
                self.w - self.right,
                self.left - 4.0,
                y + 4.0,
                fmt_num(v, *decimals)
            );
        }
        let cy = (self.top + self.h - self.bottom) / 2.0;
        let _ = write!(
            out,
            "<line x1=\"{l:.1}\" x2=\"{l:.1}\" y1=\"{:.1}\" y2=\"{:.1}\" stroke=\"#1a1a1a\"/>\
             <text transform=\"translate(12 {cy:.1}) rotate(-90)\" text-anchor=\"middle\">{}</text>",
            self.top,
            self.h - self.bottom,
            esc(label),
            l = self.left,
        );
    }

    /// The x axis line and its label.
    fn x_axis(&self, out: &mut String, label: &str) {
        let y = self.h - self.bottom;
        let _ = write!(
            out,
            "<line x1=\"{:.1}\" x2=\"{:.1}\" y1=\"{y:.1}\" y2=\"{y:.1}\" stroke=\"#1a1a1a\"/>\
             <text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\">{}</text>",
            self.left,
            self.w - self.right,
            (self.left + self.w - self.right) / 2.0,
            self.h - 4.0,
            esc(label)
        );
    }
}

// ---- bar charts ------------------------------------------------------------------------

/// The Bonferroni pairs that differ (`p < .05`), as `(a, b, mark)` strategy indices, the
/// narrower first (drawn nearest the bars).
fn brackets(r: &Report, res: &MeasureResult) -> Vec<(usize, usize, &'static str)> {
    let index = |s: &str| r.strategies.iter().position(|x| *x == s);
    let mut pairs: Vec<_> = res
        .pairwise
        .iter()
        .filter(|p| !stars(p.p_bonferroni).is_empty())
        .filter_map(|p| Some((index(p.a)?, index(p.b)?, stars(p.p_bonferroni))))
        .collect();
    pairs.sort_by_key(|(a, b, _)| (b - a, *a));
    pairs
}

/// `rows`: the most brackets any chart has, room every chart keeps above its bars so that the
/// charts of a row line up.
fn bar_chart(out: &mut String, r: &Report, res: &MeasureResult, i: usize, rows: usize) {
    let top_value = res
        .descriptives
        .iter()
        .flat_map(|d| [d.mean, d.ci_high])
        .filter(|x| x.is_finite())
        .fold(0.0, f64::max);
    let low_value = res
        .descriptives
        .iter()
        .flat_map(|d| [d.mean, d.ci_low])
        .filter(|x| x.is_finite())
        .fold(0.0, f64::min);
    let pairs = brackets(r, res);
    // No value (no participant in the tests): an empty unit axis.
    let top_value = if top_value > low_value {
        top_value
    } else {
        low_value + 1.0
    };
    let t = ticks(low_value, top_value, 4.0);
    let (y0, y1) = (t.0[0], *t.0.last().unwrap_or(&1.0));
    let f = Frame {
        w: 300.0,
        h: 240.0 + 16.0 * rows as f64,
        left: 48.0,
        right: 10.0,
        top: 14.0 + 16.0 * rows as f64,
        bottom: 36.0,
        x: (0.0, 3.0),
        y: (y0, y1),
    };
    let id = format!("bar{i}");
    let title = format!("{} by strategy", res.label);
    let desc = format!(
        "Bar chart of the mean {} under each strategy (n = {}), error bars the 95% confidence interval of the mean; brackets mark Bonferroni-corrected pairwise differences.",
        res.label, res.n
    );
    out.push_str("<figure class=\"bar\">");
    f.open(out, &id, &title, &desc);
    f.y_axis(out, &t, &res.label);
    f.x_axis(out, "Strategy");
    for (k, d) in res.descriptives.iter().enumerate() {
        if !d.mean.is_finite() {
            continue;
        }
        let (x0, x1) = (f.px(k as f64 + 0.2), f.px(k as f64 + 0.8));
        let (ym, yb) = (f.py(d.mean), f.py(y0.max(0.0)));
        let _ = write!(
            out,
            "<rect x=\"{x0:.1}\" y=\"{:.1}\" width=\"{:.1}\" height=\"{:.1}\" fill=\"{}\" fill-opacity=\".8\"/>",
            ym.min(yb),
            x1 - x0,
            (yb - ym).abs(),
            COLOURS[k]
        );
        if d.ci_low.is_finite() {
            let cx = (x0 + x1) / 2.0;
            let (lo, hi) = (f.py(d.ci_low), f.py(d.ci_high));
            let _ = write!(
                out,
                "<path d=\"M{cx:.1} {lo:.1}V{hi:.1}M{:.1} {lo:.1}h12M{:.1} {hi:.1}h12\" stroke=\"#1a1a1a\" fill=\"none\"/>",
                cx - 6.0,
                cx - 6.0
            );
        }
        let _ = write!(
            out,
            "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\">{}</text>",
            (x0 + x1) / 2.0,
            f.h - f.bottom + 14.0,
            esc(r.strategies[k])
        );
    }
    for (j, (a, b, mark)) in pairs.iter().enumerate() {
        let y = f.top - 6.0 - 16.0 * j as f64;
        let (xa, xb) = (f.px(*a as f64 + 0.5), f.px(*b as f64 + 0.5));
        let _ = write!(
            out,
            "<path d=\"M{xa:.1} {:.1}V{y:.1}H{xb:.1}V{:.1}\" stroke=\"#1a1a1a\" fill=\"none\"/>\
             <text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\" class=\"mark\">{mark}</text>",
            y + 5.0,
            y + 5.0,
            (xa + xb) / 2.0,
            y - 2.0
        );
    }
    let _ = write!(
        out,
        "</svg><figcaption>{} (n = {}). Error bars: 95% CI of the mean. Brackets: \
         Bonferroni-corrected paired t-tests, {}.</figcaption>",
        esc(&title),
        res.n,
        legend_marks()
    );
    bar_data(out, res);
    out.push_str("</figure>\n");
}

/// `* p < .05, ** p < .01, *** p < .001`.
fn legend_marks() -> String {
    let marks: Vec<String> = SIGNIFICANCE
        .iter()
        .rev()
        .map(|(level, mark)| {
            format!(
                "{mark} p &lt; {}",
                level.to_string().trim_start_matches('0')
            )
        })
        .collect();
    marks.join(", ")
}

/// The numbers behind a bar chart.
fn bar_data(out: &mut String, res: &MeasureResult) {
    let d = res.decimals;
    let _ = write!(
        out,
        "<details><summary>Data</summary>{}<table><thead><tr><th scope=\"col\">Strategy</th>\
         <th scope=\"col\">Mean</th><th scope=\"col\">SD</th><th scope=\"col\">SE</th>\
         <th scope=\"col\">95% CI</th></tr></thead><tbody>",
        scroll_box(&format!("Data: {}", res.label))
    );
    for x in &res.descriptives {
        let _ = write!(
            out,
            "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>[{}, {}]</td></tr>",
            esc(x.strategy),
            fmt_num(x.mean, d),
            fmt_num(x.sd, d),
            fmt_num(x.se, d + 1),
            fmt_num(x.ci_low, d),
            fmt_num(x.ci_high, d)
        );
    }
    out.push_str(
        "</tbody></table><table><thead><tr><th scope=\"col\">Pair</th><th scope=\"col\">Difference</th>\
         <th scope=\"col\">SE</th><th scope=\"col\">95% CI (Bonferroni)</th><th scope=\"col\">p (Bonferroni)</th>\
         <th scope=\"col\">d<sub>z</sub></th></tr></thead><tbody>",
    );
    for p in &res.pairwise {
        let _ = write!(
            out,
            "<tr><td>{} - {}</td><td>{}</td><td>{}</td><td>[{}, {}]</td><td>{}</td><td>{}</td></tr>",
            esc(p.a),
            esc(p.b),
            fmt_num(p.mean_difference, d + 1),
            fmt_num(p.se, d + 1),
            fmt_num(p.ci_low, d + 1),
            fmt_num(p.ci_high, d + 1),
            esc(fmt_p(p.p_bonferroni).trim_start_matches("= ")),
            fmt_num(p.d_z, 2)
        );
    }
    out.push_str("</tbody></table></div></details>");
}

fn bar_charts(out: &mut String, r: &Report) {
    out.push_str(
        "<section aria-labelledby=\"h-bars\"><h2 id=\"h-bars\">Each measure by strategy</h2><div class=\"figures\">",
    );
    let rows = r
        .measures
        .iter()
        .map(|m| brackets(r, m).len())
        .max()
        .unwrap_or(0);
    for (i, res) in r.measures.iter().enumerate() {
        bar_chart(out, r, res, i, rows);
    }
    out.push_str("</div></section>\n");
}

// ---- line charts over the sites ---------------------------------------------------------

/// One strategy's line: `(site, value)` and, for a band, `(site, low, high)`.
struct Line<'a> {
    k: usize,
    name: &'a str,
    points: Vec<(f64, f64)>,
    band: Vec<(f64, f64, f64)>,
}

fn path(f: &Frame, points: impl Iterator<Item = (f64, f64)>) -> String {
    let mut d = String::new();
    for (i, (x, y)) in points.enumerate() {
        let _ = write!(
            d,
            "{}{:.1} {:.1}",
            if i == 0 { "M" } else { "L" },
            f.px(x),
            f.py(y)
        );
    }
    d
}

/// A line chart of `lines` over sites `1..=sites`, `y` on `[y0, y1]`; with `legend`, the
/// strategies are named above the plot.
#[allow(clippy::too_many_arguments)]
fn line_chart(
    out: &mut String,
    f: &Frame,
    id: &str,
    title: &str,
    desc: &str,
    y_label: &str,
    lines: &[Line],
    legend: bool,
) {
    f.open(out, id, title, desc);
    f.y_axis(out, &ticks(f.y.0, f.y.1, 4.0), y_label);
    f.x_axis(out, "Site");
    let (xt, _) = ticks(f.x.0, f.x.1, 5.0);
    for x in xt.into_iter().filter(|x| *x >= f.x.0 && *x <= f.x.1) {
        let _ = write!(
            out,
            "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\">{x}</text>",
            f.px(x),
            f.h - f.bottom + 13.0
        );
    }
    // Every band first, so no band covers another strategy's line.
    for l in lines {
        let band: Vec<&(f64, f64, f64)> = l.band.iter().filter(|b| b.1.is_finite()).collect();
        if band.len() > 1 {
            let upper = path(f, band.iter().map(|b| (b.0, b.2)));
            let lower: Vec<String> = band
                .iter()
                .rev()
                .map(|b| format!("L{:.1} {:.1}", f.px(b.0), f.py(b.1)))
                .collect();
            let _ = write!(
                out,
                "<path d=\"{upper}{}Z\" fill=\"{}\" fill-opacity=\".15\" stroke=\"none\"/>",
                lower.concat(),
                COLOURS[l.k]
            );
        }
    }
    for l in lines {
        let _ = write!(
            out,
            "<path d=\"{}\" fill=\"none\" stroke=\"{}\" stroke-width=\"{}\" stroke-dasharray=\"{}\"/>",
            path(f, l.points.iter().copied()),
            COLOURS[l.k],
            if legend { 2.0 } else { 1.5 },
            DASHES[l.k]
        );
    }
    if legend {
        for (i, l) in lines.iter().enumerate() {
            let x = f.left + 8.0 + 120.0 * i as f64;
            let _ = write!(
                out,
                "<line x1=\"{x:.1}\" x2=\"{:.1}\" y1=\"10\" y2=\"10\" stroke=\"{}\" stroke-width=\"2\" \
                 stroke-dasharray=\"{}\"/><text x=\"{:.1}\" y=\"14\">{}</text>",
                x + 22.0,
                COLOURS[l.k],
                DASHES[l.k],
                x + 26.0,
                esc(l.name)
            );
        }
    }
    out.push_str("</svg>");
}

fn last_site(r: &Report) -> f64 {
    r.per_site
        .iter()
        .flat_map(|s| s.sites.last())
        .map(|p| p.site as f64 + 1.0)
        .fold(1.0, f64::max)
}

fn wide_frame(r: &Report, y: (f64, f64)) -> Frame {
    Frame {
        w: 640.0,
        h: 280.0,
        left: 52.0,
        right: 16.0,
        top: 26.0,
        bottom: 36.0,
        x: (1.0, last_site(r).max(2.0)),
        y,
    }
}

fn site_charts(out: &mut String, r: &Report) {
    out.push_str("<section aria-labelledby=\"h-sites\"><h2 id=\"h-sites\">Over the sites</h2>");
    let trust: Vec<Line> = r
        .per_site
        .iter()
        .enumerate()
        .map(|(k, s)| Line {
            k,
            name: s.strategy,
            points: rated(s)
                .map(|p| (p.site as f64 + 1.0, p.trust_mean))
                .collect(),
            band: rated(s)
                .map(|p| {
                    (
                        p.site as f64 + 1.0,
                        p.trust_mean - p.trust_sd,
                        p.trust_mean + p.trust_sd,
                    )
                })
                .collect(),
        })
        .collect();
    out.push_str("<figure>");
    line_chart(
        out,
        &wide_frame(r, (0.0, 1.0)),
        "trust-sites",
        "Trust after each site, per strategy",
        "Mean trust rating (0-1) after each site under each strategy over the participants in the tests; the shaded band is the mean plus or minus one SD.",
        "Trust (0-1)",
        &trust,
        true,
    );
    out.push_str(
        "<figcaption>Trust after each site: mean over the participants in the tests (line) and \
         mean ± 1 SD (band).</figcaption>",
    );
    site_data(out, r, "trust", |p| {
        format!(
            "{} ± {} (n = {})",
            fmt_num(p.trust_mean, 2),
            fmt_num(p.trust_sd, 2),
            p.n_rated
        )
    });
    out.push_str("</figure>\n<figure>");
    let agreement: Vec<Line> = r
        .per_site
        .iter()
        .enumerate()
        .map(|(k, s)| Line {
            k,
            name: s.strategy,
            points: s
                .sites
                .iter()
                .map(|p| (p.site as f64 + 1.0, p.agreement_rate))
                .collect(),
            band: Vec::new(),
        })
        .collect();
    line_chart(
        out,
        &wide_frame(r, (0.0, 1.0)),
        "agree-sites",
        "Agreement rate at each site, per strategy",
        "Share of the participants in the tests who followed the robot's recommendation at each site, under each strategy.",
        "Share who followed",
        &agreement,
        true,
    );
    out.push_str(
        "<figcaption>Agreement at each site: the share of participants who followed the \
         recommendation.</figcaption>",
    );
    site_data(out, r, "agreement", |p| {
        format!("{} (n = {})", fmt_num(p.agreement_rate, 2), p.n)
    });
    out.push_str("</figure></section>\n");
}

fn rated(s: &StrategySites) -> impl Iterator<Item = &super::SitePoint> {
    s.sites.iter().filter(|p| p.n_rated > 0)
}

/// The numbers behind a per-site chart: one row per site, one column per strategy.
fn site_data(out: &mut String, r: &Report, what: &str, cell: impl Fn(&super::SitePoint) -> String) {
    let _ = write!(
        out,
        "<details><summary>Data ({what} per site)</summary>{}<table><thead><tr><th scope=\"col\">Site</th>",
        scroll_box(&format!("Data: {what} per site"))
    );
    for s in &r.per_site {
        let _ = write!(out, "<th scope=\"col\">{}</th>", esc(s.strategy));
    }
    out.push_str("</tr></thead><tbody>");
    let last = last_site(r) as u32;
    for site in 0..last {
        let _ = write!(out, "<tr><td>{}</td>", site + 1);
        for s in &r.per_site {
            let c = s.sites.iter().find(|p| p.site == site).map(&cell);
            let _ = write!(out, "<td>{}</td>", c.unwrap_or_else(|| "-".into()));
        }
        out.push_str("</tr>");
    }
    out.push_str("</tbody></table></div></details>");
}

// ---- each participant -------------------------------------------------------------------

fn participant_name(p: &ParticipantOut) -> String {
    match &p.participant_id {
        Some(id) => format!("{id} (session {})", p.session_id),
        None => format!("session {}", p.session_id),
    }
}

fn participant_lines(p: &ParticipantOut, strategies: &[&'static str; 3]) -> Vec<Line<'static>> {
    p.trust_by_site
        .iter()
        .enumerate()
        .map(|(k, ratings)| Line {
            k,
            name: strategies[k],
            points: ratings
                .iter()
                .enumerate()
                .filter_map(|(i, r)| r.map(|r| (i as f64 + 1.0, r)))
                .collect(),
            band: Vec::new(),
        })
        .collect()
}

fn participants(out: &mut String, r: &Report) {
    out.push_str(
        "<section aria-labelledby=\"h-each\"><h2 id=\"h-each\">Each participant's trust</h2>\
         <p class=\"note\">Trust after each site, one panel per analyzed participant; colours and \
         dashes as above.",
    );
    for k in 0..3 {
        let _ = write!(
            out,
            " <svg width=\"26\" height=\"8\" aria-hidden=\"true\" class=\"swatch\"><line x1=\"0\" x2=\"26\" y1=\"4\" y2=\"4\" stroke=\"{}\" stroke-width=\"2\" stroke-dasharray=\"{}\"/></svg> {}",
            COLOURS[k],
            DASHES[k],
            esc(r.strategies[k])
        );
    }
    out.push_str(".</p><div class=\"multiples\">");
    for (i, p) in r.per_participant.iter().enumerate() {
        let name = participant_name(p);
        let excluded = if p.included {
            ""
        } else {
            " (not in the tests)"
        };
        let _ = write!(
            out,
            "<figure><h3>{}<span class=\"note\">{excluded}</span></h3>",
            esc(&name)
        );
        let f = Frame {
            w: 200.0,
            h: 130.0,
            left: 34.0,
            right: 12.0,
            top: 6.0,
            bottom: 30.0,
            x: (1.0, last_site(r).max(2.0)),
            y: (0.0, 1.0),
        };
        line_chart(
            out,
            &f,
            &format!("p{i}"),
            &format!("Trust of {name}{excluded}"),
            "Trust rating after each site under each strategy.",
            "Trust",
            &participant_lines(p, &r.strategies),
            false,
        );
        out.push_str("</figure>");
    }
    out.push_str("</div>");
    participant_data(out, r);
    out.push_str("</section>\n");
}

/// The numbers behind the panels: one row per participant and strategy, one column per site.
fn participant_data(out: &mut String, r: &Report) {
    let last = last_site(r) as usize;
    let _ = write!(
        out,
        "<details><summary>Data (each participant's ratings)</summary>{}<table><thead>\
         <tr><th scope=\"col\">Participant</th><th scope=\"col\">Strategy</th>",
        scroll_box("Data: each participant's ratings")
    );
    for site in 1..=last {
        let _ = write!(out, "<th scope=\"col\">{site}</th>");
    }
    out.push_str("</tr></thead><tbody>");
    for p in &r.per_participant {
        for (k, ratings) in p.trust_by_site.iter().enumerate() {
            let _ = write!(
                out,
                "<tr><td>{}</td><td>{}</td>",
                esc(&participant_name(p)),
                esc(r.strategies[k])
            );
            for site in 0..last {
                let v = ratings.get(site).copied().flatten();
                let _ = write!(out, "<td>{}</td>", v.map_or("-".into(), |v| fmt_num(v, 2)));
            }
            out.push_str("</tr>");
        }
    }
    out.push_str("</tbody></table></div></details>");
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn escapes_markup_and_quotes() {
        assert_eq!(
            esc("<script>alert('x')</script>&\""),
            "&lt;script&gt;alert(&#39;x&#39;)&lt;/script&gt;&amp;&quot;"
        );
    }

    #[test]
    fn ticks_are_nice_and_cover_the_range() {
        let (t, d) = ticks(0.0, 0.93, 4.0);
        let labels: Vec<String> = t.iter().map(|x| fmt_num(*x, d)).collect();
        assert_eq!(labels, ["0.0", "0.5", "1.0"]);
        let (t, d) = ticks(1.0, 7.0, 4.0);
        assert_eq!((t, d), (vec![0.0, 2.0, 4.0, 6.0, 8.0], 0));
        let (t, d) = ticks(0.0, 37.0, 4.0);
        assert_eq!(t, vec![0.0, 10.0, 20.0, 30.0, 40.0]);
        assert_eq!(d, 0);
    }
}
