//! How the report's numbers are written, shared by every rendering (the CLI's text, the HTML
//! report, [`super::html`]) so a number reads the same in each: p in APA style, degrees of
//! freedom as integers or to three decimals, statistics bounded by 1 without the leading zero,
//! and the significance marks of the HTML table (docs/analysis.md, "The HTML report").

/// APA style: `= .024`, `< .001`; `= n/a` when undefined.
pub fn fmt_p(p: f64) -> String {
    if p.is_nan() {
        "= n/a".into()
    } else if p < 0.001 {
        "< .001".into()
    } else {
        let s = format!("{p:.3}");
        format!("= {}", s.strip_prefix('0').unwrap_or(&s))
    }
}

/// `x` to `decimals` places; `n/a` when undefined.
pub fn fmt_num(x: f64, decimals: usize) -> String {
    if x.is_nan() {
        "n/a".into()
    } else {
        format!("{x:.decimals$}")
    }
}

/// Degrees of freedom: integers as such, corrected ones with three decimals (`F(1.586, 36.473)`).
pub fn fmt_df(df: f64) -> String {
    if (df - df.round()).abs() < 1e-9 {
        format!("{}", df.round())
    } else {
        format!("{df:.3}")
    }
}

/// A statistic bounded by 1 in APA style, without the leading zero (`.415`).
pub fn fmt_unit(x: f64) -> String {
    let s = fmt_num(x, 3);
    match s.strip_prefix("0.") {
        Some(rest) => format!(".{rest}"),
        None => s.replacen("-0.", "-.", 1),
    }
}

/// `F(df1, df2) = F, p < .001` at a correction's degrees of freedom.
pub fn fmt_f(f: f64, df1: f64, df2: f64, p: f64) -> String {
    format!(
        "F({}, {}) = {}, p {}",
        fmt_df(df1),
        fmt_df(df2),
        fmt_num(f, 2),
        fmt_p(p)
    )
}

/// The significance levels marked, strictest first, with their marks.
pub const SIGNIFICANCE: [(f64, &str); 3] = [(0.001, "***"), (0.01, "**"), (0.05, "*")];

/// The mark of `p` (`***` below .001, `**` below .01, `*` below .05), empty otherwise or
/// when `p` is undefined.
pub fn stars(p: f64) -> &'static str {
    SIGNIFICANCE
        .iter()
        .find(|(level, _)| p < *level)
        .map_or("", |(_, mark)| mark)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn marks_follow_the_thresholds_strictly() {
        assert_eq!(stars(0.0009), "***");
        assert_eq!(stars(0.001), "**");
        assert_eq!(stars(0.0099), "**");
        assert_eq!(stars(0.01), "*");
        assert_eq!(stars(0.049), "*");
        assert_eq!(stars(0.05), "");
        assert_eq!(stars(f64::NAN), "");
    }

    #[test]
    fn numbers_read_as_a_paper_writes_them() {
        assert_eq!(fmt_p(0.0243), "= .024");
        assert_eq!(fmt_p(0.0004), "< .001");
        assert_eq!(fmt_df(2.0), "2");
        assert_eq!(fmt_df(1.58642), "1.586");
        assert_eq!(fmt_unit(0.4152), ".415");
        assert_eq!(fmt_unit(-0.25), "-.250");
        assert_eq!(fmt_num(f64::NAN, 2), "n/a");
    }
}
