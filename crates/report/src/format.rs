//! Numbers as the reports print them.

/// Four significant digits, scientific outside `[1e-3, 1e5)`: `0.02228`, `5.561e-10`, `589.8`.
pub fn num(v: f64) -> String {
    sig(v, 4)
}

/// `digits` significant digits.
pub fn sig(v: f64, digits: usize) -> String {
    if v.is_nan() {
        return "n/a".into();
    }
    if v.is_infinite() {
        return if v > 0.0 { "inf".into() } else { "-inf".into() };
    }
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    if !(1e-3..1e5).contains(&a) {
        return format!("{:.*e}", digits - 1, v);
    }
    let decimals = (digits as i32 - 1 - a.log10().floor() as i32).max(0) as usize;
    format!("{v:.decimals$}")
}

/// A ratio `a / b`, `inf` if `b` is zero and `a` is not.
pub fn ratio(a: f64, b: f64) -> f64 {
    if b == 0.0 {
        if a == 0.0 {
            f64::NAN
        } else {
            f64::INFINITY
        }
    } else {
        a / b
    }
}

/// `x` with its unit, or "n/a".
pub fn with_unit(v: f64, unit: &str) -> String {
    if v.is_nan() {
        "n/a".into()
    } else {
        format!("{} {unit}", num(v))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn four_significant_digits() {
        assert_eq!(num(0.022276), "0.02228");
        assert_eq!(num(589.7548), "589.8");
        assert_eq!(num(5.560956e-10), "5.561e-10");
        assert_eq!(num(37.590578), "37.59");
        assert_eq!(num(0.0), "0");
        assert_eq!(num(f64::NAN), "n/a");
        assert_eq!(ratio(1.0, 0.0), f64::INFINITY);
    }
}
