//! The replay check of `/complete`: a session's missions played again through the mission
//! engine the page runs ([`crate::study::StudyMissions::mission`], the same `Mission` and
//! `Agent` the wasm module wraps), fed the participant's own choices, deciding times and
//! ratings from the trial records, and every record compared with what the engine makes.
//!
//! What a session must show, per mission `0..3` of its last attempt
//! ([`crate::session::record_attempts`]), the first failure being the reason:
//!
//! 1. **Its start**: the last `mission_start` event of the mission, with the session's seed
//!    (the collector drew it when it opened the session; a pilot's own seed is taken as sent)
//!    and the strategy of the session's condition order.
//! 2. **Its trials**, in `seq` order, sites `0, 1, 2, ...`: each site is decided, chosen and
//!    rated on the engine with the record's action, its deciding time (the record's
//!    `time_before_s` less the clock before the site: the clock counts whole milliseconds, so
//!    this is exact), `response_time_ms` and `trust_rating`, and the trial the engine makes must
//!    equal the record **bit for bit** (every field, the agent's beliefs, posterior and fit
//!    diagnostics included). Native and wasm compute the same bits (`crate::special`: every
//!    transcendental function goes through `libm`; the browser suite pins it), and JSON carries
//!    an `f64` exactly (shortest round-trip text, parsed with `float_roundtrip`), so the
//!    tolerance is zero.
//! 3. **Its summary**: the last `mission_summary` equals the engine's (after the clock's
//!    time-out when the mission says it ended by the clock).
//! 4. **Real time** (live sessions only, [`Timing`]): the trials cannot arrive faster than they
//!    can be played. Each site takes the participant at least its deciding time plus the search
//!    animation (`search_s * search_playback` real seconds, which the page plays out), so the
//!    `j`-th trial of the session cannot be received before the session was opened plus
//!    [`Timing::slack`] of the sum of those minima over every trial up to it; and a mission's
//!    trials trickle in as they are played (the page sends each as it is made), so the first and
//!    the last of a mission arrive at least [`Timing::trickle`] of the minimum play between them
//!    apart. The collector's own receive times are used, never the page's.
//!
//! Pure: the caller reads the records and the session's facts; nothing here does I/O.

use serde_json::Value;

use crate::mission::{MissionPhase, MissionStart};
use crate::record::{MissionEnd, MissionSummary, RecordKind, TrialRecord};
use crate::session::{SessionData, record_attempts};
use crate::strategy::Strategy;
use crate::study::{MissionSlot, StudyMissions};

/// A stored record, as the replay reads it.
#[derive(Clone, Debug)]
pub struct StoredRecord {
    /// Its seq.
    pub seq: i64,
    /// Its kind's name.
    pub kind: String,
    /// Its data (JSON text).
    pub data: String,
    /// When the collector received it (ms since the epoch).
    pub received_ms: i64,
}

/// The bounds of the real-time rule.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Timing {
    /// The share of the minimum play time by which each trial must have arrived (since the
    /// session opened): 0.9, for the page's timers' granularity.
    pub slack: f64,
    /// The share of a mission's minimum play between its first and last trial that must pass
    /// between their arrivals: 0.5 (a participant offline for a stretch sends several trials
    /// at once when back).
    pub trickle: f64,
}

impl Default for Timing {
    fn default() -> Self {
        Timing {
            slack: 0.9,
            trickle: 0.5,
        }
    }
}

/// What the collector knows of the session, beside its records.
#[derive(Clone, Debug)]
pub struct SessionFacts {
    /// The seeds the collector drew at creation (`None`: a session made before it drew them,
    /// whose pages chose their own; those are taken as sent).
    pub seeds: Option<[u64; 3]>,
    /// The strategy of each mission position (the session's condition order).
    pub order: [Strategy; 3],
    /// A pilot (simulated) session: its own seeds are taken and the timing rule is not applied
    /// (its clock is the simulated person's, at `?speed=`), but its records must replay.
    pub pilot: bool,
    /// When the collector opened it (ms since the epoch).
    pub created_ms: i64,
}

/// Why a session fails the replay: the words after `reject: `.
pub type Rejection = String;

/// The first difference between two JSON values, as a dotted path and both values.
fn first_difference(
    path: &str,
    sent: &Value,
    replayed: &Value,
) -> Option<(String, String, String)> {
    match (sent, replayed) {
        (Value::Object(a), Value::Object(b)) => {
            let mut keys: Vec<&String> = a.keys().chain(b.keys()).collect();
            keys.sort();
            keys.dedup();
            for k in keys {
                let at = if path.is_empty() {
                    k.clone()
                } else {
                    format!("{path}.{k}")
                };
                let (x, y) = (
                    a.get(k).unwrap_or(&Value::Null),
                    b.get(k).unwrap_or(&Value::Null),
                );
                if let Some(d) = first_difference(&at, x, y) {
                    return Some(d);
                }
            }
            None
        }
        (Value::Array(a), Value::Array(b)) if a.len() == b.len() => a
            .iter()
            .zip(b)
            .enumerate()
            .find_map(|(i, (x, y))| first_difference(&format!("{path}[{i}]"), x, y)),
        // Numbers compare by value: 1 and 1.0 are one f64.
        (Value::Number(a), Value::Number(b)) if a.as_f64() == b.as_f64() => None,
        _ if sent == replayed => None,
        _ => Some((path.to_string(), short(sent), short(replayed))),
    }
}

fn short(v: &Value) -> String {
    let s = v.to_string();
    if s.chars().count() > 60 {
        format!("{}...", s.chars().take(60).collect::<String>())
    } else {
        s
    }
}

/// `sent` and `replayed` as JSON, or the reason naming the first field that differs.
fn compare<T: serde::Serialize>(what: &str, sent: &T, replayed: &T) -> Result<(), Rejection> {
    let (a, b) = (
        serde_json::to_value(sent).map_err(|e| e.to_string())?,
        serde_json::to_value(replayed).map_err(|e| e.to_string())?,
    );
    match first_difference("", &a, &b) {
        None => Ok(()),
        Some((field, x, y)) => Err(format!(
            "replay differs at {what}: `{field}` is {x} in the record, {y} in the replay"
        )),
    }
}

/// One mission's records of the attempt.
#[derive(Default)]
struct MissionRecords {
    start: Option<MissionStart>,
    trials: Vec<(i64, TrialRecord, i64)>,
    summary: Option<MissionSummary>,
}

/// Checks the session (see the [module docs](self)); `timing` `None` skips the real-time rule.
/// The reason names the mission (0-based, as the records number them) and the site.
pub fn verify(
    missions: &StudyMissions,
    facts: &SessionFacts,
    records: &[StoredRecord],
    timing: Option<Timing>,
) -> Result<(), Rejection> {
    let mut typed = Vec::with_capacity(records.len());
    for r in records {
        let Some(kind) = RecordKind::from_name(&r.kind) else {
            return Err(format!(
                "record seq {} has an unknown kind {:?}",
                r.seq, r.kind
            ));
        };
        let value: Value = serde_json::from_str(&r.data)
            .map_err(|e| format!("record seq {} is not JSON: {e}", r.seq))?;
        let data = SessionData::deserialize(kind, &value, &format!("seq {}", r.seq))
            .map_err(|e| format!("record {}", e.message()))?;
        typed.push((
            r,
            value,
            crate::record::Record {
                seq: r.seq,
                kind,
                data,
            },
        ));
    }
    let envelopes: Vec<_> = typed.iter().map(|(_, _, rec)| rec.clone()).collect();
    let attempt_of = record_attempts(&envelopes);
    let last = attempt_of.last().copied().unwrap_or(0);
    let mut by_mission: [MissionRecords; 3] = Default::default();
    for ((stored, value, rec), attempt) in typed.iter().zip(&attempt_of) {
        if *attempt != last {
            continue;
        }
        let slot = |m: u32| -> Result<usize, Rejection> {
            if m < 3 {
                Ok(m as usize)
            } else {
                Err(format!(
                    "record seq {} is of mission {m}, but the study has missions 0 to 2",
                    stored.seq
                ))
            }
        };
        match &rec.data {
            SessionData::Trial(t) => {
                by_mission[slot(t.mission)?].trials.push((
                    stored.seq,
                    t.clone(),
                    stored.received_ms,
                ));
            }
            SessionData::MissionSummary(s) => {
                by_mission[slot(s.mission)?].summary = Some(s.clone())
            }
            SessionData::Event(e) if e.name == "mission_start" => {
                let start: MissionStart = serde_json::from_value(value.clone()).map_err(|e| {
                    format!(
                        "the mission_start event of seq {} is unreadable: {e}",
                        stored.seq
                    )
                })?;
                // The practice's start (no mission) is no mission of the session.
                if let Some(m) = start.mission {
                    by_mission[slot(m)?].start = Some(start);
                }
            }
            _ => {}
        }
    }

    let playback = missions.mission.search_playback;
    // The minimum real milliseconds of play so far, over the session's trials in play order.
    let mut played_min_ms = 0.0f64;
    for (m, recs) in by_mission.iter().enumerate() {
        let at = |what: &str| format!("mission {m}{what}");
        let start = recs
            .start
            .as_ref()
            .ok_or_else(|| at(" has no mission_start event"))?;
        if start.strategy != facts.order[m] {
            return Err(format!(
                "mission {m} was played with strategy {}, but the session's order has {} there",
                start.strategy.name(),
                facts.order[m].name()
            ));
        }
        let seed = match (facts.pilot, facts.seeds) {
            (false, Some(seeds)) => {
                if start.seed != seeds[m] {
                    return Err(format!(
                        "mission {m} was played on seed {}, not this session's seed {}",
                        start.seed, seeds[m]
                    ));
                }
                seeds[m]
            }
            _ => start.seed,
        };
        let mut engine = missions
            .mission(MissionSlot::Position(m as u32), start.strategy, seed)
            .map_err(|e| format!("mission {m} cannot be made: {}", e.message()))?;
        let began = engine
            .begin(start.reported_health_weight, start.initial_trust_rating)
            .map_err(|e| format!("mission {m}'s start is refused by the engine: {e}"))?;
        compare(&at(" start"), start, &began)?;
        let mut first_arrival: Option<(i64, f64)> = None;
        for (k, (seq, trial, received_ms)) in recs.trials.iter().enumerate() {
            let site_at = format!("mission {m} site {k}");
            if trial.site != k as u32 {
                return Err(format!(
                    "{site_at}: the trial of seq {seq} is of site {} (trials reordered, \
                     repeated or missing)",
                    trial.site
                ));
            }
            let view = engine
                .decide()
                .map_err(|e| format!("{site_at}: the engine refuses the site: {e}"))?;
            if view.phase == MissionPhase::Ended {
                return Err(format!("{site_at}: the mission had already ended"));
            }
            let clock_ms = (view.elapsed_s * 1000.0).round();
            let before_ms = (trial.time_before_s * 1000.0).round();
            let deciding_ms = before_ms - clock_ms;
            if deciding_ms < 0.0 {
                return Err(format!(
                    "{site_at}: `time_before_s` is {} but the clock was at {} s after the \
                     previous site",
                    trial.time_before_s, view.elapsed_s
                ));
            }
            let view = engine
                .choose(trial.action, deciding_ms, trial.response_time_ms)
                .map_err(|e| format!("{site_at}: the engine refuses the choice: {e}"))?;
            if view.phase == MissionPhase::Ended {
                return Err(format!(
                    "{site_at}: the choice came after the mission clock ran out"
                ));
            }
            let search_s = view.outcome.as_ref().map_or(0.0, |o| o.search_s);
            let Some(rating) = trial.trust_rating else {
                return Err(format!("{site_at}: the trial has no trust rating"));
            };
            let replayed = engine
                .rate(rating)
                .map_err(|e| format!("{site_at}: the engine refuses the rating: {e}"))?;
            compare(&site_at, trial, &replayed)?;

            // Real time: deciding (real ms for a live participant) and the search's animation.
            let site_min_ms = deciding_ms + search_s * 1000.0 * playback;
            played_min_ms += site_min_ms;
            if let Some(t) = timing {
                let since_open = (*received_ms - facts.created_ms) as f64;
                if since_open < t.slack * played_min_ms {
                    return Err(format!(
                        "too fast: {site_at} arrived {:.1} s after the session opened, but \
                         playing the sites up to it takes at least {:.1} s",
                        since_open / 1000.0,
                        played_min_ms / 1000.0
                    ));
                }
                match first_arrival {
                    None => first_arrival = Some((*received_ms, played_min_ms)),
                    Some((first_ms, first_min)) => {
                        let between = played_min_ms - first_min;
                        let span = (*received_ms - first_ms) as f64;
                        if k + 1 == recs.trials.len() && span < t.trickle * between {
                            return Err(format!(
                                "all at once: mission {m}'s {} trials arrived within {:.1} s, \
                                 but playing them takes at least {:.1} s",
                                recs.trials.len(),
                                span / 1000.0,
                                between / 1000.0
                            ));
                        }
                    }
                }
            }
        }
        let summary = recs
            .summary
            .as_ref()
            .ok_or_else(|| at(" has no mission_summary"))?;
        if engine.phase() != MissionPhase::Ended && summary.ended_by == Some(MissionEnd::Clock) {
            // The clock ran out while the participant was deciding at the next site.
            let view = engine
                .decide()
                .map_err(|e| format!("mission {m}: the engine refuses the time-out: {e}"))?;
            if view.phase == MissionPhase::Deciding {
                engine
                    .time_out()
                    .map_err(|e| format!("mission {m}: the engine refuses the time-out: {e}"))?;
            }
        }
        if engine.phase() != MissionPhase::Ended {
            return Err(format!(
                "mission {m} has {} of its {} trials and did not end by the clock",
                recs.trials.len(),
                missions.mission.num_sites
            ));
        }
        let replayed = engine
            .summary()
            .map_err(|e| format!("mission {m}'s summary: {e}"))?;
        compare(&at(" summary"), summary, &replayed)?;
    }
    Ok(())
}
