//! Native benchmark of `trustaware power` (docs/benchmarks.md, "Power analysis"): one
//! replication at N = 24 (24 simulated people x 3 missions of the default study, measured and
//! tested for the four measures), beside the reference of the same run: the in-silico pilot of
//! the same 24 people with its export's records (`trustaware pilot`'s library core), and the
//! replication without its tests (the people played and measured). All on one thread. Run with
//! `cargo bench --manifest-path crate/bench/Cargo.toml --bench power`.

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use trustaware::sim::pilot::{self, PilotStudy, WeightDistribution};
use trustaware::sim::power::{self, PowerSpec};

const STUDY: &str = include_str!("../../../web/studies/default.json");

fn benches(c: &mut Criterion) {
    let study = PilotStudy::parse(STUDY).unwrap();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let mut seed = 0u64;
    let mut spec = move || {
        seed += 1;
        PowerSpec {
            participants: vec![24],
            replications: 1,
            alpha: 0.05,
            targets: vec![0.8],
            seed,
            health_weight: WeightDistribution::Uniform,
            preference_noise: 0.05,
            trust_memory: 0.0,
            population: None,
            null: None,
            hypotheses: trustaware::hypothesis::paper(),
            // The fewest people the effects' pilot may have, so that `power::run` times one
            // replication, as before the effects were added (3 people beside 24 x 3 missions).
            effect_participants: power::MIN_PARTICIPANTS,
        }
    };
    let mut group = c.benchmark_group("N = 24, one thread");
    group.sample_size(20);
    group.bench_function("power: one replication", |b| {
        b.iter(|| {
            let spec = spec();
            pool.install(|| power::run(&study, black_box(&spec), &|_| {}).unwrap())
        })
    });
    group.bench_function("of which: the 24 people played and measured", |b| {
        b.iter(|| {
            let spec = spec();
            power::pilot_people(&study, black_box(&spec), 0, 24).unwrap()
        })
    });
    group.bench_function("reference: the pilot with its records", |b| {
        b.iter(|| {
            let options = spec().pilot_options(0, 24);
            pool.install(|| pilot::run(&study, black_box(&options)).unwrap())
        })
    });
    group.finish();
}

criterion_group!(power_benches, benches);
criterion_main!(power_benches);
