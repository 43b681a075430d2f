//! The columns of the export's CSV tables, each with its type, unit, allowed values and
//! meaning: the one list the table writers (the collector's `export` module) take their
//! headers from and the codebook (`GET /api/v1/codebook`, `trustaware codebook`,
//! `docs/codebook.md`) is written from, so the two cannot disagree. A test
//! (`tests/collector/codebook.rs`) checks every cell of an export against its column.

use crate::strategy::Strategy;

/// What a column holds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Type {
    /// Free text (made safe for spreadsheets unless `raw=true`, see the export's `text_cell`).
    Text,
    /// A whole number.
    Integer,
    /// A number, with an optional range `[min, max]`.
    Number(Option<(f64, f64)>),
    /// `true` or `false`.
    Boolean,
    /// One of the listed values.
    Category(&'static [&'static str]),
    /// Values of the list joined by `|`.
    List(&'static [&'static str]),
}

impl Type {
    /// The type's name in the codebook.
    pub fn name(self) -> &'static str {
        match self {
            Type::Text => "text",
            Type::Integer => "integer",
            Type::Number(_) => "number",
            Type::Boolean => "boolean",
            Type::Category(_) => "category",
            Type::List(_) => "list",
        }
    }

    /// The allowed values as the codebook states them (empty: any of the type).
    pub fn allowed(self) -> String {
        match self {
            Type::Number(Some((lo, hi))) if hi.is_infinite() => format!("{lo} or more"),
            Type::Number(Some((lo, hi))) => format!("{lo} to {hi}"),
            Type::Boolean => "true, false".to_string(),
            Type::Category(v) => v.join(", "),
            Type::List(v) => format!("{} joined by |", v.join(", ")),
            _ => String::new(),
        }
    }

    /// Whether `cell` (not empty) is a value of this type, with the reason if not.
    pub fn check(self, cell: &str) -> Result<(), String> {
        let number = || {
            cell.parse::<f64>()
                .map_err(|_| format!("{cell:?} is not a number"))
        };
        match self {
            Type::Text => Ok(()),
            Type::Integer => cell
                .parse::<i64>()
                .map(drop)
                .map_err(|_| format!("{cell:?} is not an integer")),
            Type::Number(range) => {
                let x = number()?;
                match range {
                    Some((lo, hi)) if !(lo..=hi).contains(&x) => {
                        Err(format!("{x} is outside {lo} to {hi}"))
                    }
                    _ => Ok(()),
                }
            }
            Type::Boolean => match cell {
                "true" | "false" => Ok(()),
                _ => Err(format!("{cell:?} is not true or false")),
            },
            Type::Category(v) => v
                .contains(&cell)
                .then_some(())
                .ok_or_else(|| format!("{cell:?} is not one of {}", v.join(", "))),
            Type::List(v) => cell.split('|').try_for_each(|x| Type::Category(v).check(x)),
        }
    }
}

/// One column of a table.
#[derive(Clone, Debug, PartialEq)]
pub struct Column {
    /// Its header.
    pub name: String,
    /// What it holds.
    pub ty: Type,
    /// The unit of a number (empty when it has none).
    pub unit: &'static str,
    /// Whether a cell may be empty (a missing value).
    pub optional: bool,
    /// What it means.
    pub meaning: String,
}

fn col(name: &str, ty: Type, unit: &'static str, meaning: &str) -> Column {
    Column {
        name: name.to_string(),
        ty,
        unit,
        optional: false,
        meaning: meaning.to_string(),
    }
}

/// The same column, which may be empty.
fn opt(mut c: Column) -> Column {
    c.optional = true;
    c
}

/// One CSV table of the export.
#[derive(Clone, Debug, PartialEq)]
pub struct Table {
    /// Its name (`table=` in the export's query).
    pub name: &'static str,
    /// What one row is.
    pub row: &'static str,
    /// Its columns in order, the session's first.
    pub columns: Vec<Column>,
}

impl Table {
    /// The header row.
    pub fn header(&self) -> Vec<&str> {
        self.columns.iter().map(|c| c.name.as_str()).collect()
    }
}

const STRATEGIES: &[&str] = &["non-learner", "non-adaptive", "adaptive"];
const UNIT: Option<(f64, f64)> = Some((0.0, 1.0));
const PCT: Option<(f64, f64)> = Some((0.0, 100.0));
const NONNEG: Option<(f64, f64)> = Some((0.0, f64::INFINITY));
const INSTRUMENTS: &[&str] = &[
    "demographics",
    "propensity_to_trust",
    "personality",
    "decision_style",
    "muir_trust",
    "reliance_intentions",
    "nasa_tlx",
    "custom",
];
const EXCLUSIONS: &[&str] = &[
    "no_trials",
    "mixed_strategies",
    "repeated_site",
    "summary_contradicts_trials",
    "repeated_strategy",
    "unmeasurable",
];

/// The columns every table starts with: who and which session.
pub fn session_columns() -> Vec<Column> {
    vec![
        col(
            "session_id",
            Type::Text,
            "",
            "The session's id (one per participant and attempt).",
        ),
        col(
            "study_id",
            Type::Text,
            "",
            "The study's id, as in the study file.",
        ),
        col(
            "platform",
            Type::Text,
            "",
            "Where the participant came from (`prolific`, `mturk`, `sona`, `direct`, ...).",
        ),
        col(
            "participant_id",
            Type::Text,
            "",
            "The participant's id on that platform.",
        ),
        col(
            "condition_order",
            Type::List(STRATEGIES),
            "",
            "The order of the three strategies the page ran (its last `session_meta`; the assigned order if it sent none).",
        ),
        col(
            "order_row",
            Type::Integer,
            "",
            "The Latin-square row the collector assigned (0, 1 or 2).",
        ),
        col(
            "assigned_order",
            Type::List(STRATEGIES),
            "",
            "The order of that row.",
        ),
        col(
            "completed",
            Type::Boolean,
            "",
            "Whether the session completed (its records met the completion rule).",
        ),
        opt(col(
            "simulated",
            Type::Boolean,
            "",
            "Whether a simulated participant played it (`?simulate=1` or the in-silico pilot); empty when the page sent no `session_meta`.",
        )),
        col(
            "session_excluded",
            Type::Boolean,
            "",
            "Whether the researcher excluded the session (the console, or `POST /api/v1/admin/sessions/{id}/exclusion`); `trustaware analyze` leaves it out.",
        ),
        opt(col(
            "session_exclusion_reason",
            Type::Text,
            "",
            "The reason the researcher gave.",
        )),
    ]
}

fn with_session(rest: Vec<Column>) -> Vec<Column> {
    let mut c = session_columns();
    c.extend(rest);
    c
}

fn seq() -> Column {
    col(
        "seq",
        Type::Integer,
        "",
        "The record's position in the session's stream, from 0.",
    )
}

fn attempt() -> Column {
    col(
        "attempt",
        Type::Integer,
        "",
        "The participant's attempt the record belongs to, from 0 (a restart without the page's saved state is a new attempt).",
    )
}

fn mission() -> Column {
    col(
        "mission",
        Type::Integer,
        "",
        "The mission's position in the session, from 0 (the practice is not a mission).",
    )
}

fn strategy() -> Column {
    col(
        "strategy",
        Type::Category(STRATEGIES),
        "",
        "The agent's strategy in the mission.",
    )
}

fn order_position() -> Column {
    col(
        "order_position",
        Type::Integer,
        "",
        "The mission's position counted from 1.",
    )
}

fn received_at() -> Column {
    col(
        "received_at_ms",
        Type::Integer,
        "ms since 1970-01-01 UTC",
        "When the collector stored the record.",
    )
}

/// The trials table.
pub fn trials() -> Table {
    let theta = |p: &str, what: &str| {
        col(
            &format!("agent_theta_hat_{p}"),
            Type::Number(NONNEG),
            "",
            &format!(
                "The agent's estimate of the participant's trust parameter {what} at the site."
            ),
        )
    };
    let c = vec![
        seq(),
        attempt(),
        mission(),
        strategy(),
        order_position(),
        col("site", Type::Integer, "", "The search site, from 0."),
        col(
            "reading",
            Type::Number(UNIT),
            "",
            "The drone's threat reading shown at the site.",
        ),
        col(
            "threat",
            Type::Boolean,
            "",
            "Whether the site held a threat (ground truth).",
        ),
        col(
            "recommendation",
            Type::Category(&["0", "1"]),
            "",
            "What the agent recommended: 1 deploy the armored robot, 0 go without it.",
        ),
        col(
            "action",
            Type::Category(&["0", "1"]),
            "",
            "What the participant chose: 1 deploy the armored robot, 0 go without it.",
        ),
        col(
            "followed",
            Type::Boolean,
            "",
            "Whether the action was the recommendation.",
        ),
        col(
            "health_before",
            Type::Number(NONNEG),
            "health points",
            "Health before the site.",
        ),
        col(
            "health_after",
            Type::Number(NONNEG),
            "health points",
            "Health after the site.",
        ),
        col(
            "time_before_s",
            Type::Number(NONNEG),
            "s",
            "Mission time spent before the site.",
        ),
        col(
            "time_after_s",
            Type::Number(NONNEG),
            "s",
            "Mission time spent after the site.",
        ),
        opt(col(
            "response_time_ms",
            Type::Number(NONNEG),
            "ms",
            "From the recommendation shown to the choice (empty in the in-silico pilot).",
        )),
        opt(col(
            "trust_rating",
            Type::Number(UNIT),
            "",
            "The participant's trust rating after the site (the 0-100 slider divided by 100).",
        )),
        col(
            "agent_trust_estimate",
            Type::Number(UNIT),
            "",
            "The agent's estimate of the participant's trust at the site (mean).",
        ),
        theta("alpha0", "alpha0"),
        theta("beta0", "beta0"),
        theta("ws", "w_s (trust gained on a success)"),
        theta("wf", "w_f (trust lost on a failure)"),
        col(
            "agent_health_weight_estimate",
            Type::Number(UNIT),
            "",
            "The agent's estimate of the participant's health weight (the IRL posterior mean; the robot's own weight for the non-learner).",
        ),
        col(
            "agent_robot_health_weight",
            Type::Number(UNIT),
            "",
            "The health weight the agent optimized.",
        ),
        col(
            "agent_q0",
            Type::Number(None),
            "",
            "The agent's value of recommending to go without the robot.",
        ),
        col(
            "agent_q1",
            Type::Number(None),
            "",
            "The agent's value of recommending the robot.",
        ),
        opt(col(
            "agent_fit_iterations",
            Type::Integer,
            "",
            "Newton iterations of the agent's last trust fit (empty before the first rating).",
        )),
        opt(col(
            "agent_fit_gradient_norm",
            Type::Number(NONNEG),
            "",
            "Norm of the projected gradient at the end of that fit.",
        )),
        opt(col(
            "agent_fit_converged",
            Type::Boolean,
            "",
            "Whether that fit met a stopping rule.",
        )),
        received_at(),
    ];
    Table {
        name: "trials",
        row: "one search site of one mission",
        columns: with_session(c),
    }
}

/// The questionnaires table.
pub fn questionnaires() -> Table {
    let c = vec![
        seq(),
        col(
            "instrument",
            Type::Category(INSTRUMENTS),
            "",
            "The questionnaire the item belongs to.",
        ),
        opt(mission()),
        opt(strategy()),
        opt(order_position()),
        col(
            "item_index",
            Type::Integer,
            "",
            "The item's position in the questionnaire, from 0.",
        ),
        col(
            "item_id",
            Type::Text,
            "",
            "The item's id in the study config.",
        ),
        opt(col(
            "value",
            Type::Text,
            "",
            "The answer: a number on the item's scale, or text (empty when skipped).",
        )),
        opt(col(
            "min",
            Type::Number(None),
            "",
            "The lowest value of the item's scale.",
        )),
        opt(col(
            "max",
            Type::Number(None),
            "",
            "The highest value of the item's scale.",
        )),
        opt(col(
            "reverse",
            Type::Boolean,
            "",
            "Whether the item is reverse-keyed (scored as min + max - value).",
        )),
        opt(col(
            "subscale",
            Type::Text,
            "",
            "The subscale the item counts toward.",
        )),
        opt(col(
            "response_time_ms",
            Type::Number(NONNEG),
            "ms",
            "Time on the item.",
        )),
        opt(col(
            "other_text",
            Type::Text,
            "",
            "What was typed for a choice's \"other\" option.",
        )),
        opt(col(
            "attention_expected",
            Type::Text,
            "",
            "For an attention-check item, the answer it asks for.",
        )),
        opt(col(
            "attention_passed",
            Type::Boolean,
            "",
            "For an attention-check item, whether the answer was it.",
        )),
    ];
    Table {
        name: "questionnaires",
        row: "one item of one questionnaire",
        columns: with_session(c),
    }
}

/// The per-mission measures after the mission's identity in [`missions`], which the wide
/// table spreads over the strategies.
fn mission_measures() -> Vec<Column> {
    vec![
        col("sites", Type::Integer, "", "Sites played."),
        opt(col(
            "agreements",
            Type::Integer,
            "",
            "Sites where the participant followed the recommendation.",
        )),
        opt(col(
            "initial_trust_rating",
            Type::Number(UNIT),
            "",
            "The trust rating given before the first site.",
        )),
        opt(col(
            "average_trust",
            Type::Number(UNIT),
            "",
            "Mean of the post-site trust ratings.",
        )),
        opt(col(
            "end_trust",
            Type::Number(UNIT),
            "",
            "The last trust rating of the mission.",
        )),
        opt(col(
            "health_left_pct",
            Type::Number(PCT),
            "%",
            "Health left at the end, percent of the starting health.",
        )),
        opt(col(
            "unsearched_sites",
            Type::Integer,
            "",
            "Sites the clock left unsearched (each counts in the score as a threat met without the RARV); 0 for a mission recorded before the score counted them.",
        )),
        opt(col(
            "health_scored_pct",
            Type::Number(PCT),
            "%",
            "The health the score counts: health_left_pct less the health loss of a threat for each unsearched site, at least 0.",
        )),
        opt(col(
            "time_spent_pct",
            Type::Number(NONNEG),
            "%",
            "Mission time spent, percent of the time limit.",
        )),
        col(
            "time_limit_s",
            Type::Number(NONNEG),
            "s",
            "The mission clock's limit.",
        ),
        opt(col(
            "reported_health_weight",
            Type::Number(UNIT),
            "",
            "The health weight the participant reported on the preference slider before the mission.",
        )),
        opt(col(
            "performance",
            Type::Number(Some((-1e4, 100.0))),
            "",
            "reported_health_weight x health_scored_pct + (1 - reported_health_weight) x (100 - time_spent_pct), from the trials.",
        )),
        opt(col(
            "page_performance",
            Type::Number(Some((-1e4, 100.0))),
            "",
            "The performance the page's mission_summary stated (equal to performance unless the records disagree).",
        )),
        col(
            "excluded",
            Type::Boolean,
            "",
            "Whether the mission is left out of the analysis (the measures are then empty).",
        ),
        opt(col(
            "exclusion",
            Type::Category(EXCLUSIONS),
            "",
            "Why, as a code.",
        )),
        opt(col("exclusion_reason", Type::Text, "", "Why, in words.")),
        opt(col(
            "decision_cost_health",
            Type::Number(NONNEG),
            "",
            "The cost of a threat met without the RARV the agent planned and judged with (the study's decision scale; the mission summary's).",
        )),
        opt(col(
            "decision_cost_time",
            Type::Number(NONNEG),
            "",
            "The cost of deploying the RARV the agent planned and judged with.",
        )),
        opt(col(
            "break_even_weight",
            Type::Number(UNIT),
            "",
            "decision_cost_time / (decision_cost_health + decision_cost_time): the health weight above which the agent's scale favours protecting at a threat.",
        )),
        opt(col(
            "drone_concentration",
            Type::Number(NONNEG),
            "",
            "a + b of the drone's reading distributions Beta(a, b) over a threat and Beta(b, a) over a clear site (32: the paper's Beta(28, 4)).",
        )),
        opt(col(
            "threat_belief",
            Type::Category(&["reading", "posterior"]),
            "",
            "What the agent took a reading to mean: the threat probability itself, or P(threat | reading) under the drone's distributions.",
        )),
    ]
}

/// The missions table.
pub fn missions() -> Table {
    let mut c = vec![
        attempt(),
        mission(),
        opt(col(
            "ended_by",
            Type::Category(&["sites", "clock"]),
            "",
            "Why the mission ended: every site played, or the clock ran out.",
        )),
        opt(strategy()),
        order_position(),
    ];
    c.extend(mission_measures());
    Table {
        name: "missions",
        row: "one mission of the session's last attempt",
        columns: with_session(c),
    }
}

/// The measures of [`missions`] that the wide table spreads, one column per strategy.
pub fn wide_measures() -> Vec<Column> {
    mission_measures()
        .into_iter()
        .filter(|c| {
            !matches!(
                c.name.as_str(),
                "page_performance"
                    | "exclusion_reason"
                    | "decision_cost_health"
                    | "decision_cost_time"
                    | "break_even_weight"
                    | "drone_concentration"
                    | "threat_belief"
            )
        })
        .collect()
}

/// The column of the wide table for `measure` under `s` (`average_trust_non_learner`).
pub fn wide_name(measure: &str, s: Strategy) -> String {
    format!("{measure}_{}", s.name().replace('-', "_"))
}

/// The wide table: one row per session, the per-mission measures by strategy.
pub fn wide() -> Table {
    let mut c = vec![attempt()];
    for s in Strategy::ALL {
        for m in wide_measures() {
            c.push(Column {
                name: wide_name(&m.name, s),
                optional: true,
                meaning: format!("{} With the {} agent.", m.meaning, s.name()),
                ..m
            });
        }
    }
    Table {
        name: "wide",
        row: "one session: its last attempt's missions side by side (empty where that strategy's mission is missing)",
        columns: with_session(c),
    }
}

/// The sessions table.
pub fn sessions() -> Table {
    let ms = "ms since 1970-01-01 UTC";
    let c = vec![
        col(
            "attempt",
            Type::Integer,
            "",
            "The participant's attempt number, from 0 (a later attempt is a session opened without the earlier one's token).",
        ),
        col(
            "created_at_ms",
            Type::Integer,
            ms,
            "When the session was opened.",
        ),
        col(
            "last_seen_at_ms",
            Type::Integer,
            ms,
            "When a record last arrived.",
        ),
        opt(col(
            "completed_at_ms",
            Type::Integer,
            ms,
            "When it completed.",
        )),
        col(
            "duration_s",
            Type::Number(NONNEG),
            "s",
            "From opening to completion (to the last record when not completed).",
        ),
        col("records", Type::Integer, "", "Records stored."),
        opt(col(
            "app_version",
            Type::Text,
            "",
            "The study page's version.",
        )),
        opt(col(
            "config_hash",
            Type::Text,
            "",
            "The hash of the study config the page ran.",
        )),
        opt(col(
            "user_agent",
            Type::Text,
            "",
            "The browser's user agent.",
        )),
        opt(col(
            "window_width",
            Type::Integer,
            "CSS px",
            "The browser window's width when the session started.",
        )),
        opt(col("window_height", Type::Integer, "CSS px", "Its height.")),
        col(
            "tab_hidden_count",
            Type::Integer,
            "",
            "Times the page was hidden during a mission (`clock_paused` events; recorded when the study pauses the clock in a hidden tab).",
        ),
        col(
            "tab_hidden_ms",
            Type::Number(NONNEG),
            "ms",
            "Their total duration.",
        ),
        col(
            "problem_events",
            Type::Integer,
            "",
            "The session's events the console reports as problems (`seq_conflict`, `storage_unavailable`, `restarted_without_local_state`, `speed_ignored`); the console (`GET /api/v1/admin/events`) also flags a config hash unlike the study file's and a completion with data missing.",
        ),
        opt(col(
            "problem_kinds",
            Type::List(&super::admin::PROBLEM_EVENTS),
            "",
            "Which of them, each once.",
        )),
    ];
    Table {
        name: "sessions",
        row: "one session",
        columns: with_session(c),
    }
}

/// The events table.
pub fn events() -> Table {
    let c = vec![
        seq(),
        attempt(),
        col(
            "name",
            Type::Text,
            "",
            "What happened (`mission_start`, `clock_paused`, `seq_conflict`, `storage_unavailable`, ...; docs/study.md lists them).",
        ),
        opt(col(
            "mission",
            Type::Integer,
            "",
            "The mission it happened in, when the event says.",
        )),
        opt(col(
            "client_ts",
            Type::Integer,
            "ms since 1970-01-01 UTC",
            "When the page recorded it (the participant's clock).",
        )),
        received_at(),
        col("data", Type::Text, "", "The whole event as JSON."),
    ];
    Table {
        name: "events",
        row: "one paradata event",
        columns: with_session(c),
    }
}

/// Every table, in the codebook's order.
pub fn tables() -> Vec<Table> {
    vec![
        trials(),
        questionnaires(),
        missions(),
        wide(),
        sessions(),
        events(),
    ]
}

/// The codebook as CSV: one row per column of every table.
pub fn codebook_csv() -> String {
    let mut w = csv::Writer::from_writer(Vec::new());
    let header = [
        "table",
        "column",
        "type",
        "unit",
        "allowed_values",
        "may_be_empty",
        "meaning",
    ];
    w.write_record(header).expect("a Vec takes the write");
    for t in tables() {
        for c in &t.columns {
            let optional = c.optional.to_string();
            let allowed = c.ty.allowed();
            let row = [
                t.name,
                &c.name,
                c.ty.name(),
                c.unit,
                &allowed,
                &optional,
                &c.meaning,
            ];
            w.write_record(row).expect("a Vec takes the write");
        }
    }
    String::from_utf8(w.into_inner().expect("a Vec takes the flush")).expect("the cells are text")
}

/// The codebook as Markdown: a section per table.
pub fn codebook_markdown() -> String {
    let mut out = String::from(
        "# Codebook of the export\n\n\
         Generated by `trustaware codebook --format md` from the column list the export writes \
         its headers from (`crate/src/collector/columns.rs`); do not edit by hand. Every CSV \
         table (`GET /api/v1/export?format=csv&table=NAME`) starts with the session's columns. \
         An empty cell is a missing value; booleans are `true`/`false`.\n",
    );
    let cell = |s: &str| s.replace('|', "\\|");
    for t in tables() {
        out.push_str(&format!("\n## `{}`: {}\n\n", t.name, t.row));
        out.push_str("| column | type | unit | allowed values | may be empty | meaning |\n");
        out.push_str("|---|---|---|---|---|---|\n");
        for c in &t.columns {
            out.push_str(&format!(
                "| `{}` | {} | {} | {} | {} | {} |\n",
                c.name,
                c.ty.name(),
                cell(c.unit),
                cell(&c.ty.allowed()),
                if c.optional { "yes" } else { "no" },
                cell(&c.meaning),
            ));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn column_names_are_unique_per_table() {
        for t in tables() {
            let mut names = t.header();
            names.sort_unstable();
            let n = names.len();
            names.dedup();
            assert_eq!(names.len(), n, "{}", t.name);
        }
    }

    #[test]
    fn types_accept_their_values_and_refuse_others() {
        assert!(Type::Integer.check("12").is_ok());
        assert!(Type::Integer.check("1.5").is_err());
        assert!(Type::Number(UNIT).check("0.5").is_ok());
        assert!(Type::Number(UNIT).check("1.5").is_err());
        assert!(Type::Boolean.check("TRUE").is_err());
        assert!(Type::List(STRATEGIES).check("adaptive|non-learner").is_ok());
        assert!(Type::List(STRATEGIES).check("adaptive|robot").is_err());
        assert!(Type::Category(&["0", "1"]).check("2").is_err());
    }

    #[test]
    fn the_wide_table_has_every_measure_for_every_strategy() {
        let wide = wide();
        for s in Strategy::ALL {
            for m in wide_measures() {
                let name = wide_name(&m.name, s);
                assert!(wide.header().contains(&name.as_str()), "{name}");
            }
        }
        assert!(wide.header().contains(&"average_trust_non_learner"));
    }

    #[test]
    fn the_markdown_codebook_lists_every_column_once_per_table() {
        let md = codebook_markdown();
        let rows = md.lines().filter(|l| l.starts_with("| `")).count();
        let columns: usize = tables().iter().map(|t| t.columns.len()).sum();
        assert_eq!(rows, columns);
        let csv_rows = codebook_csv().lines().count() - 1;
        assert_eq!(csv_rows, columns);
    }
}
