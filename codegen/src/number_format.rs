//! Numbers as people read them in text output (`check`, `show`, `report`,
//! `eval`'s messages): at most [`SIGNIFICANT_DIGITS`] significant digits, so
//! that `83.33333333333333` prints as `83.33333333` and
//! `0.010000000000000002` as `0.01`. JSON output keeps full precision.
#![warn(missing_docs)]

/// Significant digits kept by [`human`].
pub const SIGNIFICANT_DIGITS: usize = 10;

/// `x` rounded to [`SIGNIFICANT_DIGITS`] significant digits, in its shortest
/// form: plain decimals for magnitudes in `[1e-5, 1e15)` (`500`, `0.05625`),
/// else exponent form (`1.5e-7`, `6.02214076e23`). `-0` prints as `0`;
/// NaN and infinities as Rust prints them.
pub fn human(x: f64) -> String {
    if !x.is_finite() {
        return format!("{x}");
    }
    if x == 0.0 {
        return "0".to_string();
    }
    // `{:.9e}` rounds to 10 significant digits; reading it back and printing
    // the shortest round-trip text drops the trailing zeros.
    let text = format!("{:.*e}", SIGNIFICANT_DIGITS - 1, x);
    match text.parse::<f64>() {
        Ok(rounded) if (1e-5..1e15).contains(&rounded.abs()) => format!("{rounded}"),
        Ok(rounded) if rounded.is_finite() => format!("{rounded:e}"),
        // Rounded up past f64::MAX: keep the digits, drop the trailing zeros.
        _ => match text.split_once('e') {
            Some((mantissa, exponent)) => {
                let mantissa = mantissa.trim_end_matches('0').trim_end_matches('.');
                format!("{mantissa}e{exponent}")
            }
            None => text,
        },
    }
}

/// `[a, b, c]` with every entry through [`human`].
pub fn human_list(xs: &[f64]) -> String {
    let parts: Vec<String> = xs.iter().map(|&x| human(x)).collect();
    format!("[{}]", parts.join(", "))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn float_noise_is_rounded_away() {
        assert_eq!(human(500.0 / 6.0), "83.33333333");
        assert_eq!(human(0.1 * 0.1), "0.01");
        assert_eq!(human(0.1 + 0.2), "0.3");
        assert_eq!(human(1.0 / 3.0), "0.3333333333");
        assert_eq!(human(-2.0 / 3.0), "-0.6666666667");
        assert_eq!(human(123_456_789_012.0), "123456789000");
    }

    #[test]
    fn short_numbers_print_as_written() {
        assert_eq!(human(500.0), "500");
        assert_eq!(human(0.05625), "0.05625");
        assert_eq!(human(-9.81), "-9.81");
        assert_eq!(human(0.0), "0");
        assert_eq!(human(-0.0), "0");
        assert_eq!(human(3.986004418e14), "398600441800000");
    }

    #[test]
    fn tiny_and_huge_numbers_use_exponents() {
        assert_eq!(human(1.5e-7), "1.5e-7");
        assert_eq!(human(6.02214076e23), "6.02214076e23");
        assert_eq!(human(-1.0 / 3.0 * 1e-9), "-3.333333333e-10");
        assert_eq!(human(f64::MAX), "1.797693135e308");
        assert_eq!(human(f64::MIN_POSITIVE), "2.225073859e-308");
    }

    #[test]
    fn non_finite_values_are_named() {
        assert_eq!(human(f64::NAN), "NaN");
        assert_eq!(human(f64::INFINITY), "inf");
        assert_eq!(human(f64::NEG_INFINITY), "-inf");
    }

    #[test]
    fn the_text_reads_back_within_the_rounding() {
        let mut x = 1.234567890123e-12;
        while x < 1e18 {
            for v in [x, -x, x * 7.0 / 3.0] {
                let text = human(v);
                let back: f64 = text.parse().unwrap();
                assert!((back - v).abs() <= 5e-10 * v.abs(), "{v} -> {text}");
                let digits: String = text.split('e').next().unwrap().chars().filter(char::is_ascii_digit).collect();
                let significant = digits.trim_start_matches('0').trim_end_matches('0').len();
                assert!(significant <= SIGNIFICANT_DIGITS, "{v} -> {text}");
            }
            x *= 9.7;
        }
    }

    #[test]
    fn lists_format_every_entry() {
        assert_eq!(human_list(&[0.1 * 3.0, -0.0, 1e-20]), "[0.3, 0, 1e-20]");
        assert_eq!(human_list(&[]), "[]");
    }
}
