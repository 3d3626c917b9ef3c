//! Double-double arithmetic (about 32 significant digits): a number is an unevaluated sum
//! `hi + lo` of two `f64` with `|lo| <= ulp(hi) / 2`. Error-free transformations: Knuth's
//! two-sum and the fused multiply-add product; the algorithms are the "accurate" ones of
//! Hida, Li and Bailey's QD library (relative error about 4e-32 for `+` and `*`).
#![allow(dead_code)]

use std::ops::{Add, Mul, Neg, Sub};

/// A double-double number.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Dd {
    pub hi: f64,
    pub lo: f64,
}

#[inline]
fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

#[inline]
fn quick_two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    (s, b - (s - a))
}

#[inline]
fn two_prod(a: f64, b: f64) -> (f64, f64) {
    let p = a * b;
    (p, a.mul_add(b, -p))
}

impl Dd {
    pub const ZERO: Dd = Dd { hi: 0.0, lo: 0.0 };
    pub const ONE: Dd = Dd { hi: 1.0, lo: 0.0 };

    pub fn from(x: f64) -> Dd {
        Dd { hi: x, lo: 0.0 }
    }

    /// The nearest `f64`.
    pub fn to_f64(self) -> f64 {
        self.hi + self.lo
    }

    /// `self / d` for an `f64` divisor (one Newton correction of the `f64` quotient).
    pub fn div_f64(self, d: f64) -> Dd {
        let q1 = self.hi / d;
        let r = self - Dd::from(d) * Dd::from(q1);
        let q2 = r.hi / d;
        let r = r - Dd::from(d) * Dd::from(q2);
        let q3 = r.hi / d;
        let (s, e) = quick_two_sum(q1, q2);
        Dd { hi: s, lo: e } + Dd::from(q3)
    }

    pub fn abs(self) -> Dd {
        if self.hi < 0.0 {
            -self
        } else {
            self
        }
    }

    /// `sin` and `cos` by their Taylor series (for `|x| <= 8`, where 60 terms reach 1e-33).
    pub fn sin_cos(x: Dd) -> (Dd, Dd) {
        assert!(x.hi.abs() <= 8.0, "sin_cos: |x| <= 8 only");
        let x2 = x * x;
        let (mut s, mut c) = (Dd::ZERO, Dd::ZERO);
        let (mut ts, mut tc) = (x, Dd::ONE);
        for k in 0..60 {
            s = s + ts;
            c = c + tc;
            let k = k as f64;
            ts = -(ts * x2).div_f64((2.0 * k + 2.0) * (2.0 * k + 3.0));
            tc = -(tc * x2).div_f64((2.0 * k + 1.0) * (2.0 * k + 2.0));
        }
        (s, c)
    }
}

impl Add for Dd {
    type Output = Dd;
    #[inline]
    fn add(self, b: Dd) -> Dd {
        let (s1, s2) = two_sum(self.hi, b.hi);
        let (t1, t2) = two_sum(self.lo, b.lo);
        let (s1, s2) = quick_two_sum(s1, s2 + t1);
        let (hi, lo) = quick_two_sum(s1, s2 + t2);
        Dd { hi, lo }
    }
}

impl Neg for Dd {
    type Output = Dd;
    #[inline]
    fn neg(self) -> Dd {
        Dd {
            hi: -self.hi,
            lo: -self.lo,
        }
    }
}

impl Sub for Dd {
    type Output = Dd;
    #[inline]
    fn sub(self, b: Dd) -> Dd {
        self + (-b)
    }
}

impl Mul for Dd {
    type Output = Dd;
    #[inline]
    fn mul(self, b: Dd) -> Dd {
        let (p1, p2) = two_prod(self.hi, b.hi);
        let p2 = p2 + (self.hi * b.lo + self.lo * b.hi);
        let (hi, lo) = quick_two_sum(p1, p2);
        Dd { hi, lo }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arithmetic_beyond_double_precision() {
        // (1 + 2^-60)^2 = 1 + 2^-59 + 2^-120: the last term is below an f64's reach.
        let a = Dd::ONE + Dd::from(2f64.powi(-60));
        let sq = a * a;
        assert_eq!(sq.hi, 1.0);
        assert_eq!(sq.lo, 2f64.powi(-59));
        // 1/3 * 3 = 1 to 32 digits.
        let third = Dd::ONE.div_f64(3.0);
        let back = third * Dd::from(3.0) - Dd::ONE;
        assert!(back.to_f64().abs() < 1e-31, "{back:?}");
        // sin^2 + cos^2 = 1.
        let (s, c) = Dd::sin_cos(Dd::from(2.5));
        assert!((s * s + c * c - Dd::ONE).to_f64().abs() < 1e-30);
        assert!((s.to_f64() - 2.5f64.sin()).abs() < 1e-15);
    }
}
