//! Base excitation `f_d(t)` (eq. 1): constant, sinusoidal, a sum of sines, a seeded random
//! excitation with a given spectrum (a sea state for a ship deck, band-limited white
//! noise), or a user function.

use super::noise::Gaussian;
use crate::error::{ParameterError, check};
use nalgebra::SVector;
use std::f64::consts::TAU;
use std::fmt;
use std::sync::Arc;

/// One sinusoid `a sin(ω t + φ)` on the base DOF.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sine<const P: usize> {
    /// Amplitude on each base DOF (N or N m).
    pub amplitude: SVector<f64, P>,
    /// Angular frequency ω (rad/s).
    pub omega: f64,
    /// Phase φ (rad).
    pub phase: f64,
}

/// A one-sided spectral density `S(ω)` (unit² · s/rad) of the quantity that drives the base.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Spectrum {
    /// Pierson–Moskowitz wave-elevation spectrum of a fully developed sea,
    /// `S(ω) = (5/16) H_s² ω_p⁴ ω⁻⁵ exp(−(5/4)(ω_p/ω)⁴)`, `ω_p = 2π/T_p` (m² s/rad).
    PiersonMoskowitz {
        /// Significant wave height `H_s` (m).
        hs: f64,
        /// Peak period `T_p` (s).
        tp: f64,
    },
    /// JONSWAP wave-elevation spectrum of a fetch-limited sea: Pierson–Moskowitz times the
    /// peak enhancement `γ^exp(−(ω−ω_p)²/(2σ²ω_p²))` (σ = 0.07 below the peak, 0.09
    /// above), normalized by `1 − 0.287 ln γ` (the DNV form), so that `m₀ ≈ H_s²/16`.
    Jonswap {
        /// Significant wave height `H_s` (m).
        hs: f64,
        /// Peak period `T_p` (s).
        tp: f64,
        /// Peak enhancement factor γ (1 gives Pierson–Moskowitz; 3.3 is typical).
        gamma: f64,
    },
    /// White noise of density `level` between `omega_min` and `omega_max` (rad/s).
    BandLimitedWhite {
        /// One-sided density (unit² s/rad).
        level: f64,
        /// Lower band edge (rad/s, ≥ 0).
        omega_min: f64,
        /// Upper band edge (rad/s).
        omega_max: f64,
    },
}

impl Spectrum {
    /// Check every parameter (typed error naming it).
    pub(crate) fn validate(&self) -> Result<(), ParameterError> {
        match *self {
            Self::PiersonMoskowitz { hs, tp } => {
                check::positive("Spectrum::PiersonMoskowitz hs (m)", hs)?;
                check::positive("Spectrum::PiersonMoskowitz tp (s)", tp)?;
            }
            Self::Jonswap { hs, tp, gamma } => {
                check::positive("Spectrum::Jonswap hs (m)", hs)?;
                check::positive("Spectrum::Jonswap tp (s)", tp)?;
                if !(gamma.is_finite() && (1.0..=10.0).contains(&gamma)) {
                    return Err(ParameterError {
                        name: "Spectrum::Jonswap gamma",
                        value: gamma,
                        expected: "between 1 and 10",
                    });
                }
            }
            Self::BandLimitedWhite {
                level,
                omega_min,
                omega_max,
            } => {
                check::non_negative("Spectrum::BandLimitedWhite level", level)?;
                check::non_negative("Spectrum::BandLimitedWhite omega_min (rad/s)", omega_min)?;
                check::positive("Spectrum::BandLimitedWhite omega_max (rad/s)", omega_max)?;
                if omega_max <= omega_min {
                    return Err(ParameterError {
                        name: "Spectrum::BandLimitedWhite omega_max (rad/s)",
                        value: omega_max,
                        expected: "above omega_min",
                    });
                }
            }
        }
        Ok(())
    }

    /// The density `S(ω)` at `omega` (rad/s).
    pub fn density(&self, omega: f64) -> f64 {
        match *self {
            Self::PiersonMoskowitz { hs, tp } => pierson_moskowitz(hs, TAU / tp, omega),
            Self::Jonswap { hs, tp, gamma } => {
                let wp = TAU / tp;
                let sigma = if omega <= wp { 0.07 } else { 0.09 };
                let r = (omega - wp) / (sigma * wp);
                let peak = gamma.powf((-0.5 * r * r).exp());
                (1.0 - 0.287 * gamma.ln()) * pierson_moskowitz(hs, wp, omega) * peak
            }
            Self::BandLimitedWhite {
                level,
                omega_min,
                omega_max,
            } => {
                if (omega_min..=omega_max).contains(&omega) {
                    level
                } else {
                    0.0
                }
            }
        }
    }

    /// The band the synthesis covers (rad/s): the white band, or `[0.4, 6] ω_p` for a sea,
    /// which holds all but a fraction of a percent of its energy.
    pub fn band(&self) -> (f64, f64) {
        match *self {
            Self::PiersonMoskowitz { tp, .. } | Self::Jonswap { tp, .. } => {
                let wp = TAU / tp;
                (0.4 * wp, 6.0 * wp)
            }
            Self::BandLimitedWhite {
                omega_min,
                omega_max,
                ..
            } => (omega_min, omega_max),
        }
    }
}

/// The random-phase synthesis of a validated `spectrum` by `components` sinusoids:
/// `(ω, amplitude, phase)`, one per equal frequency bin of [`Spectrum::band`] at a uniformly
/// random frequency within it, amplitude `√(2 S(ω) Δω)`, uniformly random phase.
pub(crate) fn random_phase(
    spectrum: &Spectrum,
    components: usize,
    seed: u64,
) -> impl Iterator<Item = (f64, f64, f64)> {
    let spectrum = *spectrum;
    let (lo, hi) = spectrum.band();
    let dw = (hi - lo) / components as f64;
    let mut rng = Gaussian::new(seed);
    (0..components).map(move |i| {
        let omega = lo + (i as f64 + rng.uniform()) * dw;
        let a = (2.0 * spectrum.density(omega) * dw).sqrt();
        (omega, a, TAU * rng.uniform())
    })
}

fn pierson_moskowitz(hs: f64, wp: f64, omega: f64) -> f64 {
    if omega <= 0.0 {
        return 0.0;
    }
    let r4 = (wp / omega).powi(4);
    (5.0 / 16.0) * hs * hs * r4 / omega * (-1.25 * r4).exp()
}

/// A user's excitation function.
pub type ExcitationFn<const P: usize> = Arc<dyn Fn(f64) -> SVector<f64, P> + Send + Sync>;

/// The base excitation force `f_d(t)` on every base DOF (N for translations, N m for
/// rotations).
#[derive(Clone, Default)]
pub enum Excitation<const P: usize> {
    /// `f_d = 0`.
    #[default]
    None,
    /// A constant force.
    Constant(SVector<f64, P>),
    /// A sum of sinusoids (one for a sinusoidal excitation).
    Sines(Vec<Sine<P>>),
    /// A user function of time (it must return finite values: a non-finite force makes
    /// the run diverge, and the loop reports the time).
    Custom(ExcitationFn<P>),
}

/// Equal when of the same kind with equal data; custom functions are equal when they are
/// the same function object.
impl<const P: usize> PartialEq for Excitation<P> {
    fn eq(&self, other: &Self) -> bool {
        match (self, other) {
            (Self::None, Self::None) => true,
            (Self::Constant(a), Self::Constant(b)) => a == b,
            (Self::Sines(a), Self::Sines(b)) => a == b,
            (Self::Custom(a), Self::Custom(b)) => Arc::ptr_eq(a, b),
            _ => false,
        }
    }
}

impl<const P: usize> fmt::Debug for Excitation<P> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::None => write!(f, "None"),
            Self::Constant(c) => f.debug_tuple("Constant").field(c).finish(),
            Self::Sines(s) => f.debug_tuple("Sines").field(s).finish(),
            Self::Custom(_) => write!(f, "Custom(..)"),
        }
    }
}

/// The most sinusoids an excitation may hold: each costs a `sin` at every RK4 stage.
pub const MAX_COMPONENTS: usize = 4096;

impl<const P: usize> Excitation<P> {
    /// One sinusoid of amplitude `amplitude` (per DOF), frequency `frequency` (Hz) and
    /// phase `phase` (rad).
    pub fn sinusoid(
        amplitude: SVector<f64, P>,
        frequency: f64,
        phase: f64,
    ) -> Result<Self, ParameterError> {
        // Checked in the unit it was given in.
        check::non_negative("Excitation::sinusoid frequency (Hz)", frequency)?;
        let s = Self::Sines(vec![Sine {
            amplitude,
            omega: TAU * frequency,
            phase,
        }]);
        s.validate()?;
        Ok(s)
    }

    /// A seeded random excitation with spectrum `spectrum`: `components` sinusoids over
    /// the spectrum's band, one per equal frequency bin at a random frequency within it,
    /// with amplitude `√(2 S(ω) Δω)` and a uniformly random phase (the random-phase
    /// synthesis of a stationary Gaussian process, whose variance is `∫ S dω`). `gain`
    /// maps the spectrum's quantity to the force on each base DOF (for a sea spectrum, the
    /// force per metre of wave elevation; for white noise of a force, ones).
    pub fn random(
        spectrum: &Spectrum,
        gain: SVector<f64, P>,
        components: usize,
        seed: u64,
    ) -> Result<Self, ParameterError> {
        spectrum.validate()?;
        check::all_finite("Excitation::random gain", gain.iter())?;
        if components == 0 || components > MAX_COMPONENTS {
            return Err(ParameterError {
                name: "Excitation::random components",
                value: components as f64,
                expected: "between 1 and 4096",
            });
        }
        let sines = random_phase(spectrum, components, seed)
            .map(|(omega, a, phase)| Sine {
                amplitude: gain * a,
                omega,
                phase,
            })
            .collect();
        Ok(Self::Sines(sines))
    }

    /// The highest frequency it contains (Hz), where it is known (a sum of sines).
    pub(crate) fn highest_frequency(&self) -> Option<f64> {
        match self {
            Self::Sines(sines) => sines.iter().map(|s| s.omega / TAU).reduce(f64::max),
            _ => None,
        }
    }

    /// Check every parameter: finite forces, amplitudes and phases, non-negative
    /// frequencies, at most [`MAX_COMPONENTS`] sinusoids.
    pub(crate) fn validate(&self) -> Result<(), ParameterError> {
        match self {
            Self::None | Self::Custom(_) => Ok(()),
            Self::Constant(c) => check::all_finite("Excitation::Constant", c.iter()),
            Self::Sines(sines) => {
                if sines.len() > MAX_COMPONENTS {
                    return Err(ParameterError {
                        name: "Excitation::Sines length",
                        value: sines.len() as f64,
                        expected: "at most 4096",
                    });
                }
                for s in sines {
                    check::all_finite("Excitation sine amplitude", s.amplitude.iter())?;
                    check::non_negative("Excitation sine omega (rad/s)", s.omega)?;
                    check::finite("Excitation sine phase (rad)", s.phase)?;
                }
                Ok(())
            }
        }
    }

    /// The same force on the first `P` DOF of a base with `Q ≥ P` DOF (zero on the rest):
    /// the excitation of a truth plant with more base DOF than the model it was written for.
    pub fn embed<const Q: usize>(&self) -> Excitation<Q> {
        let lift = |v: &SVector<f64, P>| {
            SVector::<f64, Q>::from_fn(|i, _| v.get(i).copied().unwrap_or(0.0))
        };
        match self {
            Self::None => Excitation::None,
            Self::Constant(c) => Excitation::Constant(lift(c)),
            Self::Sines(sines) => Excitation::Sines(
                sines
                    .iter()
                    .map(|s| Sine {
                        amplitude: lift(&s.amplitude),
                        omega: s.omega,
                        phase: s.phase,
                    })
                    .collect(),
            ),
            Self::Custom(f) => {
                let f = f.clone();
                Excitation::Custom(Arc::new(move |t| lift(&f(t))))
            }
        }
    }

    /// Whether the force is zero at all times (so the loop can skip it).
    pub fn is_none(&self) -> bool {
        matches!(self, Self::None)
    }

    /// The force at time `t` (s). Allocates nothing.
    #[inline]
    pub fn force(&self, t: f64) -> SVector<f64, P> {
        match self {
            Self::None => SVector::zeros(),
            Self::Constant(c) => *c,
            Self::Sines(sines) => sines.iter().fold(SVector::zeros(), |acc, s| {
                acc + s.amplitude * (s.omega * t + s.phase).sin()
            }),
            Self::Custom(f) => f(t),
        }
    }
}
