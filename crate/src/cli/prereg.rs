//! `trustaware prereg`: a preregistration draft of a study, the answers to AsPredicted's nine
//! questions as Markdown, from the study config and `trustaware power` (docs/planning.md,
//! "A preregistration draft"). Every number in it is the library's: the hypotheses and their
//! directions (the config's, else the paper's), the measures, the conditions and the
//! counterbalancing, the analysis as `analyze` runs it, the completion rule `serve` applies,
//! the sample size with the power `power` gives for the same flags (the command is printed in
//! the draft), the software's version and the config's hash. A researcher pastes it and edits.

use std::io::Write;

use clap::Args;
use trustaware::collector::{CompletionRule, sha256};
use trustaware::hypothesis::{self, Direction, Hypothesis};
use trustaware::sim::pilot::{Counterbalance, PilotStudy, WeightDistribution};
use trustaware::sim::power::{self, PowerEstimate, PowerSpec, parse_grid};
use trustaware::stats::SPHERICITY_ALPHA;
use trustaware::strategy::Strategy;

use super::CliError;

/// `trustaware prereg`'s defaults: the paper's N, and a power run of 500 replications.
pub mod defaults {
    /// `--participants`.
    pub const PARTICIPANTS: usize = 24;
    /// `--grid`.
    pub const GRID: &str = "6:6:60";
    /// `--replications`.
    pub const REPLICATIONS: usize = 500;
    /// `--target`.
    pub const TARGET: f64 = 0.8;
    /// `--seed`.
    pub const SEED: u64 = 1;
}

#[derive(Args)]
pub struct PreregArgs {
    /// The page's study config (web/studies/*.json).
    #[arg(long)]
    study: String,
    /// The planned number of participants.
    #[arg(long, default_value_t = defaults::PARTICIPANTS)]
    participants: usize,
    /// The participant counts the smallest N for the target power is looked for in (`A:S:B`,
    /// `N` or `N1,N2,...`; the planned N is added).
    #[arg(long, default_value = defaults::GRID)]
    grid: String,
    /// Simulated studies per N.
    #[arg(long, default_value_t = defaults::REPLICATIONS)]
    replications: usize,
    /// The tests' significance level.
    #[arg(long, default_value_t = power::defaults::ALPHA, allow_negative_numbers = true)]
    alpha: f64,
    /// The target power.
    #[arg(long, default_value_t = defaults::TARGET, allow_negative_numbers = true)]
    target: f64,
    /// Master seed of the power analysis.
    #[arg(long, default_value_t = defaults::SEED)]
    seed: u64,
    /// The simulated people's true health weights: `uniform`, `beta:A,B` or a number.
    #[arg(long, value_parser = WeightDistribution::parse, default_value = power::defaults::HEALTH_WEIGHT)]
    health_weight: WeightDistribution,
    /// Half-width of the noise on the reported preference.
    #[arg(long, allow_negative_numbers = true, default_value_t = power::defaults::PREFERENCE_NOISE)]
    preference_noise: f64,
    /// The fraction (0-1) of the trust a simulated person learned in one mission that they
    /// carry into the next: 0 forgets it, 1 keeps it all (docs/planning.md, "Memory between
    /// missions").
    #[arg(long, allow_negative_numbers = true, default_value_t = trustaware::sim::TRUST_MEMORY)]
    trust_memory: f64,
    /// Worker threads (default: one per core). The draft does not depend on it.
    #[arg(long)]
    threads: Option<usize>,
}

impl PreregArgs {
    /// The grid with the planned N in it, ascending.
    fn designs(&self) -> Result<Vec<usize>, CliError> {
        if self.participants < power::MIN_PARTICIPANTS {
            return Err(CliError::Input(format!(
                "invalid --participants: {} is too few: the RM-ANOVA of three conditions needs \
                 at least {} participants",
                self.participants,
                power::MIN_PARTICIPANTS
            )));
        }
        let mut grid =
            parse_grid(&self.grid).map_err(|e| CliError::Input(format!("invalid --grid: {e}")))?;
        if !grid.contains(&self.participants) {
            grid.push(self.participants);
            grid.sort_unstable();
        }
        Ok(grid)
    }

    /// The `trustaware power` command whose numbers the draft quotes.
    fn power_command(&self, grid: &[usize]) -> String {
        let grid: Vec<String> = grid.iter().map(usize::to_string).collect();
        format!(
            "trustaware power --study {} --participants {} --replications {} --alpha {} \
             --target {} --seed {} --health-weight {} --preference-noise {} --trust-memory {}",
            self.study,
            grid.join(","),
            self.replications,
            self.alpha,
            self.target,
            self.seed,
            self.health_weight.text(),
            self.preference_noise,
            self.trust_memory
        )
    }
}

pub fn run(args: PreregArgs) -> Result<(), CliError> {
    let text = std::fs::read_to_string(&args.study)
        .map_err(|e| CliError::Input(format!("cannot read --study `{}`: {e}", args.study)))?;
    let study = super::read_study(&args.study)?;
    let config: serde_json::Value = serde_json::from_str(&text)
        .map_err(|e| CliError::Input(format!("invalid --study `{}`: {e}", args.study)))?;
    let rule = CompletionRule::of_page_config(&text)
        .map_err(|e| CliError::Input(format!("invalid --study `{}`: {e}", args.study)))?;
    let grid = args.designs()?;
    let spec = PowerSpec {
        participants: grid.clone(),
        replications: args.replications,
        alpha: args.alpha,
        targets: vec![args.target],
        seed: args.seed,
        health_weight: args.health_weight,
        preference_noise: args.preference_noise,
        trust_memory: args.trust_memory,
        population: None,
        null: None,
        hypotheses: study.hypotheses.clone().unwrap_or_else(hypothesis::paper),
        effect_participants: power::defaults::EFFECT_PARTICIPANTS,
    };
    spec.validate().map_err(|e| {
        let flag = match e.field.as_str() {
            "targets" => "target".to_string(),
            "participants" => "grid".to_string(),
            f => f.replace('_', "-"),
        };
        CliError::Input(format!("invalid --{flag}: {}", e.reason))
    })?;
    let pool = super::thread_pool(args.threads)?;
    let estimate = pool
        .install(|| power::run(&study, &spec, &|_| {}))
        .map_err(|e| CliError::Runtime(e.to_string()))?;
    let mut out = Vec::new();
    write_draft(
        &mut out,
        &Draft {
            args: &args,
            study: &study,
            config: &config,
            hash: sha256(&text),
            rule: &rule,
            spec: &spec,
            estimate: &estimate,
            command: args.power_command(&grid),
        },
    )
    .map_err(|e| CliError::Runtime(format!("could not format output: {e}")))?;
    let stdout = std::io::stdout();
    let mut lock = stdout.lock();
    lock.write_all(&out)
        .and_then(|()| lock.flush())
        .map_err(|e| CliError::Runtime(format!("could not write output: {e}")))
}

struct Draft<'a> {
    args: &'a PreregArgs,
    study: &'a PilotStudy,
    config: &'a serde_json::Value,
    hash: String,
    rule: &'a CompletionRule,
    spec: &'a PowerSpec,
    estimate: &'a PowerEstimate,
    command: String,
}

/// The strategy in words.
fn agent(s: Strategy) -> &'static str {
    match s {
        Strategy::NonLearner => "the non-learner (fixed weight, no learning)",
        Strategy::NonAdaptive => {
            "the non-adaptive learner (learns the person's weight, keeps its own)"
        }
        Strategy::Adaptive => "the adaptive learner (learns the person's weight and adopts it)",
    }
}

/// The strategy's short name in a sentence.
fn short(s: Strategy) -> &'static str {
    match s {
        Strategy::NonLearner => "the non-learner",
        Strategy::NonAdaptive => "the non-adaptive learner",
        Strategy::Adaptive => "the adaptive learner",
    }
}

/// A hypothesis in words.
fn in_words(h: &Hypothesis) -> String {
    format!(
        "`{}` is {} with {} than with {}",
        h.measure,
        match h.direction {
            Direction::Higher => "higher",
            Direction::Lower => "lower",
        },
        short(h.strategy),
        short(h.versus)
    )
}

/// A measure's definition.
fn definition(measure: &str) -> String {
    match measure {
        "average_trust" => "the mean of the trust ratings the participant gives the agent after \
                            each site of the mission (a slider from 0 to 1)"
            .into(),
        "end_trust" => "the last trust rating of the mission (0 to 1)".into(),
        "agreements" => "the number of sites where the participant's choice followed the \
                         agent's recommendation"
            .into(),
        "performance" => "`w * health% + (1 - w) * (100 - time%)`, `w` the health weight the \
                          participant reported before the mission, health counting each site \
                          the clock left unsearched as a threat met without the robot"
            .into(),
        "muir_trust" => {
            "Muir's trust questionnaire after each mission (mean of its items, 0-100)".into()
        }
        "reliance_intentions" => "the reliance-intentions questionnaire after each mission (mean \
                                  of its 7-point items)"
            .into(),
        "workload" => "NASA-TLX after each mission (raw TLX: the mean of its dimensions)".into(),
        other => format!("`{other}`"),
    }
}

/// The `attention` items of the config's questionnaires, as `instrument.item`.
fn attention_items(config: &serde_json::Value) -> Vec<String> {
    let mut out = Vec::new();
    let lists = [
        "demographics",
        "pre_questionnaires",
        "post_mission_questionnaires",
    ];
    for key in lists {
        let qs: Vec<&serde_json::Value> = match config.get(key) {
            Some(serde_json::Value::Array(a)) => a.iter().collect(),
            Some(v @ serde_json::Value::Object(_)) => vec![v],
            _ => Vec::new(),
        };
        for q in qs {
            let name = q.get("instrument").and_then(|v| v.as_str()).unwrap_or(key);
            for item in q
                .get("items")
                .and_then(|v| v.as_array())
                .into_iter()
                .flatten()
            {
                if item.get("attention").is_some() {
                    let id = item.get("id").and_then(|v| v.as_str()).unwrap_or("?");
                    out.push(format!("`{name}.{id}`"));
                }
            }
        }
    }
    out
}

fn write_draft(out: &mut Vec<u8>, d: &Draft) -> std::io::Result<()> {
    let s = d.study;
    let m = &s.missions;
    let title = d
        .config
        .get("title")
        .and_then(|v| v.as_str())
        .unwrap_or(&s.study_id);
    let version = env!("CARGO_PKG_VERSION");
    let planned = d.args.participants;
    let at = d
        .estimate
        .participants
        .iter()
        .position(|&n| n == planned)
        .unwrap_or(0);
    let largest = d.estimate.participants[d.estimate.participants.len() - 1];

    writeln!(out, "# Preregistration draft: {title}\n")?;
    writeln!(
        out,
        "Drafted by trustaware {version} (`trustaware prereg`) from the study config `{}` \
         ({}), as answers to AsPredicted's nine questions. Edit it before you submit: the \
         study's question and any rule of your own are yours to word.\n",
        d.args.study, d.hash
    )?;

    writeln!(
        out,
        "## 1. Have any data been collected for this study already?\n"
    )?;
    writeln!(
        out,
        "No, no data have been collected for this study yet. *(Confirm before submitting; \
         the pilots and power analyses below are simulations.)*\n"
    )?;

    writeln!(
        out,
        "## 2. What's the main question being asked or hypothesis being tested in this study?\n"
    )?;
    writeln!(
        out,
        "Does a robot teammate that learns how a person weighs health against time, and \
         adopts that weight as its own, earn more trust and reliance than one that does not? \
         Each participant works with three agents that recommend whether to deploy an armored \
         robot at each site: {}, {} and {}. The hypotheses, each directional and each tested \
         as one pair of conditions:\n",
        agent(Strategy::NonLearner),
        agent(Strategy::NonAdaptive),
        agent(Strategy::Adaptive)
    )?;
    for (i, h) in d.spec.hypotheses.iter().enumerate() {
        writeln!(out, "- H{}. {} (`{h}`).", i + 1, in_words(h))?;
    }
    writeln!(out)?;

    writeln!(
        out,
        "## 3. Describe the key dependent variable(s) specifying how they will be measured.\n"
    )?;
    let mut measures: Vec<&str> = Vec::new();
    for h in &d.spec.hypotheses {
        if !measures.contains(&h.measure.as_str()) {
            measures.push(&h.measure);
        }
    }
    for name in &measures {
        writeln!(out, "- `{name}`: {}.", definition(name))?;
    }
    writeln!(
        out,
        "\nEach is one value per participant and condition (mission). The mission measures are \
         computed by `trustaware analyze` from the trial records, not from what the page \
         reports.\n"
    )?;

    writeln!(
        out,
        "## 4. How many and which conditions will participants be assigned to?\n"
    )?;
    let order = match s.counterbalance {
        Counterbalance::LatinSquare => {
            "counterbalanced by a 3 x 3 Latin square, each new participant \
             assigned the least-used row"
                .to_string()
        }
        Counterbalance::Fixed => format!(
            "in the fixed order {}",
            s.fixed_order.map(Strategy::name).join(", ")
        ),
    };
    writeln!(
        out,
        "Three conditions, within participants: each participant plays one mission of {} search \
         sites with each agent ({order}), after a practice mission of {} sites with the {}. \
         The robot's own health weight is {}; the mission clock is {} s.\n",
        m.mission.num_sites,
        m.practice.num_sites,
        m.practice.strategy.name(),
        m.agent.robot_health_weight,
        m.mission.time_limit_s
    )?;

    writeln!(
        out,
        "## 5. Specify exactly which analyses you will conduct to examine the main \
         question/hypothesis.\n"
    )?;
    writeln!(
        out,
        "For each dependent variable, `trustaware analyze` (version {version}) on the \
         collector's export: a one-way repeated-measures ANOVA over the three conditions; \
         Mauchly's test of sphericity, and the Greenhouse-Geisser correction of the degrees of \
         freedom when it rejects (p < {SPHERICITY_ALPHA}); Bonferroni-corrected paired t-tests \
         of the three pairs of conditions (each p times 3). Significance level {}. A \
         hypothesis is supported when its pair's Bonferroni-corrected p is below {} and the \
         difference runs in the predicted direction; a significant difference the other way \
         counts against it.\n",
        d.spec.alpha, d.spec.alpha
    )?;

    writeln!(
        out,
        "## 6. Describe exactly how outliers will be defined and handled, and your precise \
         rule(s) for excluding observations.\n"
    )?;
    writeln!(
        out,
        "- A session is analyzed only when complete: the collector marks it complete when it \
         holds {}.",
        d.rule.describe()
    )?;
    writeln!(
        out,
        "- Left out: sessions of another study, sessions played by the page's simulated \
         participant, sessions the collector rejects when it replays their missions through \
         the mission engine (records the engine would not produce from the participant's own \
         choices and ratings, or that arrived faster than the missions can be played), and \
         sessions the researcher excludes in the collector's console (each with its reason, \
         listed in the report); a participant who restarts keeps only the last attempt."
    )?;
    let attention = attention_items(d.config);
    if attention.is_empty() {
        writeln!(out, "- Attention checks: none in this study's config.")?;
    } else {
        writeln!(
            out,
            "- Attention checks: {} ({}). `analyze` reports who failed them and does not \
             exclude them by itself: *state here whether you will*.",
            attention.len(),
            attention.join(", ")
        )?;
    }
    writeln!(
        out,
        "- Per measure, a participant without a value in every condition is left out of that \
         measure (listwise deletion). No outliers are removed.\n"
    )?;

    writeln!(
        out,
        "## 7. How many observations will be collected or what will determine sample size?\n"
    )?;
    writeln!(
        out,
        "{planned} participants who complete the study (as defined in 6). The power of the \
         tests at that N is estimated by simulation: {} simulated studies per N, the study's \
         missions played by simulated people of the model (trust parameters drawn from 45 \
         participants fitted to the original study's data, health weights {}, preference \
         noise {}, trust memory between missions {}), each study analysed exactly as in 5; a \
         pair counts only when it rejects in its hypothesis' direction. The numbers are those \
         of\n",
        d.spec.replications,
        d.spec.health_weight.text(),
        d.spec.preference_noise,
        d.spec.trust_memory
    )?;
    writeln!(out, "```sh\n{}\n```\n", d.command)?;
    writeln!(
        out,
        "| hypothesis | power at N = {planned} | sign errors at N = {planned} | simulated d_z (95% MC interval) | smallest N for {:.0}% power |",
        100.0 * d.args.target
    )?;
    writeln!(out, "|---|---|---|---|---|")?;
    for h in &d.estimate.hypotheses {
        let Some(test) = &h.test else {
            writeln!(out, "| `{}` | not simulated | | | |", h.hypothesis)?;
            continue;
        };
        let m = d
            .estimate
            .measures
            .iter()
            .find(|m| m.measure == h.measure)
            .and_then(|m| m.tests.iter().find(|t| &t.test == test));
        let Some(t) = m else { continue };
        let p = &t.power[at];
        let effect = h.effect.and_then(|e| {
            Some(format!(
                "{:.2} ({:.2} to {:.2})",
                e.effect_size?, e.effect_size_low?, e.effect_size_high?
            ))
        });
        let smallest = if !h.in_direction {
            "runs the other way".to_string()
        } else {
            match h.smallest_n.first().and_then(|s| s.participants) {
                Some(n) => n.to_string(),
                None => format!("not reached by N = {largest}"),
            }
        };
        writeln!(
            out,
            "| `{}` | {:.3} +- {:.3} | {:.3} | {} | {} |",
            h.hypothesis,
            p.power,
            p.mc_se,
            p.sign_errors,
            effect.unwrap_or_else(|| "none".into()),
            smallest
        )?;
    }
    let unsimulated = d
        .estimate
        .hypotheses
        .iter()
        .filter(|h| h.test.is_none())
        .count();
    if unsimulated > 0 {
        writeln!(
            out,
            "\nThe simulated people answer no questionnaire, so no power is claimed for the {} \
             hypotheses on questionnaire measures.",
            unsimulated
        )?;
    }
    writeln!(out)?;

    writeln!(out, "## 8. Anything else you would like to pre-register?\n")?;
    let scale = m.scale();
    writeln!(
        out,
        "- Software: trustaware {version}; study config `{}`, {}.",
        d.args.study, d.hash
    )?;
    writeln!(
        out,
        "- The design's scale: deploying the robot pays off by the score from a health weight \
         of {:.3}; the agent and the simulated person decide on a scale whose break-even weight \
         is {:.3}.",
        scale.score, scale.decisions
    )?;
    writeln!(
        out,
        "- The drone's readings: concentration {} (a reading falls on the wrong side of 0.5 at \
         {:.1}% of sites); the agent takes a reading {} (`agent.threat_belief` `{}`).",
        m.mission.drone_concentration,
        100.0 * m.sensor().wrong_side_rate(),
        match m.agent.threat_belief.unwrap_or_default() {
            trustaware::threat::ThreatBelief::Reading =>
                "as the threat's probability (the paper's model)",
            trustaware::threat::ThreatBelief::Posterior =>
                "to mean the posterior probability of a threat under the drone's model",
        },
        m.agent.threat_belief.unwrap_or_default().name()
    )?;
    for w in m.warnings() {
        writeln!(out, "- Design warning ({}): {}.", w.field, w.message)?;
    }
    writeln!(out)?;

    writeln!(out, "## 9. Name\n")?;
    writeln!(out, "{title}")?;
    Ok(())
}
