//! Membership functions: the generalized bell of eq. (27) and the gaussian, triangular and
//! trapezoidal functions of fuzzy toolboxes. Parameters are validated at construction, so
//! evaluation is total: finite inputs give values in `[0, 1]`, never NaN.

use super::FuzzyError;
use super::power::pow_abs;

/// A membership function of one input.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MembershipFn {
    /// Generalized bell `1 / (1 + |(x − c)/a|^(2b))` (eq. 27; MATLAB `gbellmf [a b c]`).
    Bell {
        /// Half-width `a` (non-zero; its sign does not matter).
        a: f64,
        /// Slope `b > 0`.
        b: f64,
        /// Centre `c`.
        c: f64,
    },
    /// Gaussian `exp(−(x − c)² / 2σ²)` (MATLAB `gaussmf [σ c]`).
    Gaussian {
        /// Width `σ` (non-zero).
        sigma: f64,
        /// Centre `c`.
        c: f64,
    },
    /// Triangle with feet `a`, `c` and peak `b`, `a ≤ b ≤ c` (MATLAB `trimf [a b c]`).
    Triangle {
        /// Left foot.
        a: f64,
        /// Peak.
        b: f64,
        /// Right foot.
        c: f64,
    },
    /// Trapezoid with feet `a`, `d` and shoulders `b`, `c`, `a ≤ b ≤ c ≤ d`
    /// (MATLAB `trapmf [a b c d]`).
    Trapezoid {
        /// Left foot.
        a: f64,
        /// Left shoulder.
        b: f64,
        /// Right shoulder.
        c: f64,
        /// Right foot.
        d: f64,
    },
}

fn finite(what: &'static str, v: &[f64]) -> Result<(), FuzzyError> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(FuzzyError::InvalidMembership {
            kind: what,
            reason: "parameters must be finite",
        })
    }
}

impl MembershipFn {
    /// A generalized bell; errors for `a = 0`, `b ≤ 0` or non-finite parameters.
    pub fn bell(a: f64, b: f64, c: f64) -> Result<Self, FuzzyError> {
        finite("gbellmf", &[a, b, c])?;
        let reason = if a == 0.0 {
            "width a must be non-zero"
        } else if b <= 0.0 {
            "slope b must be positive"
        } else {
            return Ok(Self::Bell { a, b, c });
        };
        Err(FuzzyError::InvalidMembership {
            kind: "gbellmf",
            reason,
        })
    }

    /// A gaussian; errors for `σ = 0` or non-finite parameters.
    pub fn gaussian(sigma: f64, c: f64) -> Result<Self, FuzzyError> {
        finite("gaussmf", &[sigma, c])?;
        if sigma == 0.0 {
            return Err(FuzzyError::InvalidMembership {
                kind: "gaussmf",
                reason: "width sigma must be non-zero",
            });
        }
        Ok(Self::Gaussian { sigma, c })
    }

    /// A triangle; errors unless `a ≤ b ≤ c` (finite) with `a < c`.
    pub fn triangle(a: f64, b: f64, c: f64) -> Result<Self, FuzzyError> {
        finite("trimf", &[a, b, c])?;
        if a <= b && b <= c && a < c {
            Ok(Self::Triangle { a, b, c })
        } else {
            Err(FuzzyError::InvalidMembership {
                kind: "trimf",
                reason: "parameters must satisfy a <= b <= c with a < c",
            })
        }
    }

    /// A trapezoid; errors unless `a ≤ b ≤ c ≤ d` (finite) with `a < d`.
    pub fn trapezoid(a: f64, b: f64, c: f64, d: f64) -> Result<Self, FuzzyError> {
        finite("trapmf", &[a, b, c, d])?;
        if a <= b && b <= c && c <= d && a < d {
            Ok(Self::Trapezoid { a, b, c, d })
        } else {
            Err(FuzzyError::InvalidMembership {
                kind: "trapmf",
                reason: "parameters must satisfy a <= b <= c <= d with a < d",
            })
        }
    }

    /// Check a value built directly from the enum.
    pub fn validated(self) -> Result<Self, FuzzyError> {
        match self {
            Self::Bell { a, b, c } => Self::bell(a, b, c),
            Self::Gaussian { sigma, c } => Self::gaussian(sigma, c),
            Self::Triangle { a, b, c } => Self::triangle(a, b, c),
            Self::Trapezoid { a, b, c, d } => Self::trapezoid(a, b, c, d),
        }
    }

    /// The MATLAB name of the function type.
    #[must_use]
    pub fn kind(&self) -> &'static str {
        match self {
            Self::Bell { .. } => "gbellmf",
            Self::Gaussian { .. } => "gaussmf",
            Self::Triangle { .. } => "trimf",
            Self::Trapezoid { .. } => "trapmf",
        }
    }

    /// The parameters in MATLAB order, and how many there are.
    #[must_use]
    pub fn params(&self) -> ([f64; 4], usize) {
        match *self {
            Self::Bell { a, b, c } => ([a, b, c, 0.0], 3),
            Self::Gaussian { sigma, c } => ([sigma, c, 0.0, 0.0], 2),
            Self::Triangle { a, b, c } => ([a, b, c, 0.0], 3),
            Self::Trapezoid { a, b, c, d } => ([a, b, c, d], 4),
        }
    }

    /// How many parameters ANFIS trains: 3 for a bell, 2 for a gaussian, 0 otherwise.
    #[inline]
    #[must_use]
    pub(crate) fn trainable(&self) -> usize {
        match self {
            Self::Bell { .. } => 3,
            Self::Gaussian { .. } => 2,
            _ => 0,
        }
    }

    /// The membership degree of `x`.
    #[inline]
    #[must_use]
    pub fn eval(&self, x: f64) -> f64 {
        match *self {
            Self::Bell { a, b, c } => 1.0 / (1.0 + bell_power((x - c) / a, b)),
            Self::Gaussian { sigma, c } => {
                let t = (x - c) / sigma;
                (-0.5 * t * t).exp()
            }
            Self::Triangle { a, b, c } => {
                if x <= a || x >= c {
                    // A degenerate side (a = b or b = c) keeps its peak value.
                    if (x == b) && (a == b || b == c) {
                        1.0
                    } else {
                        0.0
                    }
                } else if x <= b {
                    (x - a) / (b - a)
                } else {
                    (c - x) / (c - b)
                }
            }
            Self::Trapezoid { a, b, c, d } => {
                if x >= b && x <= c {
                    1.0
                } else if x <= a || x >= d {
                    0.0
                } else if x < b {
                    (x - a) / (b - a)
                } else {
                    (d - x) / (d - c)
                }
            }
        }
    }

    /// `ln μ(x)`, accurate where `μ` underflows (far in the tails), for choosing the
    /// dominant rule when every firing strength is zero. `−∞` outside a finite support.
    #[inline]
    #[must_use]
    pub(crate) fn log_eval(&self, x: f64) -> f64 {
        match *self {
            Self::Bell { a, b, c } => {
                let t = ((x - c) / a).abs();
                let z = bell_power(t, b);
                if z.is_finite() {
                    -z.ln_1p()
                } else {
                    -2.0 * b * t.ln()
                }
            }
            Self::Gaussian { sigma, c } => {
                let t = (x - c) / sigma;
                -0.5 * t * t
            }
            _ => self.eval(x).ln(),
        }
    }

    /// `μ(x)` and its derivatives with respect to the trainable parameters, in the order
    /// of [`params`](Self::params): `(a, b, c)` for a bell, `(σ, c)` for a gaussian. The
    /// piecewise-linear functions are not trained (their count is zero).
    ///
    /// For the bell, with `t = (x − c)/a`, `z = |t|^(2b)` and `μ = 1/(1 + z)`:
    /// `∂μ/∂a = 2b z μ²/a`, `∂μ/∂b = −2 ln|t| z μ²`, `∂μ/∂c = 2b sgn(t) |t|^(2b−1) μ²/a`,
    /// each taken at its limit 0 at `x = c` (where `ln|t| · z` is the naive `∞ · 0`).
    #[inline]
    #[must_use]
    pub fn gradient(&self, x: f64) -> (f64, [f64; 3], usize) {
        match *self {
            Self::Bell { a, b, c } => {
                let t = (x - c) / a;
                let at = t.abs();
                if at == 0.0 {
                    return (1.0, [0.0; 3], 3);
                }
                let z = bell_power(at, b);
                let mu = 1.0 / (1.0 + z);
                if !z.is_finite() {
                    return (0.0, [0.0; 3], 3);
                }
                let mu2z = mu * mu * z;
                let da = 2.0 * b * mu2z / a;
                let db = -2.0 * at.ln() * mu2z;
                let dc = 2.0 * b * mu2z / (t * a);
                (mu, [da, db, dc], 3)
            }
            Self::Gaussian { sigma, c } => {
                let t = (x - c) / sigma;
                let mu = (-0.5 * t * t).exp();
                (mu, [mu * t * t / sigma, mu * t / sigma, 0.0], 2)
            }
            _ => (self.eval(x), [0.0; 3], 0),
        }
    }

    /// `μ(x)` and its derivative `dμ/dx`. For the bell `dμ/dx = −2b z μ²/(x − c)` with
    /// `z = |t|^(2b)`, taken as 0 at `x = c` (its limit for `b > 1/2`; a bell with
    /// `b ≤ 1/2` has a cusp there). The piecewise-linear functions take the slope of the
    /// piece [`eval`](Self::eval) uses at `x`, and 0 where they are constant.
    #[inline]
    #[must_use]
    pub fn slope(&self, x: f64) -> (f64, f64) {
        match *self {
            Self::Bell { .. } => {
                let (mu, [_, _, dc], _) = self.gradient(x);
                (mu, -dc)
            }
            Self::Gaussian { sigma, c } => {
                let t = (x - c) / sigma;
                let mu = (-0.5 * t * t).exp();
                (mu, -mu * t / sigma)
            }
            Self::Triangle { a, b, c } => {
                let mu = self.eval(x);
                let d = if x <= a || x >= c {
                    0.0
                } else if x <= b {
                    1.0 / (b - a)
                } else {
                    -1.0 / (c - b)
                };
                (mu, d)
            }
            Self::Trapezoid { a, b, c, d } => {
                let mu = self.eval(x);
                let dm = if (x >= b && x <= c) || x <= a || x >= d {
                    0.0
                } else if x < b {
                    1.0 / (b - a)
                } else {
                    -1.0 / (d - c)
                };
                (mu, dm)
            }
        }
    }

    /// Add `step[k]` to the `k`-th trainable parameter, keeping the function valid: a
    /// bell's slope stays at least `1e-6`, a width never reaches zero.
    pub(crate) fn nudge(&mut self, step: &[f64]) {
        const MIN: f64 = 1e-6;
        let keep_nonzero = |v: f64, old: f64| {
            if v.abs() < MIN { MIN.copysign(old) } else { v }
        };
        match self {
            Self::Bell { a, b, c } => {
                *a = keep_nonzero(*a + step[0], *a);
                *b = (*b + step[1]).max(MIN);
                *c += step[2];
            }
            Self::Gaussian { sigma, c } => {
                *sigma = keep_nonzero(*sigma + step[0], *sigma);
                *c += step[1];
            }
            _ => {}
        }
    }
}

/// `|t|^(2b)`: the one transcendental of the bell. Integer slopes up to 16 (the common
/// initial `b = 2`, and many hand-designed systems) take exact repeated multiplication;
/// others the table-driven [`pow_abs`] (relative error below `2e-15 + 6e-16 |2b ln t|`).
#[inline]
fn bell_power(t: f64, b: f64) -> f64 {
    if small_integer(b) {
        integer_bell_power(t, b)
    } else {
        pow_abs(t, 2.0 * b)
    }
}

/// `|t|^(2b)` for a slope `b` with [`small_integer`]: exact repeated multiplication.
#[inline]
pub(crate) fn integer_bell_power(t: f64, b: f64) -> f64 {
    (t * t).powi(b as i32)
}

/// `b ∈ {1, …, 16}`, by the 2⁵² rounding trick: plain additions, which pair into packed
/// instructions (a cast to an integer would saturate, and `trunc` needs SSE4.1).
#[inline]
pub(crate) fn small_integer(b: f64) -> bool {
    const TWO_52: f64 = 4503599627370496.0;
    b <= 16.0 && (b + TWO_52) - TWO_52 == b
}
