//! `trustaware plan`: one planning step, JSON in and out (README.md).

use super::{CliError, parse_json};
use serde::{Deserialize, Serialize};
use std::io::Read;
use trustaware::error::{FieldError, check_positive, check_range};
use trustaware::human::BehaviorModel;
use trustaware::planner::{PlanInput, Planner};
use trustaware::reward::{Action, Costs, PerformanceRule};
use trustaware::strategy::{DEFAULT_DISCOUNT, DEFAULT_KAPPA};
use trustaware::trust::TrustState;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TrustIn {
    alpha: f64,
    beta: f64,
    ws: f64,
    wf: f64,
}

fn default_kappa() -> f64 {
    DEFAULT_KAPPA
}
fn default_discount() -> f64 {
    DEFAULT_DISCOUNT
}
fn default_health_cost() -> f64 {
    Costs::default().health
}
fn default_time_cost() -> f64 {
    Costs::default().time
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PlanRequest {
    num_sites: usize,
    site: usize,
    trust: TrustIn,
    robot_health_weight: f64,
    human_health_weight: f64,
    threat_prior: f64,
    threat_reading: f64,
    #[serde(default = "default_kappa")]
    kappa: f64,
    #[serde(default = "default_discount")]
    discount: f64,
    #[serde(default = "default_health_cost")]
    health_cost: f64,
    #[serde(default = "default_time_cost")]
    time_cost: f64,
    #[serde(default)]
    performance_rule: PerformanceRule,
}

#[derive(Serialize)]
struct PlanResponse {
    recommendation: Action,
    q: [f64; 2],
    site: usize,
    horizon: usize,
    trust_estimate: f64,
}

fn validate(r: &PlanRequest) -> Result<(), FieldError> {
    if r.num_sites == 0 || r.num_sites > 100_000 {
        return Err(FieldError::new(
            "num_sites",
            format!("must be in 1..=100000, got {}", r.num_sites),
        ));
    }
    if r.site >= r.num_sites {
        return Err(FieldError::new(
            "site",
            format!("must be below num_sites ({}), got {}", r.num_sites, r.site),
        ));
    }
    check_positive("trust.alpha", r.trust.alpha)?;
    check_positive("trust.beta", r.trust.beta)?;
    check_positive("trust.ws", r.trust.ws)?;
    check_positive("trust.wf", r.trust.wf)?;
    check_range("robot_health_weight", r.robot_health_weight, 0.0, 1.0)?;
    check_range("human_health_weight", r.human_health_weight, 0.0, 1.0)?;
    check_range("threat_prior", r.threat_prior, 0.0, 1.0)?;
    check_range("threat_reading", r.threat_reading, 0.0, 1.0)?;
    check_range("kappa", r.kappa, 0.0, 1e6)?;
    check_range("discount", r.discount, 0.0, 1.0)?;
    check_range("health_cost", r.health_cost, 0.0, 1e9)?;
    check_range("time_cost", r.time_cost, 0.0, 1e9)
}

pub fn run() -> Result<(), CliError> {
    let mut text = String::new();
    std::io::stdin()
        .read_to_string(&mut text)
        .map_err(|e| CliError::Input(format!("could not read stdin: {e}")))?;
    let req: PlanRequest = parse_json(&text).map_err(CliError::Input)?;
    validate(&req).map_err(|e| CliError::Input(e.to_string()))?;
    let trust = TrustState {
        alpha: req.trust.alpha,
        beta: req.trust.beta,
    };
    let input = PlanInput {
        trust,
        v_s: req.trust.ws,
        v_f: req.trust.wf,
        horizon: req.num_sites - req.site,
        reading: req.threat_reading,
        threat_prior: req.threat_prior,
        robot_health_weight: req.robot_health_weight,
        human_health_weight: req.human_health_weight,
        behavior: BehaviorModel {
            kappa: req.kappa,
            costs: Costs {
                health: req.health_cost,
                time: req.time_cost,
            },
        },
        discount: req.discount,
        rule: req.performance_rule,
    };
    let plan = Planner::new().plan(&input);
    let out = PlanResponse {
        recommendation: plan.recommendation,
        q: plan.q,
        site: req.site,
        horizon: input.horizon,
        trust_estimate: trust.mean(),
    };
    let json = serde_json::to_string(&out).map_err(|e| CliError::Runtime(e.to_string()))?;
    println!("{json}");
    Ok(())
}
