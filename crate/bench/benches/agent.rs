//! Native benchmarks of the agent (docs/benchmarks.md): one planning step, one recommendation
//! step (plan + IRL update + trust refit) at site 1 of 40, and one whole simulated 40-site
//! adaptive mission. Results are recorded in docs/benchmarks.md by scripts/bench.

use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use rand::SeedableRng;
use rand::rngs::ChaCha8Rng;
use std::hint::black_box;
use trustaware::human::BehaviorModel;
use trustaware::planner::{PlanInput, Planner};
use trustaware::reward::{Action, Costs, PerformanceRule};
use trustaware::sim::{MissionSpec, ParticipantGroup, simulate_mission};
use trustaware::strategy::{Agent, AgentConfig, Outcome, Strategy};
use trustaware::threat::ThreatSchedule;
use trustaware::trust::TrustState;

fn plan_step(c: &mut Criterion) {
    let input = PlanInput {
        trust: TrustState {
            alpha: 10.0,
            beta: 5.0,
        },
        v_s: 20.0,
        v_f: 30.0,
        horizon: 39,
        reading: 0.85,
        threat_prior: 0.7,
        robot_health_weight: 0.5,
        human_health_weight: 0.7,
        behavior: BehaviorModel {
            kappa: 0.2,
            costs: Costs::default(),
        },
        discount: 0.9,
        rule: PerformanceRule::Observed,
    };
    let mut planner = Planner::new();
    c.bench_function("plan step (horizon 39)", |b| {
        b.iter(|| planner.plan(black_box(&input)))
    });
}

/// An adaptive agent that has rated once and played site 0: ready for site 1 of 40.
fn agent_at_site_1() -> Agent {
    let mut agent = Agent::new(AgentConfig::new(Strategy::Adaptive, 40, 0.5, 0.575)).unwrap();
    agent.rate(0.62).unwrap();
    agent.recommend(0.91).unwrap();
    agent
        .observe(
            Outcome {
                action: Action::Use,
                threat: true,
            },
            Some(0.68),
        )
        .unwrap();
    agent
}

fn recommend_step(c: &mut Criterion) {
    c.bench_function("recommend step at site 1 of 40 (plan + IRL + refit)", |b| {
        b.iter_batched(
            agent_at_site_1,
            |mut agent| {
                let rec = agent.recommend(black_box(0.83)).unwrap();
                agent
                    .observe(
                        Outcome {
                            action: rec.recommendation,
                            threat: true,
                        },
                        Some(0.7),
                    )
                    .unwrap();
                agent
            },
            BatchSize::SmallInput,
        )
    });
}

fn adaptive_mission(c: &mut Criterion) {
    let spec = MissionSpec {
        agent: AgentConfig::new(Strategy::Adaptive, 40, 0.5, 0.7),
        human_health_weight: 0.8,
        group: ParticipantGroup::All,
        human_params: None,
        schedule: ThreatSchedule::Bernoulli { prior: 0.7 },
        mission: Default::default(),
        initial_rating: true,
        modelling: Default::default(),
    };
    let mut seed = 0u64;
    c.bench_function("simulated 40-site adaptive mission", |b| {
        b.iter(|| {
            seed += 1;
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            simulate_mission(black_box(&spec), &mut rng).unwrap()
        })
    });
}

criterion_group!(benches, plan_step, recommend_step, adaptive_mission);
criterion_main!(benches);
