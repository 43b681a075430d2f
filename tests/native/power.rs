//! `trustaware power` and its library core: a replication's tests are `analyze`'s on the
//! pilot's export; on synthetic data the machinery's rejection rates are alpha under the null
//! and the analytic (noncentral t and F) power under a known effect, within Monte Carlo error,
//! and 1 under a huge effect; the seed fixes the output whatever the
//! number of threads; bad input exits 2 naming the flag.

use rand::SeedableRng;
use rand::rngs::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use serde_json::Value;
use trustaware::error::FieldError;
use trustaware::report::{self, Options};
use trustaware::sim::pilot::{self, PilotStudy, WeightDistribution};
use trustaware::sim::power::{self, PersonValues, PowerSpec, Tally};

use crate::support::run;

const STUDY: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../web/studies/default.json");

fn spec(participants: Vec<usize>, replications: usize) -> PowerSpec {
    PowerSpec {
        participants,
        replications,
        alpha: 0.05,
        targets: vec![0.8, 0.9],
        seed: 1,
        health_weight: WeightDistribution::Uniform,
        preference_noise: 0.05,
        trust_memory: 0.0,
        population: None,
        null: None,
        hypotheses: trustaware::hypothesis::paper(),
        effect_participants: 600,
    }
}

/// Replication 0 with 9 people, measured from the typed missions, against `analyze` on the
/// export `trustaware pilot` writes for the same people (its seed is the replication's): the
/// same values per person and strategy, and bit for bit the same reported omnibus p and
/// Bonferroni pair p for every measure; so the estimate's rejections are the report's p below
/// alpha.
#[test]
fn a_replication_is_what_analyze_reports_on_the_pilots_export() {
    let study = PilotStudy::parse(&std::fs::read_to_string(STUDY).unwrap()).unwrap();
    let spec = spec(vec![9], 1);
    let people = power::pilot_people(&study, &spec, 0, 9).unwrap();
    let options = spec.pilot_options(0, 9);
    let sessions = pilot::run(&study, &options).unwrap();
    let mut export = Vec::new();
    trustaware::collector::write_json_sessions(
        &pilot::session_rows(&study, &options, &sessions),
        &mut export,
    )
    .unwrap();
    let parsed = report::parse(std::str::from_utf8(&export).unwrap()).unwrap();
    let options = Options {
        include_simulated: true,
        ..Options::default()
    };
    let report = report::build(&parsed, &options).unwrap();
    assert_eq!(report.participants, 9);
    for (person, out) in people.iter().zip(&report.per_participant) {
        let values = person.expect("every mission measurable");
        assert_eq!(values[0], out.average_trust);
        assert_eq!(values[1], out.end_trust);
        assert_eq!(values[2], out.agreements);
        assert_eq!(values[3], out.performance);
    }
    let estimate = power::estimate(
        &spec,
        |r, n| power::pilot_people(&study, &spec, r, n),
        &|_| {},
    )
    .unwrap();
    for (k, m) in estimate.measures.iter().enumerate() {
        let theirs = &report.measures[k];
        assert_eq!(theirs.measure, m.measure);
        let p = theirs.reported.as_ref().unwrap().p;
        let mut decided = vec![p < spec.alpha];
        decided.extend(theirs.pairwise.iter().map(|x| x.p_bonferroni < spec.alpha));
        let values: Vec<_> = people.iter().flatten().map(|v| v[k]).collect();
        let mine = report::analyze_measure(m.measure.into(), m.label.into(), 2, &values).unwrap();
        assert_eq!(
            mine.reported.unwrap().p.to_bits(),
            p.to_bits(),
            "{}",
            m.measure
        );
        for (a, b) in mine.pairwise.iter().zip(&theirs.pairwise) {
            assert_eq!(a.p_bonferroni.to_bits(), b.p_bonferroni.to_bits());
        }
        let rejected: Vec<bool> = m
            .tests
            .iter()
            .map(|t| t.power[0].any_direction == 1.0)
            .collect();
        assert_eq!(rejected, decided, "{}", m.measure);
    }
}

/// People whose four measures are `person + means[strategy] + noise`, all draws standard
/// normal, from replication `r`'s own stream.
fn synthetic(
    means: [f64; 3],
) -> impl Fn(usize, usize) -> Result<Vec<PersonValues>, FieldError> + Sync {
    move |r, n| {
        let mut rng = ChaCha8Rng::seed_from_u64(r as u64);
        let mut z = || -> f64 { StandardNormal.sample(&mut rng) };
        Ok((0..n)
            .map(|_| {
                Some([(); 4].map(|()| {
                    let person = z();
                    means.map(|m| Some(person + m + z()))
                }))
            })
            .collect())
    }
}

/// The null (three identical conditions, sphericity true), N = 12: over R = 1000
/// replications, each measure's omnibus rejection rate is within 3 Monte Carlo standard errors of alpha,
/// `0.05 +- 3 sqrt(0.05 * 0.95 / 1000) = 0.05 +- 0.0207`, and each Bonferroni pair's within 3 of
/// `alpha / 3` (an exact t-test rejects at `p < alpha / 3` with that probability),
/// `0.0167 +- 0.0121`. (Applying Greenhouse-Geisser when Mauchly rejects can only lower the
/// omnibus' rate, by less than the 5% of replications in which Mauchly rejects times the
/// chance the two p straddle alpha.) Sixteen checks at 3 standard errors each: a correct
/// implementation fails one for a given seed with probability below 16 * 0.27% = 4.3%.
#[test]
fn the_null_rejects_at_alpha_within_monte_carlo_error() {
    let spec = spec(vec![12], 1000);
    let estimate = power::estimate(&spec, synthetic([0.0; 3]), &|_| {}).unwrap();
    let r = spec.replications as f64;
    for m in &estimate.measures {
        for (t, test) in m.tests.iter().enumerate() {
            let level = if t == 0 { spec.alpha } else { spec.alpha / 3.0 };
            let tolerance = 3.0 * (level * (1.0 - level) / r).sqrt();
            for p in &test.power {
                assert!(
                    (p.any_direction - level).abs() <= tolerance,
                    "{} {} N = {}: {} not within {tolerance} of {level}",
                    m.measure,
                    test.test,
                    p.participants,
                    p.any_direction
                );
                assert_eq!(p.mc_se, (p.power * (1.0 - p.power) / r).sqrt());
                // A hypothesis' pair splits its rejections into the two directions.
                if test.hypothesis.is_some() {
                    assert!((p.power + p.sign_errors - p.any_direction).abs() < 1e-12);
                } else {
                    assert_eq!((p.power, p.sign_errors), (p.any_direction, 0.0));
                }
            }
        }
    }
}

/// The null design of the default study (issue 13, item 4): the adaptive agent in all three
/// conditions, N = 12 (four per Latin-square row), R = 400 replications. Each test's rejection
/// rate is its Type I error rate, checked against the level the test is run at: `alpha =
/// 0.05` for the omnibus and `alpha / 3` for each Bonferroni pair (its Bonferroni p is below
/// alpha exactly when its own p is below alpha / 3), with the binomial Monte Carlo standard
/// error `sqrt(level (1 - level) / R)` and z = 3: `0.05 + 0.0327` and `0.0167 + 0.0191`.
///
/// The check is one-sided: no test rejects more often than its level allows. A test that did
/// would inflate every power the analysis reports. It is not two-sided, because on these data
/// the omnibus is conservative: the measures are not normal (agreements are counts, ratings lie
/// on a slider, people differ widely in how much their trust moves), Mauchly's test rejects
/// often and the Greenhouse-Geisser correction then lowers the rate below alpha (average trust:
/// 0.017 over 600 replications; docs/planning.md, "The null design", has every rate). Sixteen
/// checks at z = 3: a correct implementation fails one for a given seed with probability below
/// 16 * 0.13% = 2.2%. The same spec without `null` rejects the omnibus of agreements far more
/// often than the bound, so the check can fail.
#[test]
fn the_null_design_of_the_study_keeps_each_tests_level() {
    let study = PilotStudy::parse(&std::fs::read_to_string(STUDY).unwrap()).unwrap();
    let mut spec = spec(vec![12], 400);
    spec.null = Some(trustaware::strategy::Strategy::Adaptive);
    let estimate = power::run(&study, &spec, &|_| {}).unwrap();
    let r = spec.replications as f64;
    let z = 3.0;
    let mut rates = Vec::new();
    let mut above = Vec::new();
    for m in &estimate.measures {
        for (t, test) in m.tests.iter().enumerate() {
            let level = if t == 0 { spec.alpha } else { spec.alpha / 3.0 };
            let bound = level + z * (level * (1.0 - level) / r).sqrt();
            let got = test.power[0].any_direction;
            rates.push(format!("{} {} {got}", m.measure, test.test));
            if got > bound {
                above.push(format!("{} {}: {got} > {bound}", m.measure, test.test));
            }
        }
    }
    assert!(
        above.is_empty(),
        "above the level: {above:?}; all: {rates:?}"
    );
    spec.null = None;
    spec.replications = 40;
    let study_design = power::run(&study, &spec, &|_| {}).unwrap();
    let agreements = study_design.measures[2].tests[0].power[0].power;
    assert!(
        agreements > 0.05 + 0.0327,
        "the study's own effect: {agreements}"
    );
}

/// Means 0, 5, 10 in units of the noise: every test rejects in every replication already at
/// N = 6 (power 1, standard error 0), so the smallest N for 80% and 90% is at most 6.
#[test]
fn a_huge_effect_has_power_one() {
    let spec = spec(vec![3, 6, 12], 200);
    let estimate = power::estimate(&spec, synthetic([0.0, 5.0, 10.0]), &|_| {}).unwrap();
    for m in &estimate.measures {
        for t in &m.tests {
            assert_eq!(t.power[1].power, 1.0, "{} {}", m.measure, t.test);
            assert_eq!(t.power[1].mc_se, 0.0);
            assert_eq!(t.power[2].power, 1.0);
            let n: Vec<Option<usize>> = t.smallest_n.iter().map(|s| s.participants).collect();
            assert!(n.iter().all(|n| n.is_some_and(|n| n <= 6)), "{n:?}");
        }
    }
}

fn power_cli(args: &[&str]) -> (i32, String, String) {
    run(&[&["power", "--study", STUDY], args].concat(), "")
}

/// The same seed gives the same CSV on one thread and on two; one row per N x measure x test
/// with the columns; the JSON says the same numbers; the SVG has a line per measure
/// and test; progress goes to stderr.
#[test]
fn the_seed_fixes_the_output_whatever_the_threads() {
    let args = [
        "--participants",
        "3,5",
        "--replications",
        "3",
        "--format",
        "csv",
    ];
    let one = power_cli(&[&args[..], &["--threads", "1", "--quiet"]].concat());
    let two = power_cli(&[&args[..], &["--threads", "2"]].concat());
    assert_eq!((one.0, two.0), (0, 0), "{} {}", one.2, two.2);
    assert!(
        one.1 == two.1,
        "1 and 2 threads differ:\n{}\n{}",
        one.1,
        two.1
    );
    // --quiet: no progress, but each hypothesis the grid does not reach is still told.
    assert!(!one.2.contains("replications"), "--quiet: {}", one.2);
    assert_eq!(
        one.2
            .lines()
            .filter(|l| l.starts_with("trustaware: warning: "))
            .count(),
        8,
        "{}",
        one.2
    );
    assert!(
        one.2
            .contains("average_trust: adaptive > non-learner: 80% power not reached by N = 5"),
        "{}",
        one.2
    );
    assert!(two.2.contains("3/3 replications"), "{}", two.2);
    let mut lines = one.1.lines();
    assert_eq!(
        lines.next(),
        Some(
            "participants,measure,test,hypothesis,power,mc_se,sign_errors,any_direction,\
             mean_difference,effect_size,effect_size_low,effect_size_high,replications"
        )
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 2 * 4 * 4);
    assert_eq!(rows[0][..3], ["3", "average_trust", "omnibus"]);
    assert_eq!(
        rows[5][..3],
        ["3", "end_trust", "non-learner_vs_non-adaptive"]
    );
    assert_eq!(rows[16][..3], ["5", "average_trust", "omnibus"]);
    assert!(rows.iter().all(|r| r.len() == 13 && r[12] == "3"));
    // The pairs the paper's hypotheses name carry them; the omnibus and the fixed agents' pair
    // count either direction, and only pairs have an effect.
    assert_eq!(rows[0][3], "");
    assert_eq!(rows[0][8], "");
    assert_eq!(rows[1][3], "");
    assert_eq!(rows[2][3], "average_trust: adaptive > non-learner");
    assert_eq!(rows[3][3], "average_trust: adaptive > non-adaptive");
    assert!(
        rows[2][9].parse::<f64>().unwrap() < 0.0,
        "adaptive ahead: (non-learner - adaptive) < 0"
    );
    let (code, json, err) = power_cli(&[&args[..4], &["--format", "json", "--quiet"]].concat());
    assert_eq!(code, 0, "{err}");
    let v: Value = serde_json::from_str(&json).unwrap();
    let first = &v["estimate"]["measures"][0]["tests"][0]["power"][0];
    assert_eq!(first["power"].as_f64().unwrap().to_string(), rows[0][4]);
    assert_eq!(v["estimate"]["participants"], serde_json::json!([3, 5]));
    let (code, svg, err) = power_cli(&[&args[..4], &["--format", "svg", "--quiet"]].concat());
    assert_eq!(code, 0, "{err}");
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    assert_eq!(
        svg.matches("<polyline").count(),
        4 * 4,
        "a line per measure x test"
    );
    let other = power_cli(&[&args[..], &["--seed", "2", "--quiet"]].concat());
    assert_ne!(one.1, other.1, "another seed, other pilots");
}

/// The browser's way (the analysis module's `PowerPlan`, web/sim/): the replications run in
/// uneven ranges, as workers take them, and tallied; the library's writers then give the CLI's
/// CSV and SVG byte for byte for the same seed, and the estimate is the native run's.
#[test]
fn ranges_of_replications_tallied_give_the_clis_bytes() {
    let study = PilotStudy::parse(&std::fs::read_to_string(STUDY).unwrap()).unwrap();
    let mut spec = spec(vec![6, 9], 7);
    spec.seed = 3;
    let mut tally = Tally::new(&spec);
    let effects = power::pilot_effects(&study, &spec).unwrap();
    for range in [4..7, 0..1, 1..4] {
        let counts = power::replications(&study, &spec, range.clone()).unwrap();
        tally.add(range, &counts).unwrap();
        assert!(tally.estimate(&spec, &effects).is_none() || tally.done() == 7);
    }
    assert_eq!(tally.done(), 7);
    let estimate = tally.estimate(&spec, &effects).unwrap();
    assert_eq!(estimate, power::run(&study, &spec, &|_| {}).unwrap());
    let rejections: usize = estimate
        .measures
        .iter()
        .flat_map(|m| &m.tests)
        .flat_map(|t| &t.power)
        .map(|p| p.rejections)
        .sum();
    assert!(rejections > 0, "a grid where some test rejects");
    let args = [
        "--participants",
        "6,9",
        "--replications",
        "7",
        "--seed",
        "3",
        "--quiet",
    ];
    let (code, csv, err) = power_cli(&[&args[..], &["--format", "csv"]].concat());
    assert_eq!(code, 0, "{err}");
    assert_eq!(power::write::csv(&estimate), csv);
    let (code, svg, err) = power_cli(&[&args[..], &["--format", "svg"]].concat());
    assert_eq!(code, 0, "{err}");
    assert_eq!(power::write::svg(&study.study_id, &spec, &estimate), svg);
}

/// A tally counts each replication once and only the analysis' own.
#[test]
fn a_tally_refuses_a_range_twice_or_outside() {
    let spec = spec(vec![3], 4);
    let mut tally = Tally::new(&spec);
    let one = vec![[[[1, 0]; 4]; 4]];
    tally.add(0..2, &one).unwrap();
    let effects = power::effects(&[]);
    let twice = tally.add(1..3, &one).unwrap_err();
    assert!(twice.contains("1..3 were counted already"), "{twice}");
    let outside = tally.add(3..5, &one).unwrap_err();
    assert!(outside.contains("not within 0..4"), "{outside}");
    let designs = tally.add(2..4, &vec![[[[0; 2]; 4]; 4]; 2]).unwrap_err();
    assert!(designs.contains("2 designs, not 1"), "{designs}");
    assert_eq!(tally.done(), 2);
    assert!(tally.estimate(&spec, &effects).is_none());
    tally.add(2..4, &one).unwrap();
    let estimate = tally.estimate(&spec, &effects).unwrap();
    assert_eq!(estimate.measures[0].tests[0].power[0].rejections, 2);
    assert_eq!(estimate.measures[0].tests[0].power[0].power, 0.5);
}

#[test]
fn bad_input_exits_2_naming_the_flag() {
    let cases: [(&[&str], &str); 13] = [
        (
            &["--hypothesis", "trust: adaptive > non-learner"],
            "invalid --hypothesis `trust: adaptive > non-learner`: unknown measure `trust`",
        ),
        (
            &["--hypothesis", "agreements: adaptive > robot"],
            "unknown strategy `robot`",
        ),
        (
            &[
                "--hypothesis",
                "agreements: adaptive > non-learner",
                "--hypothesis",
                "agreements: non-learner > adaptive",
            ],
            "invalid --hypothesis `agreements: non-learner > adaptive`: ",
        ),
        (&["--participants", "2:1:1"], "--participants"),
        (&["--participants", "2"], "--participants"),
        (&["--participants", "6:0:12"], "--participants"),
        (&["--participants", "12,6"], "--participants"),
        (&["--replications", "0"], "--replications"),
        (&["--alpha", "1.5"], "--alpha"),
        (&["--target", "0"], "--target"),
        (&["--preference-noise", "2"], "--preference-noise"),
        (&["--threads", "0"], "--threads"),
        (&["--null", "random"], "--null"),
    ];
    for (args, needle) in cases {
        // Checked before anything is simulated: the default 1,000 replications never run.
        let (code, out, err) = power_cli(args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(out.is_empty(), "{args:?}");
        assert!(
            err.contains(needle),
            "{args:?}: `{err}` should name `{needle}`"
        );
    }
}

/// A study config's own `hypotheses` replace the paper's, and a bad one is refused naming its
/// entry; `--hypothesis` replaces the config's.
#[test]
fn a_study_declares_its_hypotheses() {
    let dir = std::env::temp_dir().join(format!("trustaware-hyp-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut config: Value = serde_json::from_str(&std::fs::read_to_string(STUDY).unwrap()).unwrap();
    config["hypotheses"] = serde_json::json!(["end_trust: adaptive > non-adaptive"]);
    let good = dir.join("good.json");
    std::fs::write(&good, config.to_string()).unwrap();
    let quick = ["--participants", "3", "--replications", "2", "--quiet"];
    let (code, out, err) = run(
        &[&["power", "--study", good.to_str().unwrap()], &quick[..]].concat(),
        "",
    );
    assert_eq!(code, 0, "{err}");
    let lines: Vec<&str> = out
        .lines()
        .skip(2)
        .take_while(|l| l.starts_with("  "))
        .collect();
    assert_eq!(lines.len(), 1, "{out}");
    assert!(
        lines[0].starts_with("  end_trust: adaptive > non-adaptive  "),
        "{out}"
    );
    let (code, out, err) = run(
        &[
            &["power", "--study", good.to_str().unwrap()],
            &quick[..],
            &["--hypothesis", "agreements: adaptive > non-learner"],
        ]
        .concat(),
        "",
    );
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("\n  agreements: adaptive > non-learner  "),
        "{out}"
    );
    assert!(
        !out.contains("\n  end_trust: adaptive > non-adaptive  "),
        "{out}"
    );
    config["hypotheses"] = serde_json::json!([
        "end_trust: adaptive > non-adaptive",
        "end_trust: adaptive >"
    ]);
    let bad = dir.join("bad.json");
    std::fs::write(&bad, config.to_string()).unwrap();
    let (code, _, err) = run(
        &[&["power", "--study", bad.to_str().unwrap()], &quick[..]].concat(),
        "",
    );
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("hypotheses[1]") && err.contains("unknown strategy ``"),
        "{err}"
    );
}

/// Power of a two-sided t-test at level `level` with `df` degrees of freedom and
/// noncentrality `lambda`: `P(|Z + lambda| > c sqrt(V / df))` for `V ~ chi-square(df)`, by
/// Simpson's rule over `V` (20,000 intervals up to the mean + 40 SD: error far below 1e-6).
fn noncentral_t_power(lambda: f64, df: f64, level: f64) -> f64 {
    use statrs::distribution::{ChiSquared, Continuous, ContinuousCDF, Normal, StudentsT};
    let c = StudentsT::new(0.0, 1.0, df)
        .unwrap()
        .inverse_cdf(1.0 - level / 2.0);
    let (chi, z) = (ChiSquared::new(df).unwrap(), Normal::standard());
    let reject = |v: f64| {
        let s = (v / df).sqrt();
        (1.0 - z.cdf(c * s - lambda) + z.cdf(-c * s - lambda)) * chi.pdf(v)
    };
    let (steps, top) = (20_000, df + 40.0 * (2.0 * df).sqrt());
    let h = top / steps as f64;
    let inner: f64 = (1..steps)
        .map(|i| reject(i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 })
        .sum();
    h / 3.0 * (inner + reject(top)) // the density is 0 at v = 0 for df > 2
}

/// Power of the uncorrected F test of `F(d1, d2)` with noncentrality `lambda`: the Poisson
/// mixture `sum_j Pois(j; lambda / 2) P(Beta(d1 / 2 + j, d2 / 2) > d1 f / (d1 f + d2))` at the
/// critical `f`, summed to j = 400 (the Poisson tail beyond is below 1e-12 for lambda < 50).
fn noncentral_f_power(lambda: f64, d1: f64, d2: f64, alpha: f64) -> f64 {
    use statrs::distribution::{Beta, ContinuousCDF, Discrete, FisherSnedecor, Poisson};
    let f = FisherSnedecor::new(d1, d2)
        .unwrap()
        .inverse_cdf(1.0 - alpha);
    let x = d1 * f / (d1 * f + d2);
    let pois = Poisson::new(lambda / 2.0).unwrap();
    (0..400u64)
        .map(|j| pois.pmf(j) * Beta::new(d1 / 2.0 + j as f64, d2 / 2.0).unwrap().sf(x))
        .sum()
}

/// A known effect against the analytic power (issue 13, item 4). Means 0, 0, 1.2 and unit
/// noise, N = 12, R = 1000 per measure: each Bonferroni pair is a paired t-test at alpha / 3
/// of differences with SD sqrt(2), noncentrality `(mu_a - mu_b) sqrt(N / 2)`; the omnibus is
/// the F test with noncentrality `N sum (mu_j - mean)^2 = 11.52` on (2, 22) df. Each estimate is
/// within 3 of its Monte Carlo standard errors `sqrt(p (1 - p) / R)` of the analytic power (p
/// the analytic value). The omnibus as `analyze` runs it switches to Greenhouse-Geisser when
/// Mauchly rejects (about 5% of replications under this spherical design), which can only lower
/// its power, by less than that 5%; the analytic powers here are 0.816 (omnibus), 0.564
/// (each pair with the effect) and 0.0167 (the null pair).
#[test]
fn a_known_effect_has_the_analytic_power_within_monte_carlo_error() {
    let spec = spec(vec![12], 1000);
    let means = [0.0, 0.0, 1.2];
    let estimate = power::estimate(&spec, synthetic(means), &|_| {}).unwrap();
    let (n, r) = (12.0, spec.replications as f64);
    let grand = means.iter().sum::<f64>() / 3.0;
    let lambda_f = n * means.iter().map(|m| (m - grand).powi(2)).sum::<f64>();
    let pairs = [(0, 1), (0, 2), (1, 2)];
    let mut analytic = vec![noncentral_f_power(
        lambda_f,
        2.0,
        2.0 * (n - 1.0),
        spec.alpha,
    )];
    analytic.extend(pairs.map(|(a, b)| {
        let lambda = (means[a] - means[b]) * (n / 2.0).sqrt();
        noncentral_t_power(lambda, n - 1.0, spec.alpha / 3.0)
    }));
    // The references themselves: no effect has the level's power; G*Power's example of a
    // paired t-test (d_z = 0.5, N = 34, two-sided alpha 0.05) has power 0.8077775.
    assert!(
        (analytic[1] - spec.alpha / 3.0).abs() < 1e-6,
        "{}",
        analytic[1]
    );
    assert!((noncentral_f_power(1e-12, 2.0, 22.0, 0.05) - 0.05).abs() < 1e-9);
    let gpower = noncentral_t_power(0.5 * 34f64.sqrt(), 33.0, 0.05);
    assert!((gpower - 0.8077775).abs() < 1e-5, "{gpower}");
    for m in &estimate.measures {
        for (t, p) in m.tests.iter().zip(&analytic) {
            let tolerance = 3.0 * (p * (1.0 - p) / r).sqrt();
            let got = t.power[0].any_direction;
            assert!(
                (got - p).abs() <= tolerance,
                "{} {}: {got} not within {tolerance} of {p}",
                m.measure,
                t.test
            );
            // The paper's hypotheses name both pairs with the adaptive learner, which is ahead
            // here: the other tail (a significant t below -3.0 with noncentrality 2.94) has
            // probability below 1e-5, so all their power is in the predicted direction.
            if t.hypothesis.is_some() {
                assert_eq!(t.power[0].power, got, "{} {}", m.measure, t.test);
                assert_eq!(t.power[0].sign_errors, 0.0);
            }
        }
    }
}

/// The same known effect (the adaptive learner 1.2 noise units ahead) against the hypotheses
/// turned round (the fixed agents ahead): their power is that of a rejection in the wrong
/// tail (below 1e-5, so 0 in 1000 replications), their sign errors are the analytic
/// two-sided power 0.564 within 3 Monte Carlo standard errors, and each verdict says the
/// simulated effect runs the other way. The effect itself, from the pilot of 600 people: the
/// differences have SD sqrt(2), so `d_z = -1.2 / sqrt(2) = -0.849` for (fixed - adaptive),
/// within 3 of its large-sample standard errors `sqrt(1 / 600 + d_z^2 / 1200) = 0.048`, and the
/// reported 95% interval is `d_z +- 1.96` of them.
#[test]
fn a_hypothesis_against_the_effect_has_no_power_and_its_sign_errors() {
    let mut spec = spec(vec![12], 1000);
    spec.hypotheses = trustaware::hypothesis::parse_list(
        "hypotheses",
        &[
            "agreements: non-learner > adaptive".into(),
            "agreements: non-adaptive > adaptive".into(),
            "performance: adaptive < non-learner".into(),
        ],
    )
    .unwrap();
    let estimate = power::estimate(&spec, synthetic([0.0, 0.0, 1.2]), &|_| {}).unwrap();
    let analytic = noncentral_t_power(1.2 * 6f64.sqrt(), 11.0, spec.alpha / 3.0);
    let tolerance = 3.0 * (analytic * (1.0 - analytic) / 1000.0).sqrt();
    let agreements = &estimate.measures[2];
    for t in &agreements.tests[2..] {
        assert!(t.hypothesis.is_some(), "{}", t.test);
        assert_eq!(t.power[0].power, 0.0, "{}", t.test);
        let wrong = t.power[0].sign_errors;
        assert!(
            (wrong - analytic).abs() <= tolerance,
            "{}: {wrong} vs {analytic}",
            t.test
        );
    }
    // Performance names one pair only; its other pairs count either direction.
    let performance = &estimate.measures[3];
    assert_eq!(performance.tests[1].hypothesis, None);
    assert_eq!(performance.tests[3].hypothesis, None);
    assert_eq!(
        performance.tests[2].hypothesis.as_deref(),
        Some("performance: adaptive < non-learner")
    );
    assert_eq!(estimate.hypotheses.len(), 3);
    let true_dz = -1.2 / 2f64.sqrt();
    let se = (1.0 / 600.0 + true_dz * true_dz / 1200.0).sqrt();
    for h in &estimate.hypotheses {
        assert!(!h.in_direction, "{}", h.hypothesis);
        assert!(
            h.verdict
                .starts_with("the simulated effect runs the other way"),
            "{}",
            h.verdict
        );
        let e = h.effect.unwrap();
        assert_eq!(e.people, 600);
        // Each hypothesis' effect is `strategy - versus`: (fixed - adaptive) for the first
        // two, (adaptive - fixed) for the third.
        let want = if h.hypothesis.starts_with("performance") {
            -true_dz
        } else {
            true_dz
        };
        let dz = e.effect_size.unwrap();
        assert!(
            (dz - want).abs() < 3.0 * se,
            "{}: {dz} vs {want}",
            h.hypothesis
        );
        let half = 1.96 * (1.0 / 600.0 + dz * dz / 1200.0).sqrt();
        assert!((e.effect_size_low.unwrap() - (dz - half)).abs() < 1e-12);
        assert!((e.effect_size_high.unwrap() - (dz + half)).abs() < 1e-12);
    }
}

/// A hypothesis the grid cannot reach says so, with the largest N; one that the simulated
/// people cannot answer says it is not simulated.
#[test]
fn the_verdicts_name_an_unreached_target_and_an_unsimulated_measure() {
    let mut spec = spec(vec![3, 4], 100);
    spec.hypotheses = trustaware::hypothesis::parse_list(
        "hypotheses",
        &[
            "average_trust: adaptive > non-learner".into(),
            "workload: adaptive < non-learner".into(),
        ],
    )
    .unwrap();
    let estimate = power::estimate(&spec, synthetic([0.0, 0.0, 0.3]), &|_| {}).unwrap();
    let [trust, workload] = &estimate.hypotheses[..] else {
        panic!()
    };
    assert!(trust.in_direction);
    assert!(
        trust
            .verdict
            .starts_with("80% power not reached by N = 4, 90% power not reached by N = 4; d_z = "),
        "{}",
        trust.verdict
    );
    assert_eq!(workload.test, None);
    assert!(
        workload.verdict.starts_with("not simulated"),
        "{}",
        workload.verdict
    );
}

/// The text names how the rows are filled: 4 people are rows 2/1/1, and each measure has its
/// table with the four tests and the smallest N for each target.
#[test]
fn the_text_says_how_rows_are_filled() {
    let (code, out, err) = power_cli(&["--participants", "4", "--replications", "2", "--quiet"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("least-used row"), "{out}");
    assert!(out.contains("     4     2/1/1"), "{out}");
    for label in [
        "Average trust",
        "End-of-mission trust",
        "Agreements",
        "Performance",
    ] {
        assert!(out.contains(&format!("\n{label}\n")), "{label}");
    }
    assert_eq!(
        out.matches("80%: ").count(),
        16,
        "a target line per measure x test"
    );
}
