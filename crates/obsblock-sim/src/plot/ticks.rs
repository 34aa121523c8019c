//! Axis ranges and "nice" tick positions with their labels.

use super::Series;

/// An axis range (in data units, or decades for a log axis) with labelled ticks (in data units).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Ticks {
    pub lo: f64,
    pub hi: f64,
    pub ticks: Vec<(f64, String)>,
}

/// The data ranges of the series: x, and y (positive values only when `log`).
pub(crate) fn ranges(series: &[Series], log: bool) -> ((f64, f64), (f64, f64)) {
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for &(x, y) in series.iter().flat_map(|s| s.points.iter()) {
        if !(x.is_finite() && y.is_finite()) || (log && y <= 0.0) {
            continue;
        }
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    let fix = |lo: f64, hi: f64, default: (f64, f64)| {
        if !lo.is_finite() {
            default
        } else if hi - lo <= 1e-12 * hi.abs().max(lo.abs()) {
            let d = if lo == 0.0 { 1.0 } else { 0.1 * lo.abs() };
            (lo - d, hi + d)
        } else {
            (lo, hi)
        }
    };
    let ys = if log {
        let (lo, hi) = fix(y0, y1, (0.1, 10.0));
        (lo.max(hi * 1e-300).max(f64::MIN_POSITIVE), hi)
    } else {
        fix(y0, y1, (-1.0, 1.0))
    };
    (fix(x0, x1, (0.0, 1.0)), ys)
}

/// A label for a value on an axis whose ticks are `step` apart.
fn label(v: f64, step: f64, big: bool) -> String {
    if v == 0.0 {
        return "0".into();
    }
    if big {
        let digits = ((v.abs().log10().floor() - step.log10().floor()).max(0.0) as usize).min(6);
        let s = format!("{v:.digits$e}");
        return s.replace("e0", "").replace(".0e", "e");
    }
    let decimals = (-step.log10().floor()).max(0.0) as usize;
    format!("{v:.decimals$}")
}

/// Ticks every 1, 2 or 5 times a power of ten, about six over `[lo, hi]` (padded by 3%).
pub(crate) fn linear(lo: f64, hi: f64) -> Ticks {
    let pad = 0.03 * (hi - lo);
    let (lo, hi) = (lo - pad, hi + pad);
    let raw = (hi - lo) / 6.0;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * mag);
    let big = hi.abs().max(lo.abs()) >= 1e5 || step < 1e-3;
    let mut ticks = Vec::new();
    let mut k = (lo / step).ceil();
    while k * step <= hi + 1e-9 * step {
        let v = k * step;
        let v = if v.abs() < 1e-9 * step { 0.0 } else { v };
        ticks.push((v, label(v, step, big)));
        k += 1.0;
    }
    Ticks { lo, hi, ticks }
}

/// Ticks at powers of ten over `[lo, hi]` (positive), at most about eight.
pub(crate) fn log10(lo: f64, hi: f64) -> Ticks {
    let (e0, e1) = (
        lo.log10().floor(),
        hi.log10().ceil().max(lo.log10().floor() + 1.0),
    );
    let every = ((e1 - e0) / 8.0).ceil().max(1.0);
    let mut ticks = Vec::new();
    let mut e = e1;
    while e >= e0 {
        let text = match e as i32 {
            k @ -2..=3 => format!("{}", 10f64.powi(k)),
            k => format!("1e{k}"),
        };
        ticks.push((10f64.powf(e), text));
        e -= every;
    }
    ticks.reverse();
    Ticks {
        lo: e0,
        hi: e1,
        ticks,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_ticks_are_round_and_cover_the_range() {
        let t = linear(0.0, 10.0);
        let labels: Vec<&str> = t.ticks.iter().map(|(_, l)| l.as_str()).collect();
        assert_eq!(labels, ["0", "2", "4", "6", "8", "10"]);
        let t = linear(-0.013, 0.021);
        assert!(t.ticks.iter().all(|(v, _)| *v >= t.lo && *v <= t.hi));
        assert!(t.ticks.len() >= 4 && t.ticks.len() <= 12);
        let t = linear(0.0, 3e6);
        assert!(t.ticks.iter().any(|(_, l)| l == "1e6"), "{:?}", t.ticks);
    }

    #[test]
    fn log_ticks_are_powers_of_ten() {
        let t = log10(3e-17, 2.0);
        assert!(t.ticks.len() <= 10);
        assert_eq!(t.ticks.last().map(|(_, l)| l.as_str()), Some("10"));
        assert!(
            t.ticks
                .iter()
                .any(|(_, l)| l == "1e-15" || l == "1e-16" || l == "1e-17"),
            "{:?}",
            t.ticks
        );
    }
}
