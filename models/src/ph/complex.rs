//! A minimal complex number on `libm`, enough for planar PH curves.

use core::ops::{Add, Mul, Neg, Sub};

/// x + i y.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct C64 {
    /// Real part.
    pub re: f64,
    /// Imaginary part.
    pub im: f64,
}

impl C64 {
    /// re + i im.
    pub const fn new(re: f64, im: f64) -> C64 {
        C64 { re, im }
    }

    /// e^{iθ}.
    pub fn expi(theta: f64) -> C64 {
        let (s, c) = libm::sincos(theta);
        C64::new(c, s)
    }

    /// |z|.
    pub fn abs(self) -> f64 {
        libm::hypot(self.re, self.im)
    }

    /// |z|².
    pub fn norm_sqr(self) -> f64 {
        self.re * self.re + self.im * self.im
    }

    /// arg z in (−π, π].
    pub fn arg(self) -> f64 {
        libm::atan2(self.im, self.re)
    }

    /// The conjugate.
    pub fn conj(self) -> C64 {
        C64::new(self.re, -self.im)
    }

    /// z · k for a real k.
    pub fn scale(self, k: f64) -> C64 {
        C64::new(self.re * k, self.im * k)
    }

    /// The principal square root (branch cut on the negative real axis). The larger component
    /// comes from `√((|z| ± re)/2)` without cancellation and the smaller one from `im / (2t)`:
    /// near the negative real axis `|z| + re` cancels, which would cost most of the digits.
    pub fn sqrt(self) -> C64 {
        if self.re == 0.0 && self.im == 0.0 {
            return C64::default();
        }
        let r = self.abs();
        if self.re >= 0.0 {
            let t = ((r + self.re) * 0.5).sqrt();
            C64::new(t, self.im / (2.0 * t))
        } else {
            let t = ((r - self.re) * 0.5).sqrt();
            C64::new(self.im.abs() / (2.0 * t), if self.im < 0.0 { -t } else { t })
        }
    }
}

impl Add for C64 {
    type Output = C64;
    fn add(self, o: C64) -> C64 {
        C64::new(self.re + o.re, self.im + o.im)
    }
}

impl Sub for C64 {
    type Output = C64;
    fn sub(self, o: C64) -> C64 {
        C64::new(self.re - o.re, self.im - o.im)
    }
}

impl Mul for C64 {
    type Output = C64;
    fn mul(self, o: C64) -> C64 {
        C64::new(self.re * o.re - self.im * o.im, self.re * o.im + self.im * o.re)
    }
}

impl Neg for C64 {
    type Output = C64;
    fn neg(self) -> C64 {
        C64::new(-self.re, -self.im)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sqrt_squares_back_and_takes_the_principal_branch() {
        for z in [
            C64::new(3.0, 4.0),
            C64::new(-2.0, 0.5),
            C64::new(-2.0, -0.5),
            C64::new(0.0, -9.0),
            C64::default(),
        ] {
            let r = z.sqrt();
            let back = r * r;
            assert!((back - z).abs() < 1e-12, "{z:?}");
            assert!(r.re >= 0.0);
        }
    }

    #[test]
    fn sqrt_keeps_its_digits_next_to_the_branch_cut() {
        // z = e^{i(π − 1e-7)}: √z = e^{i(π − 1e-7)/2}. The naive √((|z| + re)/2) loses about
        // half the digits of the real part here.
        let z = C64::expi(core::f64::consts::PI - 1e-7);
        let r = z.sqrt();
        let want = C64::expi((core::f64::consts::PI - 1e-7) / 2.0);
        assert!((r - want).abs() < 1e-15, "{r:?} vs {want:?}");
    }
}
