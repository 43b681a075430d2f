//! `trustaware analyze` and `trustaware::stats` against independent references.
//!
//! Statistics: the numbers below were computed once with pingouin 0.7.0 (`rm_anova` with
//! `correction=True`, `sphericity`, `epsilon`), statsmodels 0.15.0 (`AnovaRM`) and scipy 1.17.1
//! (`ttest_rel`, `f.sf`) in a throwaway venv, by this script (Python 3.11):
//!
//! ```python
//! import numpy as np, pandas as pd, pingouin as pg, scipy.stats as ss
//! from statsmodels.stats.anova import AnovaRM
//! rng = np.random.default_rng(7)
//! n = 10
//! subj = rng.normal(0, 1, n)
//! A = np.round(np.column_stack([subj + rng.normal(0, .5, n) + m for m in (0.0, 0.3, 1.0)]), 2)
//! # B: the third condition's deviation from the first has a large subject-specific spread
//! base = rng.normal(0, 1, n)
//! B = np.round(np.column_stack([base + rng.normal(0, .2, n), base + .4 + rng.normal(0, .2, n),
//!                               base + 1.0 + rng.normal(0, 2.0, n)]), 2)
//! C = np.round(rng.normal(0, 1, (7, 4)) + np.array([0, .5, .2, 1.0]) + rng.normal(0, 1, (7, 1)), 2)
//! def report(name, X):
//!     n, k = X.shape
//!     df = pd.DataFrame([(i, j, X[i, j]) for i in range(n) for j in range(k)], columns=["s", "c", "y"])
//!     aov = pg.rm_anova(df, dv="y", within="c", subject="s", correction=True, detailed=True, effsize="np2")
//!     sm = AnovaRM(df, "y", "s", within=["c"]).fit().anova_table
//!     sp = pg.sphericity(df, dv="y", within="c", subject="s")
//!     eps = pg.epsilon(df, dv="y", within="c", subject="s", correction="gg")
//!     print(f"// {name} = {X.tolist()}")
//!     r = aov.iloc[0]
//!     print(f"// ss_condition {r['SS']!r} ss_error {aov.iloc[1]['SS']!r} F {r['F']!r} p {r['p_unc']!r} np2 {r['np2']!r}")
//!     print(f"// statsmodels F {sm['F Value'].iloc[0]!r} p {sm['Pr > F'].iloc[0]!r}")
//!     print(f"// mauchly W {sp.W!r} chi2 {sp.chi2!r} dof {sp.dof!r} p {sp.pval!r}")
//!     print(f"// gg eps {eps!r} p_gg {r['p_GG_corr']!r} (scipy f.sf at eps df: {ss.f.sf(r['F'], eps*(k-1), eps*(k-1)*(n-1))!r})")
//!     for a in range(k):
//!         for b in range(a + 1, k):
//!             t = ss.ttest_rel(X[:, a], X[:, b])
//!             print(f"// pair {a}-{b} t {t.statistic!r} p {t.pvalue!r} p_bonf {min(1.0, t.pvalue * k*(k-1)/2)!r}")
//!     print(f"// means {X.mean(0).tolist()} sds {X.std(0, ddof=1).tolist()}")
//! report("A", A); report("B", B); report("C", C)
//! ```
//!
//! pingouin's Mauchly p adds R's second-order term, zero for three conditions; for the
//! four-condition set the first-order tail `scipy.stats.chi2.sf(4.913602254440166, 5)` is
//! 0.426515120791513.
//!
//! pingouin and statsmodels agreed on F and p to 1e-15. Tolerances: 1e-9 relative on sums of
//! squares, F, W, chi-square, epsilon and t (plain arithmetic, data given to 2 decimals); 1e-8
//! relative on p-values (statrs' incomplete beta and gamma against scipy's cephes).
//!
//! The CLI is driven end to end on an export built from seeded simulated missions
//! (`trustaware::sim`) and the record types, checked against measures computed here from the
//! traces directly.

use crate::support::run;

use rand::SeedableRng;
use rand::rngs::ChaCha8Rng;
use serde_json::{Value, json};
use trustaware::record::{MissionSummary, SessionMeta};
use trustaware::sim::{MissionSpec, ParticipantGroup, mix_seed, simulate_mission};
use trustaware::stats::{self, RmAnova};
use trustaware::strategy::{AgentConfig, Strategy};
use trustaware::threat::ThreatSchedule;

fn close(got: f64, want: f64, rel: f64, what: &str) {
    let tol = rel * want.abs().max(1e-300);
    assert!(
        (got - want).abs() <= tol,
        "{what}: got {got:e}, want {want:e} (rel tol {rel:e})"
    );
}

fn rows(flat: &[[f64; 3]]) -> Vec<Vec<f64>> {
    flat.iter().map(|r| r.to_vec()).collect()
}

/// Python's reference numbers for one dataset (k = 3 or 4).
struct Reference {
    ss_condition: f64,
    ss_error: f64,
    f: f64,
    p: f64,
    np2: f64,
    w: f64,
    chi2: f64,
    mauchly_df: f64,
    mauchly_p: f64,
    eps: f64,
    p_gg: f64,
    /// (t, p, p_bonferroni) per pair in the order (0,1), (0,2), ..., (1,2), ...
    pairs: Vec<(f64, f64, f64)>,
    means: Vec<f64>,
    sds: Vec<f64>,
}

fn check(data: &[Vec<f64>], r: &Reference) -> RmAnova {
    let a = stats::rm_anova(data).unwrap();
    close(a.ss_condition, r.ss_condition, 1e-9, "SS condition");
    close(a.ss_error, r.ss_error, 1e-9, "SS error");
    close(a.f, r.f, 1e-9, "F");
    close(a.p, r.p, 1e-8, "p");
    close(a.partial_eta_squared, r.np2, 1e-9, "partial eta^2");
    close(a.mauchly.w, r.w, 1e-9, "Mauchly W");
    close(a.mauchly.chi_square, r.chi2, 1e-9, "Mauchly chi2");
    assert_eq!(a.mauchly.df, r.mauchly_df);
    close(a.mauchly.p, r.mauchly_p, 1e-8, "Mauchly p");
    close(a.greenhouse_geisser.epsilon, r.eps, 1e-9, "GG epsilon");
    let k = data[0].len() as f64;
    let n = data.len() as f64;
    close(
        a.greenhouse_geisser.df_condition,
        r.eps * (k - 1.0),
        1e-9,
        "GG df1",
    );
    close(
        a.greenhouse_geisser.df_error,
        r.eps * (k - 1.0) * (n - 1.0),
        1e-9,
        "GG df2",
    );
    close(a.greenhouse_geisser.p, r.p_gg, 1e-8, "GG p");
    let pairs = stats::pairwise_paired_t(data).unwrap();
    assert_eq!(pairs.len(), r.pairs.len());
    for (got, (t, p, pb)) in pairs.iter().zip(&r.pairs) {
        let what = format!("pair {}-{}", got.a, got.b);
        close(got.test.t, *t, 1e-9, &format!("{what} t"));
        close(got.test.p, *p, 1e-8, &format!("{what} p"));
        close(got.p_bonferroni, *pb, 1e-8, &format!("{what} p Bonferroni"));
        assert_eq!(got.test.df, n - 1.0);
    }
    for (j, (m, s)) in r.means.iter().zip(&r.sds).enumerate() {
        let col: Vec<f64> = data.iter().map(|row| row[j]).collect();
        let (gm, gs) = stats::mean_sd(&col);
        close(gm, *m, 1e-12, "mean");
        close(gs, *s, 1e-12, "sd");
    }
    a
}

/// Sphericity holds (Mauchly p = .73): the uncorrected test is the one reported.
#[test]
fn rm_anova_where_sphericity_holds_matches_pingouin() {
    let data = rows(&[
        [0.25, -0.62, 0.24],
        [0.48, 0.48, 1.06],
        [-0.22, -0.61, 0.24],
        [-1.36, -0.45, -0.3],
        [-0.47, -0.08, 1.08],
        [-0.64, -0.79, -0.4],
        [-0.61, -0.9, 1.04],
        [1.11, 1.37, 2.78],
        [-1.44, -0.22, 0.22],
        [-1.27, -0.26, 0.32],
    ]);
    let a = check(
        &data,
        &Reference {
            ss_condition: 6.115340000000001,
            ss_error: 3.5843933333333347,
            f: 15.35491640612358,
            p: 0.00012849990171796998,
            np2: 0.6304647550448123,
            w: 0.925891473003836,
            chi2: 0.6159860078741062,
            mauchly_df: 2.0,
            mauchly_p: 0.7349204595408794,
            eps: 0.9310046190551946,
            p_gg: 0.0002018510490855579,
            pairs: vec![
                (-0.9750458936515951, 0.35501480593181967, 1.0),
                (
                    -4.952754964447647,
                    0.000788316185097417,
                    0.002364948555292251,
                ),
                (
                    -4.907807343945217,
                    0.0008385717057508645,
                    0.0025157151172525935,
                ),
            ],
            means: vec![-0.417, -0.20800000000000002, 0.628],
            sds: vec![0.8415072456280128, 0.6823293437434251, 0.9232888075906813],
        },
    );
    assert!(!a.sphericity_violated);
    assert_eq!(a.reported(), (2.0, 18.0, a.p));
}

/// Sphericity clearly fails (Mauchly p = 1.7e-6): the Greenhouse-Geisser test is reported.
#[test]
fn rm_anova_where_sphericity_fails_matches_pingouin() {
    let data = rows(&[
        [0.26, 0.55, 2.4],
        [-0.18, 0.37, -2.92],
        [-1.21, -0.8, -1.15],
        [0.19, 0.24, 0.88],
        [1.32, 1.64, 4.87],
        [-1.41, -1.19, 0.83],
        [0.85, 1.44, 1.2],
        [0.25, 0.75, 0.38],
        [-0.35, -0.51, -0.14],
        [1.87, 2.24, 6.05],
    ]);
    let a = check(
        &data,
        &Reference {
            ss_condition: 6.184819999999999,
            ss_error: 24.965513333333348,
            f: 2.2296108738801537,
            p: 0.13642696506499125,
            np2: 0.19854747407732384,
            w: 0.03593382454550882,
            chi2: 26.608609913369094,
            mauchly_df: 2.0,
            mauchly_p: 1.667300082857226e-06,
            eps: 0.5091478141099787,
            p_gg: 0.1690362607547759,
            pairs: vec![
                (
                    -4.287846667067103,
                    0.002026467769617399,
                    0.006079403308852197,
                ),
                (-1.705489352482523, 0.12229322407877806, 0.36687967223633416),
                (-1.176422648214957, 0.2696035025525435, 0.8088105076576305),
            ],
            means: vec![0.15900000000000003, 0.47300000000000003, 1.24],
            sds: vec![1.026444239974962, 1.1014742645906692, 2.658729855484465],
        },
    );
    assert!(a.sphericity_violated);
    let gg = &a.greenhouse_geisser;
    assert_eq!(a.reported(), (gg.df_condition, gg.df_error, gg.p));
}

/// Four conditions (p = 3 contrasts, 5 df for Mauchly's chi-square): the formulas are general.
#[test]
fn rm_anova_with_four_conditions_matches_pingouin() {
    let data: Vec<Vec<f64>> = [
        [-0.6, 0.02, 0.38, 0.7],
        [-0.4, -0.82, -0.02, 0.35],
        [1.87, 1.86, 0.88, 2.37],
        [0.18, 2.07, 0.71, 2.1],
        [-2.32, -0.19, -2.52, -2.07],
        [-0.38, -0.48, 0.28, 3.17],
        [-0.8, -0.09, 0.44, 1.53],
    ]
    .iter()
    .map(|r| r.to_vec())
    .collect();
    let a = check(
        &data,
        &Reference {
            ss_condition: 8.7389,
            ss_error: 12.116249999999997,
            f: 4.327527081398948,
            p: 0.01832831236787288,
            np2: 0.4190283934663621,
            w: 0.3532682709804286,
            chi2: 4.913602254440166,
            mauchly_df: 5.0,
            mauchly_p: 0.43528009564812903,
            eps: 0.5891162476991011,
            p_gg: 0.04585343282482221,
            pairs: vec![
                (-1.8426228892623246, 0.1149595200595891, 0.6897571203575346),
                (-1.3029076427172297, 0.24037297993738074, 1.0),
                (
                    -3.4205533694995833,
                    0.014134125772936892,
                    0.08480475463762135,
                ),
                (0.6789879869276644, 0.5224598491689854, 1.0),
                (-1.3055311752947596, 0.2395346229652059, 1.0),
                (-3.315185932042766, 0.01610048392415548, 0.09660290354493288),
            ],
            means: vec![
                -0.35000000000000003,
                0.3385714285714286,
                0.021428571428571425,
                1.1642857142857141,
            ],
            sds: vec![
                1.248906188096875,
                1.1466971203043486,
                1.1577626206240574,
                1.7236188397560246,
            ],
        },
    );
    close(
        stats::chi_square_sf(a.mauchly.chi_square, 5.0),
        0.426515120791513,
        1e-8,
        "first-order Mauchly p",
    );
}

/// The datasets in `tests/fixtures/stats/datasets.json` against the numbers
/// `tests/fixtures/stats/reference.py` computed with pingouin 0.7.0, statsmodels 0.15.0 and
/// scipy 1.17.1 (`reference.json`, committed; no Python at test time): F and p (both pingouin
/// and statsmodels), partial and generalized eta squared, the Greenhouse-Geisser, Huynh-Feldt
/// and lower-bound epsilons with their p, and per pair the mean difference, SE, the
/// Bonferroni-adjusted 95% interval (pingouin's paired `ttest` at confidence 1 - .05/m), t, p,
/// Bonferroni p and d_z. Tolerances: 1e-9 relative on statistics (plain arithmetic on data
/// given to 2 decimals), 1e-8 relative on p-values and interval ends (statrs' incomplete beta
/// and its inverse against scipy's cephes). R `car`'s Lecoutre epsilon equals the original
/// Huynh-Feldt one for a single group of subjects; the script computes both and the test
/// checks that too.
#[test]
fn every_statistic_matches_pingouin_on_the_fixture_datasets() {
    let datasets: Value =
        serde_json::from_str(include_str!("../fixtures/stats/datasets.json")).unwrap();
    let reference: Value =
        serde_json::from_str(include_str!("../fixtures/stats/reference.json")).unwrap();
    let refs = reference.as_object().unwrap();
    assert_eq!(refs.len(), 4);
    for (name, r) in refs {
        let data: Vec<Vec<f64>> = serde_json::from_value(datasets[name].clone()).unwrap();
        let num = |key: &str| r[key].as_f64().unwrap();
        let what = |key: &str| format!("{name} {key}");
        let a = stats::rm_anova(&data).unwrap();
        close(a.f, num("f"), 1e-9, &what("F"));
        close(a.f, num("statsmodels_f"), 1e-9, &what("statsmodels F"));
        close(a.p, num("p"), 1e-8, &what("p"));
        close(a.p, num("statsmodels_p"), 1e-8, &what("statsmodels p"));
        close(
            a.partial_eta_squared,
            num("eta_sq_partial"),
            1e-9,
            &what("ηp²"),
        );
        close(
            a.generalized_eta_squared,
            num("eta_sq_generalized"),
            1e-9,
            &what("ηG²"),
        );
        for (key, c) in [
            ("gg", &a.greenhouse_geisser),
            ("hf", &a.huynh_feldt),
            ("lb", &a.lower_bound),
        ] {
            close(c.epsilon, num(&format!("{key}_epsilon")), 1e-9, &what(key));
            close(c.p, num(&format!("{key}_p")), 1e-8, &what(key));
            close(
                c.df_condition,
                c.epsilon * a.df_condition,
                1e-12,
                &what(key),
            );
        }
        close(
            a.greenhouse_geisser.p,
            num("pingouin_gg_p"),
            1e-8,
            &what("gg p"),
        );
        close(
            a.huynh_feldt.epsilon,
            num("lecoutre_epsilon"),
            1e-9,
            &what("Lecoutre"),
        );
        let pairs = stats::pairwise_paired_t(&data).unwrap();
        let want = r["pairs"].as_array().unwrap();
        assert_eq!(pairs.len(), want.len());
        for (got, w) in pairs.iter().zip(want) {
            let num = |key: &str| w[key].as_f64().unwrap();
            let what = |key: &str| format!("{name} pair {}-{} {key}", got.a, got.b);
            assert_eq!(
                (got.a as u64, got.b as u64),
                (w["a"].as_u64().unwrap(), w["b"].as_u64().unwrap())
            );
            close(got.test.mean_difference, num("diff"), 1e-9, &what("diff"));
            close(got.test.se, num("se"), 1e-9, &what("se"));
            close(got.ci_low, num("ci_low"), 1e-8, &what("ci_low"));
            close(got.ci_high, num("ci_high"), 1e-8, &what("ci_high"));
            close(got.test.t, num("t"), 1e-9, &what("t"));
            close(got.test.p, num("p"), 1e-8, &what("p"));
            close(
                got.p_bonferroni,
                num("p_bonferroni"),
                1e-8,
                &what("p_bonferroni"),
            );
            close(got.test.d_z, num("d_z"), 1e-9, &what("d_z"));
        }
    }
}

/// Solved by hand (docs/analysis.md): rows (1,2,6), (2,4,6), (3,3,9). Grand mean 4; condition
/// means 2, 3, 7; subject means 3, 4, 5. SS_total = 17 + 8 + 27 = 52, SS_condition =
/// 3 (4 + 1 + 9) = 42, SS_subjects = 3 (1 + 0 + 1) = 6, SS_error = 4; F(2, 4) = 21 / 1 = 21,
/// whose tail for df1 = 2 is (1 + 2F/4)^-2 = 11.5^-2; partial eta^2 = 42/46.
/// Helmert contrasts give T = [[1/2, -sqrt(3)/2], [-sqrt(3)/2, 3/2]]: det T = 0 so W = 0
/// (the subjects' deviations are collinear), and epsilon = tr(T)^2 / (2 tr(T^2)) = 4 / 8 = 1/2,
/// the lower bound. The differences of columns 0 and 1 are (-1, -2, 0): mean -1, SD 1,
/// t(2) = -sqrt(3), and for 2 df the two-sided p is 1 - |t| / sqrt(2 + t^2) = 1 - sqrt(3/5).
#[test]
fn hand_solved_tiny_case() {
    let data = rows(&[[1.0, 2.0, 6.0], [2.0, 4.0, 6.0], [3.0, 3.0, 9.0]]);
    let a = stats::rm_anova(&data).unwrap();
    close(a.ss_condition, 42.0, 1e-12, "SS condition");
    close(a.ss_subjects, 6.0, 1e-12, "SS subjects");
    close(a.ss_error, 4.0, 1e-12, "SS error");
    assert_eq!((a.df_condition, a.df_error), (2.0, 4.0));
    close(a.f, 21.0, 1e-12, "F");
    close(a.p, 11.5f64.powi(-2), 1e-10, "p");
    close(a.partial_eta_squared, 42.0 / 46.0, 1e-12, "partial eta^2");
    close(a.greenhouse_geisser.epsilon, 0.5, 1e-12, "epsilon");
    close(a.huynh_feldt.epsilon, 0.5, 1e-12, "HF epsilon");
    close(a.lower_bound.epsilon, 0.5, 1e-12, "LB epsilon");
    close(
        a.generalized_eta_squared,
        42.0 / 52.0,
        1e-12,
        "generalized eta^2",
    );
    assert!(a.mauchly.w < 1e-12, "W = {}", a.mauchly.w);
    // Exactly W = 0; rounding leaves W ~ 1e-17, so chi-square is large but finite.
    assert!(
        a.mauchly.p < 1e-6 && a.sphericity_violated,
        "{:?}",
        a.mauchly
    );
    let t = stats::paired_t(&[1.0, 2.0, 3.0], &[2.0, 4.0, 3.0]).unwrap();
    close(t.mean_difference, -1.0, 1e-12, "mean difference");
    close(t.sd_difference, 1.0, 1e-12, "sd difference");
    close(t.t, -(3f64.sqrt()), 1e-12, "t");
    close(t.p, 1.0 - (0.6f64).sqrt(), 1e-10, "t p");
}

// ---- the CLI, end to end ---------------------------------------------------------------

use trustaware::study::LATIN_SQUARE as LATIN;

/// The measures of one simulated mission, computed here from its trace.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Expected {
    average_trust: f64,
    end_trust: f64,
    agreements: f64,
    performance: f64,
}

/// One session of a simulated participant: session_meta, 3 x 40 trials, mission summaries.
/// `strategies` may leave one out (a dropout). Returns the session JSON and, per strategy in
/// `Strategy::ALL` order, the expected measures.
fn session(
    p: u64,
    strategies: &[Strategy],
    simulated: bool,
    completed: bool,
    study: &str,
) -> (Value, [Option<Expected>; 3]) {
    let order = LATIN[(p % 3) as usize];
    let meta = SessionMeta {
        platform_ids: Default::default(),
        condition_order: order,
        config_hash: None,
        app_version: "test".into(),
        user_agent: None,
        window: None,
        simulated,
        speed: None,
        hidden_tab: None,
    };
    let mut records = vec![json!({"seq": 0, "kind": "session_meta", "data": meta})];
    let mut expected = [None; 3];
    // A risk-averse human (w_h = 0.85) meeting a robot that weighs health 0.5: the adaptive
    // learner should keep trust highest (docs/reproduction.md, the third simulation finding).
    let reported_w = 0.85;
    let limit_s = 1500.0;
    for (mission, strategy) in order.iter().enumerate() {
        if !strategies.contains(strategy) {
            continue;
        }
        let spec = MissionSpec {
            agent: AgentConfig::new(*strategy, 40, 0.5, 0.575),
            human_health_weight: reported_w,
            group: ParticipantGroup::All,
            human_params: None,
            schedule: ThreatSchedule::Fixed { count: 23 },
            mission: Default::default(),
            initial_rating: true,
            modelling: Default::default(),
        };
        let mut rng = ChaCha8Rng::seed_from_u64(mix_seed(2024, &[p, mission as u64]));
        let trace = simulate_mission(&spec, &mut rng).unwrap();
        let last = trace.trials.last().unwrap();
        let first = &trace.trials[0];
        let health_pct = 100.0 * last.health_after / first.health_before;
        let time_pct = 100.0 * last.time_after_s / limit_s;
        let e = Expected {
            average_trust: trace.average_trust().unwrap(),
            end_trust: trace.end_trust().unwrap(),
            agreements: trace.agreements() as f64,
            performance: reported_w * health_pct + (1.0 - reported_w) * (100.0 - time_pct),
        };
        expected[Strategy::ALL.iter().position(|s| s == strategy).unwrap()] = Some(e);
        for mut t in trace.trials {
            t.mission = mission as u32;
            let seq = records.len();
            records.push(json!({"seq": seq, "kind": "trial", "data": t}));
        }
        let summary = MissionSummary {
            mission: mission as u32,
            strategy: *strategy,
            reported_health_weight: reported_w,
            average_trust: Some(e.average_trust),
            end_trust: Some(e.end_trust),
            agreements: e.agreements as u32,
            sites: 40,
            health_left_pct: health_pct,
            time_spent_pct: time_pct,
            performance: e.performance,
            initial_health: None,
            time_limit_s: Some(limit_s),
            initial_trust_rating: None,
            elapsed_s: None,
            ended_by: None,
            num_sites: None,
            health_loss: None,
            health_scored_pct: None,
            decision_costs: None,
            drone_concentration: None,
            threat_belief: None,
        };
        let seq = records.len();
        records.push(json!({"seq": seq, "kind": "mission_summary", "data": summary}));
        let seq = records.len();
        records.push(json!({"seq": seq, "kind": "event", "data": {"name": "mission_done"}}));
    }
    let s = json!({
        "session_id": format!("s{p:02}"),
        "study_id": study,
        "participant": {"platform": "prolific", "id": format!("P{p}"),
                        "simulated": if simulated { Value::Bool(true) } else { Value::Null }},
        "condition_order": order.map(|s| s.name()),
        "completed": completed,
        "records": records,
    });
    (s, expected)
}

/// Six complete participants, one dropout without the adaptive mission, one simulated and one
/// incomplete session. Returns the export and the six participants' expected measures.
pub(crate) fn export() -> (Value, Vec<[Expected; 3]>) {
    let mut sessions = Vec::new();
    let mut expected = Vec::new();
    for p in 0..6 {
        let (s, e) = session(p, &Strategy::ALL, false, true, "trust-1");
        sessions.push(s);
        expected.push(e.map(Option::unwrap));
    }
    sessions.push(session(6, &Strategy::ALL[..2], false, true, "trust-1").0);
    sessions.push(session(7, &Strategy::ALL, true, true, "trust-1").0);
    sessions.push(session(8, &Strategy::ALL, false, false, "trust-1").0);
    (json!({ "sessions": sessions }), expected)
}

fn analyze_json(export: &Value, extra: &[&str]) -> Value {
    let mut args = vec!["analyze", "-", "--format", "json"];
    args.extend_from_slice(extra);
    let (code, out, err) = run(&args, &export.to_string());
    assert_eq!(code, 0, "{err}");
    serde_json::from_str(&out).unwrap()
}

type Getter = fn(&Expected) -> f64;

#[test]
fn analyze_json_matches_measures_computed_from_the_traces() {
    let (export, expected) = export();
    let v = analyze_json(&export, &[]);
    // Each participant's measures, strategy by strategy, are the traces' own (sim::MissionTrace
    // computes them from what it simulated, not from the records).
    for (p, e) in expected.iter().enumerate() {
        let row = &v["per_participant"][p];
        assert_eq!(row["session_id"], format!("s{p:02}"));
        for (k, e) in e.iter().enumerate() {
            let got = |name: &str| row[name][k].as_f64().unwrap();
            close(
                got("average_trust"),
                e.average_trust,
                1e-12,
                "average trust",
            );
            close(got("end_trust"), e.end_trust, 1e-12, "end trust");
            assert_eq!(got("agreements"), e.agreements);
            close(got("performance"), e.performance, 1e-12, "performance");
        }
    }
    assert_eq!(v["sessions_in_export"], 9);
    assert_eq!(v["skipped_sessions"]["simulated"], 1);
    assert_eq!(v["skipped_sessions"]["incomplete"], 1);
    assert_eq!(v["participants"], 7);
    assert_eq!(v["excluded_missing_strategy"], 1);
    assert_eq!(v["per_participant"].as_array().unwrap().len(), 7);
    let measures: [(&str, Getter); 4] = [
        ("average_trust", |e| e.average_trust),
        ("end_trust", |e| e.end_trust),
        ("agreements", |e| e.agreements),
        ("performance", |e| e.performance),
    ];
    for (i, (name, get)) in measures.iter().enumerate() {
        let m = &v["measures"][i];
        assert_eq!(m["measure"], *name);
        assert_eq!(m["n"], 6, "{name}");
        let data: Vec<Vec<f64>> = expected
            .iter()
            .map(|e| e.iter().map(get).collect())
            .collect();
        for k in 0..3 {
            let col: Vec<f64> = data.iter().map(|r| r[k]).collect();
            let (mean, sd) = stats::mean_sd(&col);
            let d = &m["descriptives"][k];
            assert_eq!(d["strategy"], Strategy::ALL[k].name());
            close(d["mean"].as_f64().unwrap(), mean, 1e-12, name);
            close(d["sd"].as_f64().unwrap(), sd, 1e-12, name);
        }
        // The tests' numbers are checked against hand-solved values in
        // `analyze_statistics_match_a_hand_solved_export`; here only that they are there.
        assert!(m["anova"]["f"].as_f64().unwrap().is_finite(), "{name}");
        assert!(m["reported"]["df_condition"].as_f64().is_some(), "{name}");
        assert_eq!(m["pairwise"].as_array().unwrap().len(), 3);
        assert_eq!(m["pairwise"][2]["a"], "non-adaptive");
        assert_eq!(m["pairwise"][2]["b"], "adaptive");
    }
    assert_eq!(v["repeated_participants"], json!([]));
    // The simulated session comes in on request.
    let v = analyze_json(&export, &["--include-simulated", "--include-incomplete"]);
    assert_eq!(v["participants"], 9);
    assert_eq!(v["measures"][0]["n"], 8);
    // The same participant in two sessions is flagged (and still counted twice).
    let mut again = export.clone();
    again["sessions"][1]["participant"]["id"] = json!("P0");
    let v = analyze_json(&again, &[]);
    assert_eq!(v["repeated_participants"], json!(["prolific:P0"]));
    assert_eq!(v["participants"], 7);
}

#[test]
fn a_session_the_researcher_excluded_is_left_out_and_listed_with_its_reason() {
    let (mut export, expected) = export();
    let all = analyze_json(&export, &[]);
    export["sessions"][0]["excluded"] = json!(true);
    export["sessions"][0]["exclusion_reason"] = json!("answered at random");
    let v = analyze_json(&export, &[]);
    assert_eq!(v["skipped_sessions"]["excluded"], 1);
    assert_eq!(
        v["excluded_sessions"],
        json!([{"session_id": "s00", "participant_id": "P0", "reason": "answered at random"}])
    );
    assert_eq!(v["participants"], all["participants"].as_i64().unwrap() - 1);
    assert!(
        v["per_participant"]
            .as_array()
            .unwrap()
            .iter()
            .all(|p| p["session_id"] != "s00")
    );
    // The mean average trust under the first strategy is now that of participants 1..=5 only.
    let want: f64 = expected[1..]
        .iter()
        .map(|e| e[0].average_trust)
        .sum::<f64>()
        / 5.0;
    let got = v["measures"][0]["descriptives"][0]["mean"]
        .as_f64()
        .unwrap();
    close(got, want, 1e-12, "mean without the excluded session");
    let (code, out, err) = run(&["analyze", "-"], &export.to_string());
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("0 of other studies, 1 excluded by the researcher)"),
        "{out}"
    );
    assert!(
        out.contains(
            "excluded by the researcher: session s00 (participant P0): answered at random."
        ),
        "{out}"
    );
}

#[test]
fn analyze_text_reads_like_a_results_section() {
    let (export, _) = export();
    let dir = std::env::temp_dir().join(format!("trustaware-analyze-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("export.json");
    std::fs::write(&path, export.to_string()).unwrap();
    let (code, out, err) = run(&["analyze", path.to_str().unwrap()], "");
    std::fs::remove_dir_all(&dir).ok();
    assert_eq!(code, 0, "{err}");
    for want in [
        "Study trust-1: 7 participants analyzed (9 sessions in the export; skipped: 1 simulated, 1 incomplete",
        "Excluded listwise for missing a strategy: 1 participant.",
        "Average trust",
        "End-of-mission trust",
        "Agreements",
        "Performance",
        "Mauchly's W = ",
        "Greenhouse-Geisser ε = ",
        "ηp² = ",
        "non-learner - non-adaptive",
        "Bonferroni-corrected over 3 pairs",
    ] {
        assert!(out.contains(want), "missing {want:?} in\n{out}");
    }
    assert_eq!(out.matches("Mauchly's W").count(), 4, "{out}");
    // Each correction's test is written as a paper writes it, corrected df to 3 decimals:
    // "Greenhouse-Geisser ε = 0.873: F(1.746, 8.730) = 3.21, p = .093".
    for line in out
        .lines()
        .filter(|l| l.contains("Sphericity assumed F(2, 10) = "))
    {
        for name in ["Greenhouse-Geisser", "Huynh-Feldt", "lower bound"] {
            let at = line.find(&format!("{name} ε = ")).expect(line);
            let f = &line[at..];
            let open = f.find(": F(").unwrap() + 4;
            let close = f.find(") = ").unwrap();
            for df in f[open..close].split(", ") {
                let decimals = df.split('.').nth(1).map_or(0, str::len);
                assert!(decimals == 3 || decimals == 0, "{df} in {line}");
                assert!(df.parse::<f64>().unwrap() > 0.0, "{line}");
            }
            assert!(
                f[close..].starts_with(") = ") && f.contains(", p "),
                "{line}"
            );
        }
    }
    assert_eq!(
        out.matches("Sphericity assumed F(2, 10) = ").count(),
        4,
        "{out}"
    );
    assert_eq!(out.matches("d_z = ").count(), 12, "{out}");
    assert_eq!(out.matches("95% CI [").count(), 12, "{out}");
}

#[test]
fn analyze_csv_has_one_row_per_measure() {
    let (export, _) = export();
    let (code, out, err) = run(&["analyze", "-", "--format", "csv"], &export.to_string());
    assert_eq!(code, 0, "{err}");
    let mut r = csv::Reader::from_reader(out.as_bytes());
    let header = r.headers().unwrap().clone();
    let rows: Vec<csv::StringRecord> = r.records().map(Result::unwrap).collect();
    assert_eq!(rows.len(), 4);
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    assert_eq!(&rows[0][col("measure")], "average_trust");
    assert_eq!(&rows[3][col("n")], "6");
    assert_eq!(&rows[0][col("excluded_missing_strategy")], "1");
    for row in &rows {
        assert_eq!(row.len(), header.len());
        let f: f64 = row[col("f")].parse().unwrap();
        assert!(f.is_finite() && f >= 0.0);
        let p: f64 = row[col("p_bonferroni_non_adaptive_vs_adaptive")]
            .parse()
            .unwrap();
        assert!((0.0..=1.0).contains(&p));
        let num = |name: &str| -> f64 { row[col(name)].parse().unwrap() };
        // The epsilons' order (lower bound <= GG <= HF <= 1), each p the F tail at its df, and
        // each interval around its difference: properties any correct output has.
        assert_eq!(num("lb_epsilon"), 0.5);
        assert!(num("gg_epsilon") >= 0.5 && num("hf_epsilon") >= num("gg_epsilon"));
        assert!(num("hf_epsilon") <= 1.0);
        for c in ["gg", "hf", "lb"] {
            let eps = num(&format!("{c}_epsilon"));
            let p = stats::f_sf(num("f"), 2.0 * eps, 10.0 * eps);
            close(num(&format!("{c}_p")), p, 1e-12, c);
            close(num(&format!("{c}_df_error")), 10.0 * eps, 1e-12, c);
        }
        assert!(num("generalized_eta_squared") <= num("partial_eta_squared"));
        for pair in ["non_learner_vs_non_adaptive", "non_learner_vs_adaptive"] {
            let diff = num(&format!("diff_{pair}"));
            assert!(
                num(&format!("ci_low_{pair}")) < diff && diff < num(&format!("ci_high_{pair}"))
            );
            let (t, d_z) = (num(&format!("t_{pair}")), num(&format!("d_z_{pair}")));
            assert!((d_z - t / 6f64.sqrt()).abs() < 1e-9, "d_z = t / sqrt(n)");
            assert!((num(&format!("se_{pair}")) - diff / t).abs() < 1e-9);
        }
    }
}

fn analyze_fails(export: &str, extra: &[&str], field: &str) {
    let mut args = vec!["analyze", "-"];
    args.extend_from_slice(extra);
    let (code, out, err) = run(&args, export);
    assert_eq!(code, 2, "stdout {out}\nstderr {err}");
    assert!(err.contains(field), "expected {field:?} in {err:?}");
}

#[test]
fn analyze_rejects_bad_input_naming_the_field() {
    let (export, _) = export();
    let mut bad = export.clone();
    bad["sessions"][3]["records"][10]["data"]["site"] = json!("ten");
    analyze_fails(&bad.to_string(), &[], "`sessions[3].records[10].data.site`");
    // A site played twice is not malformed input but a mission the pipeline excludes: it is
    // reported, its participant excluded listwise, and `--strict` refuses it instead.
    let mut bad = export.clone();
    bad["sessions"][2]["records"][5]["data"]["site"] = json!(3);
    let v = analyze_json(&bad, &[]);
    assert_eq!(
        v["excluded_missions"],
        json!([{"session_id": "s02", "mission": 0, "strategy": LATIN[2][0].name(),
                "exclusion": "repeated_site",
                "reason": "site 3 played twice (records seq 4 and 5)"}])
    );
    assert_eq!(v["excluded_missing_strategy"], 2);
    assert_eq!(v["measures"][0]["n"], 5);
    assert_eq!(v["per_participant"][2]["included"], false);
    analyze_fails(
        &bad.to_string(),
        &["--strict"],
        "session s02 mission 0: site 3 played twice (records seq 4 and 5)",
    );
    let mut bad = export.clone();
    bad["sessions"][1]["records"][4]["data"]["trust_rating"] = json!(1.5);
    analyze_fails(
        &bad.to_string(),
        &[],
        "`sessions[1].records[4].data.trust_rating`",
    );
    let mut bad = export.clone();
    bad["sessions"][0]["records"][2]["data"]
        .as_object_mut()
        .unwrap()
        .remove("followed");
    analyze_fails(
        &bad.to_string(),
        &[],
        "`sessions[0].records[2].data.followed`",
    );
    let mut bad = export.clone();
    bad["sessions"][0]["records"][0]["kind"] = json!("bogus");
    analyze_fails(&bad.to_string(), &[], "`sessions[0].records[0].kind`");
    let mut bad = export.clone();
    bad["sessions"][4]
        .as_object_mut()
        .unwrap()
        .remove("completed");
    analyze_fails(&bad.to_string(), &[], "`sessions[4].completed`");
    analyze_fails("{\"sessions\": [", &[], "invalid JSON");
    // Two studies need --study; an unknown one is refused.
    let mut two = export.clone();
    two["sessions"][0]["study_id"] = json!("pilot");
    analyze_fails(&two.to_string(), &[], "--study");
    analyze_fails(&export.to_string(), &["--study", "nope"], "--study");
    let v = analyze_json(&two, &["--study", "pilot"]);
    assert_eq!(v["participants"], 1);
    assert_eq!(v["measures"][0]["n"], 1);
    assert!(v["measures"][0]["anova"].is_null());
}

#[test]
fn a_restarted_session_counts_its_last_attempt_only() {
    // The same session with an unfinished earlier attempt (a few sites of its first mission,
    // with other ratings) before the page's restart event: the measures must be those of the
    // complete attempt alone, and the report must name the session.
    let (clean, _) = session(1, &Strategy::ALL, false, true, "trust-1");
    let mut records: Vec<Value> = Vec::new();
    for r in clean["records"].as_array().unwrap().iter().take(6) {
        let mut r = r.clone();
        if r["kind"] == "trial" {
            r["data"]["trust_rating"] = json!(0.01);
        }
        records.push(r);
    }
    records.push(json!({"seq": 0, "kind": "event",
                        "data": {"name": trustaware::analysis::RESTART_EVENT}}));
    records.extend(clean["records"].as_array().unwrap().iter().cloned());
    for (i, r) in records.iter_mut().enumerate() {
        r["seq"] = json!(i);
    }
    let mut restarted = clean.clone();
    restarted["records"] = json!(records);
    let a = analyze_json(&json!({"sessions": [clean]}), &[]);
    let b = analyze_json(&json!({"sessions": [restarted]}), &[]);
    assert_eq!(a["per_participant"], b["per_participant"]);
    assert_eq!(b["restarted_sessions"], json!(["s01"]));
    assert_eq!(a["restarted_sessions"], json!([]));
}

#[test]
fn failed_attention_checks_are_reported_per_session_not_excluded() {
    // Two complete participants; s01 answered one of its two attention checks wrongly.
    let check = |passed: bool| {
        json!({"instrument": "custom", "items": [
            {"id": "attn", "value": if passed { 4 } else { 2 }, "min": 1, "max": 5,
             "attention": {"expected": 4, "passed": passed}}]})
    };
    let mut sessions = Vec::new();
    for (p, answers) in [(0, [true, true]), (1, [true, false])] {
        let (mut s, _) = session(p, &Strategy::ALL, false, true, "trust-1");
        let records = s["records"].as_array_mut().unwrap();
        for passed in answers {
            let seq = records.len();
            records.push(json!({"seq": seq, "kind": "questionnaire", "data": check(passed)}));
        }
        sessions.push(s);
    }
    let export = json!({ "sessions": sessions });
    let v = analyze_json(&export, &[]);
    assert_eq!(
        v["failed_attention_checks"],
        json!([{"session_id": "s01", "checks": 2, "failed": 1}])
    );
    assert_eq!(
        v["participants"], 2,
        "a failed check excludes nobody by itself"
    );
    let (code, out, err) = run(&["analyze", "-"], &export.to_string());
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("Failed attention checks (reported, not excluded): s01 (1 of 2)."),
        "{out}"
    );
}

/// A trial of the hand-solved export: `followed` sites cost no health, the others 1 each; 30 s
/// per site; every rating `rating`. Written as an export before 0.2 wrote it (the reading as
/// `threat_level`), which analyze still reads.
fn hand_trial(mission: usize, strategy: Strategy, site: u32, followed: u32, rating: f64) -> Value {
    let lost_before = f64::from(site.saturating_sub(followed));
    let follows = site < followed;
    json!({
        "mission": mission, "strategy": strategy.name(), "site": site,
        "threat_level": 0.5, "threat": true, "recommendation": 1,
        "action": if follows { 1 } else { 0 }, "followed": follows,
        "health_before": 100.0 - lost_before,
        "health_after": 100.0 - lost_before - if follows { 0.0 } else { 1.0 },
        "time_before_s": 30.0 * f64::from(site), "time_after_s": 30.0 * f64::from(site + 1),
        "trust_rating": rating,
        "agent": {"trust_estimate": 0.5,
                  "theta_hat": {"alpha0": 10.0, "beta0": 5.0, "ws": 20.0, "wf": 30.0},
                  "health_weight_estimate": 0.5, "posterior": [1.0],
                  "robot_health_weight": 0.5, "q": [0.0, 0.0]}
    })
}

/// Three participants whose agreements (of 10 sites) per strategy are the hand-solved case's
/// rows (1, 2, 6), (2, 4, 6), (3, 3, 9): the first `a` sites followed, every rating `a / 10`,
/// health 100 losing 1 per site not followed, 300 s of 1500, `w = 0.5`. So agreements are
/// `a`, average and end trust `a / 10`, and performance `0.5 (90 + a) + 0.5 (100 - 20) =
/// 85 + a / 2`: each measure is an affine function of the same rows, and every ANOVA is the one
/// solved by hand in `hand_solved_tiny_case`: F(2, 4) = 21, p = 11.5^-2, partial eta^2 =
/// 42/46, epsilon = 1/2 and W = 0, so sphericity is violated and the reported test is the
/// corrected one, F(1, 2), whose tail is that of t(2) at sqrt(21): 1 - sqrt(21/23). The pair
/// (non-learner, non-adaptive) has differences (-1, -2, 0) times the scale: t(2) = -sqrt(3),
/// p = 1 - sqrt(3/5), Bonferroni 3p; SE = scale / sqrt(3), d_z = -1, and the Bonferroni
/// interval is -scale ± scale t* / sqrt(3) with t* the 1 - .05/6 quantile of t(2), which for
/// 2 df is `a sqrt(2) / sqrt(1 - a^2)` at `a = 2q - 1 = 59/60`: `59 sqrt(2) / sqrt(119)`.
/// The lower bound and Huynh-Feldt epsilons are both 1/2 ((3*2*(1/2) - 2) / (2 (3 - 1 - 1))),
/// generalized eta^2 = 42 / (42 + 6 + 4).
///
/// The questionnaire records of `tests/fixtures/questionnaires/records.json` (reverse-keyed,
/// skipped and attention items; hand-scored in its `about`) make Muir trust `10 a`, reliance
/// intentions `1 + a/2`, workload `10 a + 2.5` (frustration, `10 a + 2.5`, skipped once: the
/// mean of the two answered dimensions is the same), TLX mental `10 a`, effort `10 a + 5`: the same ANOVA
/// again. TLX frustration lacks participant 1's third mission: n = 2, one left out.
/// Pre-study, hand-scored: propensity to trust (4, reverse 2 -> 4, 5) = 13/3, (3, 3 -> 3,
/// skipped) = 3, (skipped, skipped, 5) missing (1 of 3 answered, under half): n = 2, mean
/// 11/3, SD (4/3)/sqrt(2). Extraversion (5, reverse 2 -> 4) = 4.5, (3, 4 -> 2) = 2.5,
/// (skipped, 1 -> 5) = 5 (half answered): mean 4, SD sqrt(1.75); neuroticism 1, 3, skipped:
/// n = 2, mean 2, SD sqrt(2).
/// The hand-solved participants' agreements (of 10 sites) per strategy.
pub(crate) const HAND_AGREEMENTS: [[u32; 3]; 3] = [[1, 2, 6], [2, 4, 6], [3, 3, 9]];

/// The export of [`analyze_statistics_match_a_hand_solved_export`].
pub(crate) fn hand_export() -> Value {
    let fixture: Value =
        serde_json::from_str(include_str!("../fixtures/questionnaires/records.json")).unwrap();
    let sessions: Vec<Value> = HAND_AGREEMENTS
        .iter()
        .enumerate()
        .map(|(p, row)| {
            let mut records = vec![json!({"kind": "session_meta", "data": {
                "condition_order": Strategy::ALL.map(Strategy::name),
                "app_version": "test", "simulated": false}})];
            for (mission, (strategy, a)) in Strategy::ALL.iter().zip(row).enumerate() {
                let rating = f64::from(*a) / 10.0;
                for site in 0..10 {
                    records.push(json!({"kind": "trial",
                        "data": hand_trial(mission, *strategy, site, *a, rating)}));
                }
                records.push(json!({"kind": "mission_summary", "data": {
                    "mission": mission, "strategy": strategy.name(),
                    "reported_health_weight": 0.5, "average_trust": rating, "end_trust": rating,
                    "agreements": a, "sites": 10, "health_left_pct": 90.0 + f64::from(*a),
                    "time_spent_pct": 20.0, "performance": 85.0 + f64::from(*a) / 2.0,
                    "time_limit_s": 1500.0}}));
            }
            records.extend(
                fixture["participants"][p]
                    .as_array()
                    .unwrap()
                    .iter()
                    .cloned(),
            );
            for (seq, r) in records.iter_mut().enumerate() {
                r["seq"] = json!(seq);
            }
            json!({"session_id": format!("h{p}"), "study_id": "hand", "completed": true,
                   "participant": {"platform": "prolific", "id": format!("H{p}")},
                   "records": records})
        })
        .collect();
    json!({ "sessions": sessions })
}

#[test]
fn analyze_statistics_match_a_hand_solved_export() {
    let hand = hand_export();
    let v = analyze_json(&hand, &[]);
    assert_eq!(v["participants"], 3);
    assert_eq!(v["missing_item_rule"], json!({"min_answered": 0.5}));
    // Asking for 90% of the items leaves Muir (3 of 4 answered) and reliance intentions (4 of
    // 5) missing, so their participants are left out; TLX mental, a single item, stays.
    // The text writes the hand-solved test as a paper does: p = 1 - sqrt(21/23) = .0445,
    // eta_p^2 = 42/46 = .913, eta_G^2 = 42/52 = .808.
    let (code, text, err) = run(&["analyze", "-"], &hand.to_string());
    assert_eq!(code, 0, "{err}");
    let muir = text.split("\nMuir trust (n = 3)\n").nth(1).expect(&text);
    assert!(
        muir.starts_with("  Mauchly's W = 0.000")
            && muir.contains(
                "  F(1, 2) = 21.00, p = .044, ηp² = .913, ηG² = .808 (Greenhouse-Geisser corrected).\n"
            ),
        "{muir}"
    );
    assert!(text.contains("\npropensity_to_trust "), "{text}");
    let strict = analyze_json(&hand, &["--min-answered", "0.9"]);
    for (i, n) in [(4, 0), (5, 0), (7, 3)] {
        assert_eq!(
            strict["measures"][i]["n"], n,
            "{}",
            strict["measures"][i]["measure"]
        );
    }
    // (measure, scale, offset): the measure is offset + scale * agreements.
    let affine = [
        ("average_trust", 0.1, 0.0),
        ("end_trust", 0.1, 0.0),
        ("agreements", 1.0, 0.0),
        ("performance", 0.5, 85.0),
        ("muir_trust", 10.0, 0.0),
        ("reliance_intentions", 0.5, 1.0),
        ("workload", 10.0, 2.5),
        ("tlx_mental", 10.0, 0.0),
        ("tlx_effort", 10.0, 5.0),
    ];
    let names: Vec<&str> = v["measures"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["measure"].as_str().unwrap())
        .collect();
    assert_eq!(
        names,
        [
            "average_trust",
            "end_trust",
            "agreements",
            "performance",
            "muir_trust",
            "reliance_intentions",
            "workload",
            "tlx_mental",
            "tlx_effort",
            "tlx_frustration"
        ]
    );
    let frustration = &v["measures"][9];
    assert_eq!(
        (&frustration["n"], &frustration["excluded_missing_value"]),
        (&json!(2), &json!(1))
    );
    assert_eq!(
        v["per_participant"][1]["questionnaires"]["tlx_frustration"],
        json!([22.5, 42.5, null])
    );
    assert_eq!(
        v["per_participant"][2]["questionnaires"]["muir_trust"],
        json!([30.0, 30.0, 90.0])
    );
    let pre: Vec<(String, u64, f64, f64)> = v["pre_study"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| {
            (
                s["measure"].as_str().unwrap().to_string(),
                s["n"].as_u64().unwrap(),
                s["mean"].as_f64().unwrap(),
                s["sd"].as_f64().unwrap(),
            )
        })
        .collect();
    let want = [
        ("personality_extraversion", 3, 4.0, 1.75f64.sqrt()),
        ("personality_neuroticism", 2, 2.0, 2f64.sqrt()),
        (
            "propensity_to_trust",
            2,
            11.0 / 3.0,
            4.0 / 3.0 / 2f64.sqrt(),
        ),
    ];
    assert_eq!(pre.len(), want.len(), "{pre:?}");
    for ((name, n, mean, sd), (wn, wk, wm, ws)) in pre.iter().zip(want) {
        assert_eq!((name.as_str(), *n), (wn, wk));
        close(*mean, wm, 1e-12, wn);
        close(*sd, ws, 1e-12, wn);
    }
    let t_star = 59.0 * 2f64.sqrt() / 119f64.sqrt();
    let means = [2.0, 3.0, 7.0];
    let sds = [1.0, 1.0, 3f64.sqrt()];
    for (i, (name, scale, offset)) in affine.iter().enumerate() {
        let m = &v["measures"][i];
        assert_eq!(m["measure"], *name);
        assert_eq!(m["n"], 3, "{name}");
        let got = |x: &Value| x.as_f64().unwrap();
        for k in 0..3 {
            let d = &m["descriptives"][k];
            close(got(&d["mean"]), offset + scale * means[k], 1e-12, name);
            close(got(&d["sd"]), scale * sds[k], 1e-12, name);
        }
        let a = &m["anova"];
        close(got(&a["f"]), 21.0, 1e-9, name);
        close(got(&a["p"]), 11.5f64.powi(-2), 1e-8, name);
        close(got(&a["partial_eta_squared"]), 42.0 / 46.0, 1e-9, name);
        close(got(&a["greenhouse_geisser"]["epsilon"]), 0.5, 1e-9, name);
        close(got(&a["huynh_feldt"]["epsilon"]), 0.5, 1e-9, name);
        close(got(&a["lower_bound"]["epsilon"]), 0.5, 1e-12, name);
        close(got(&a["lower_bound"]["df_error"]), 2.0, 1e-12, name);
        close(got(&a["generalized_eta_squared"]), 42.0 / 52.0, 1e-9, name);
        assert_eq!(a["sphericity_violated"], true, "{name}");
        let rep = &m["reported"];
        assert_eq!(rep["correction"], "greenhouse-geisser", "{name}");
        close(got(&rep["df_condition"]), 1.0, 1e-9, name);
        close(got(&rep["df_error"]), 2.0, 1e-9, name);
        close(got(&rep["p"]), 1.0 - (21.0f64 / 23.0).sqrt(), 1e-8, name);
        let pair = &m["pairwise"][0];
        assert_eq!(
            (&pair["a"], &pair["b"]),
            (&json!("non-learner"), &json!("non-adaptive"))
        );
        close(got(&pair["mean_difference"]), -scale, 1e-9, name);
        close(got(&pair["t"]), -(3f64.sqrt()), 1e-9, name);
        let p = 1.0 - 0.6f64.sqrt();
        close(got(&pair["p"]), p, 1e-8, name);
        close(got(&pair["p_bonferroni"]), 3.0 * p, 1e-8, name);
        close(got(&pair["se"]), scale / 3f64.sqrt(), 1e-9, name);
        close(got(&pair["d_z"]), -1.0, 1e-9, name);
        let half = scale * t_star / 3f64.sqrt();
        close(got(&pair["ci_low"]), -scale - half, 1e-8, name);
        close(got(&pair["ci_high"]), -scale + half, 1e-8, name);
    }
}

/// Bad questionnaires, an empty file and JSON that is not an export exit 2 naming the record
/// (or saying what the input is not).
#[test]
fn analyze_rejects_bad_questionnaires_and_non_exports() {
    let (export, _) = export();
    let with_items = |items: Value| {
        let mut bad = export.clone();
        let records = bad["sessions"][1]["records"].as_array_mut().unwrap();
        let seq = records.len();
        records.push(json!({"seq": seq, "kind": "questionnaire",
            "data": {"instrument": "custom", "mission": 0, "items": items}}));
        (
            bad.to_string(),
            format!("`sessions[1].records[{seq}].data.items[1]"),
        )
    };
    let (bad, at) = with_items(json!([
        {"id": "a", "value": 3, "min": 1, "max": 5},
        {"id": "b", "value": 9, "min": 1, "max": 7}
    ]));
    analyze_fails(
        &bad,
        &[],
        &format!("{at}.value`: must be a number in [1, 7], got 9"),
    );
    let (bad, at) = with_items(json!([
        {"id": "a", "value": 3, "min": 1, "max": 5},
        {"id": "b", "value": 2, "reverse": true}
    ]));
    analyze_fails(
        &bad,
        &[],
        &format!("{at}.reverse`: a reverse-keyed item needs min and max"),
    );
    analyze_fails("", &[], "the input is empty, not a collector export");
    analyze_fails("  \n", &[], "the input is empty");
    analyze_fails(
        r#"{"mission": {"num_sites": 40}}"#,
        &[],
        "invalid `sessions`: is missing: the input is JSON but not a collector export",
    );
    analyze_fails("[1, 2]", &[], "not a collector export");
    analyze_fails(
        &export.to_string(),
        &["--min-answered", "0"],
        "invalid --min-answered",
    );
    analyze_fails(
        &export.to_string(),
        &["--min-answered", "1.5"],
        "invalid --min-answered",
    );
}
