//! Numbers in messages, in one style for every crate: six significant digits, as C's `%.6g`
//! (`0.198316`, `4.29811`, `100000`), in exponent form below `1e-4` and from `1e6` (`1e15`,
//! `2.5e-7`), trailing zeros dropped. A 300-digit value prints as `1e300`, never in full.

use crate::C64;

/// A real number, `%.6g` style.
pub fn real(x: f64) -> String {
    if x == 0.0 {
        return "0".into();
    }
    if !x.is_finite() {
        return x.to_string();
    }
    let text = format!("{x:.5e}");
    let (mantissa, exponent) = text.split_once('e').unwrap_or((&text, "0"));
    let exponent: i32 = exponent.parse().unwrap_or(0);
    if (-4..6).contains(&exponent) {
        let decimals = (5 - exponent) as usize;
        trim(&format!("{x:.decimals$}")).to_string()
    } else {
        format!("{}e{exponent}", trim(mantissa))
    }
}

/// A complex number, `%.6g` style: `0.5`, `0.5+2i`, `0.5-2i`.
pub fn complex(z: C64) -> String {
    let re = real(z.re);
    if z.im == 0.0 {
        re
    } else if z.im < 0.0 {
        format!("{re}-{}i", real(-z.im))
    } else {
        format!("{re}+{}i", real(z.im))
    }
}

/// `1.50000` -> `1.5`, `2.000` -> `2`.
fn trim(s: &str) -> &str {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.')
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn six_significant_digits() {
        let cases = [
            (0.0, "0"),
            (-0.0, "0"),
            (0.19831564899292953, "0.198316"),
            (4.298113122037146, "4.29811"),
            (1.0, "1"),
            (100000.0, "100000"),
            (999999.7, "1e6"),
            (1e15, "1e15"),
            (1e200, "1e200"),
            (-2.5e-7, "-2.5e-7"),
            (1e-4, "0.0001"),
            (3.9999999999999996, "4"),
            (f64::NAN, "NaN"),
        ];
        for (x, want) in cases {
            assert_eq!(real(x), want, "{x:e}");
        }
        assert_eq!(complex(C64::new(0.5, -2.0)), "0.5-2i");
        assert_eq!(complex(C64::new(1.0, 1e-7)), "1+1e-7i");
    }
}
