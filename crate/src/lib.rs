//! # trustaware
//!
//! The trust-aware agent of Bhat, Lyons, Shi and Yang, "Value Alignment and Trust in
//! Human-Robot Interaction", as a pure library: no I/O, no clock, no global randomness. The same
//! code runs natively (simulations, the CLI, the collector) and in the browser (the wasm
//! modules `wasm` in src/wasm/, the study page's, and `wasm_analysis` in src/wasm_analysis/, the
//! analysis and simulation pages', both compiled only for `wasm32`). The one module with I/O is [`collector`]
//! (native only), the study's data server; it sits beside the model, uses it only for the record
//! schema, the Latin square and the export's measures, and reads time from a clock its caller
//! supplies.
//!
//! | module | model (docs/model.md) |
//! |---|---|
//! | [`reward`] | `R(a, D) = -w_h h(a, D) - (1 - w_h) c(a)`; the performance rule `P_i` |
//! | [`threat`] | `D_i ~ Bernoulli(d)` or a fixed count in seeded order; readings `Beta(28,4)` / `Beta(4,28)` |
//! | [`trust`] | `t_i ~ Beta(alpha_i, beta_i)`, `alpha_i = alpha_{i-1} + P_i v^s`, `beta_i = beta_{i-1} + (1-P_i) v^f` |
//! | [`human`] | `P(a^h = a \| a^r = a) = t + (1-t) p^a`, `p^a = softmax(kappa E[R(a)])` |
//! | [`planner`] | finite-horizon value iteration over success counts |
//! | [`irl`] | grid posterior over `w_h`; `w^hat_h` its mean |
//! | [`estimate`] | maximum-likelihood `theta^hat` from the trust ratings, and its standard errors |
//! | [`strategy`] | the agent: non-learner, non-adaptive learner, adaptive learner |
//! | [`mission`] | the mission engine: sites, health, the clock, the agent; it makes every trial record and the mission summary |
//! | [`study`] | the user study's design: Latin-square orders, the config's missions, practice and agent |
//! | [`record`] | the record schema (session meta, trial, questionnaire, mission summary, event) shared by page, collector and export |
//! | [`analysis`] | per-mission measures: average and end trust, agreements, performance |
//! | [`scoring`] | questionnaire scores from the answers' own keys (reverse, subscale, min/max): per instrument or subscale, NASA-TLX's dimensions, the missing-item rule |
//! | [`session`] | one session's records to its missions: the attempt that counts, each mission kept with its measures or excluded with its reason (the export and `analyze` alike) |
//! | [`participant_fit`] | a study's participants' own `theta` from their sessions' ratings (`trustaware fit`, docs/analysis.md) |
//! | [`sim`] | the simulated human, simulated missions and sweeps; a population from a file; the in-silico pilot and the power analysis (native and the analysis module) |
//! | [`collector`] | `trustaware serve`: the study's HTTP API and SQLite store, on a caller-supplied clock (native only) |
//! | [`report`] | `trustaware analyze`'s report: the export parsed, sessions filtered, every measure's descriptives and tests, its HTML page (native, and the browser's analysis module: the `analysis` feature, `wasm_analysis/`) |
//! | [`stats`] | repeated-measures ANOVA, Mauchly's test, Greenhouse-Geisser, Huynh-Feldt and lower-bound corrections, eta squared, paired t with Bonferroni p and intervals, `d_z` (native, and the analysis module) |
//! | [`schema`] | the TypeScript declarations of the records, configs and views, generated from these types (native only) |
//! | [`special`] | `ln Gamma`, digamma, trigamma on `libm`: the same bits natively and in wasm |
//!
//! Randomness is always the caller's: functions take `&mut impl Rng`, and every simulation is
//! reproducible from its seed (the RNG is [`rand::rngs::ChaCha8Rng`]; distributions and special
//! functions use `libm`, so a seed gives the same bits natively and in wasm).
//!
//! ```
//! use trustaware::strategy::{Agent, AgentConfig, Outcome, Strategy};
//! use trustaware::reward::Action;
//! let mut agent = Agent::new(AgentConfig::new(Strategy::Adaptive, 40, 0.5, 0.575)).unwrap();
//! agent.rate(0.6).unwrap(); // the pre-mission rating
//! let rec = agent.recommend(0.92).unwrap();
//! assert_eq!(rec.site, 0);
//! let seen = agent
//!     .observe(Outcome { action: rec.recommendation, threat: true }, Some(0.7))
//!     .unwrap();
//! assert!(seen.followed);
//! assert_eq!(agent.site(), 1);
//! ```

#![deny(missing_docs)]

pub mod analysis;
#[cfg(not(target_arch = "wasm32"))]
pub mod collector;
pub mod error;
pub mod estimate;
pub mod human;
#[cfg(any(not(target_arch = "wasm32"), feature = "analysis"))]
pub mod hypothesis;
pub mod irl;
pub mod mission;
pub mod participant_fit;
pub mod planner;
pub mod record;
#[cfg(any(not(target_arch = "wasm32"), feature = "analysis"))]
pub mod report;
pub mod reward;
#[cfg(not(target_arch = "wasm32"))]
pub mod schema;
pub mod scoring;
pub mod session;
pub mod sim;
pub mod special;
#[cfg(any(not(target_arch = "wasm32"), feature = "analysis"))]
pub mod stats;
pub mod strategy;
pub mod study;
pub mod threat;
pub mod trust;

#[cfg(target_arch = "wasm32")]
mod js;
#[cfg(all(target_arch = "wasm32", not(feature = "analysis")))]
pub mod wasm;
#[cfg(all(target_arch = "wasm32", feature = "analysis"))]
pub mod wasm_analysis;
