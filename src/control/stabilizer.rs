//! The boundary-layer stabilizer (active damping controller) of eq. (28): `u_f = −K ζ`, a
//! PD law on the fast subsystem `η̈ = −K̄^cl η + H̄^a u_f`, with `η = x_b − x̄_b` the base's
//! distance from the slow manifold and `η̇ = ẋ_b` (`ζ₁ = η/ε²`, `ζ₂ = ẋ_b/ε`).

use crate::linalg::care_internal::{care_gain, care_with_authority};
use crate::linalg::{RiccatiError, ldlt, sqrtm_positive};
use crate::perturbation::SlowFast;
use nalgebra::{DMatrix, SMatrix, SVector};

/// How the fast gain `K` is chosen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FastGain<const N: usize, const P: usize> {
    /// No stabilizer: `u_f = 0`.
    Off,
    /// Pure active damping, rescheduled at every step: `v = −2ζ √(K̄^cl) η̇`, realised as
    /// `u_f = H̄^a⁺ v`. Every fast mode keeps its natural frequency `√λᵢ(K̄^cl)` and gets
    /// damping ratio ζ (the modes of `η̈ + 2ζ√K η̇ + K η = 0` decouple in the eigenbasis of
    /// `K`). It feeds back the base rate only, so an error in the slow manifold (for
    /// instance from gravity acting on a rotational base DOF) causes no steady command.
    /// The recommended default.
    Damping {
        /// Closed-loop fast damping ratio ζ.
        zeta: f64,
    },
    /// Pole placement, rescheduled at every step: the virtual base acceleration
    /// `v = (K̄^cl − ω² I) η − 2ζω η̇` is realised as `u_f = H̄^a⁺ v`, so that (where `H̄^a`
    /// has full row rank) every fast mode becomes `η̈ + 2ζω η̇ + ω² η = 0`.
    PolePlacement {
        /// Closed-loop fast natural frequency ω (rad/s).
        omega: f64,
        /// Closed-loop fast damping ratio ζ.
        zeta: f64,
    },
    /// A fixed gain, `u_f = −K_p η − K_d η̇` (for example from [`Stabilizer::lqr`]).
    Fixed {
        /// Gain on `η` (N×P).
        kp: SMatrix<f64, N, P>,
        /// Gain on `η̇` (N×P).
        kd: SMatrix<f64, N, P>,
    },
}

/// The boundary-layer stabilizer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stabilizer<const N: usize, const P: usize> {
    /// The gain law.
    pub gain: FastGain<N, P>,
    /// Relative damping `ρ` of the pseudo-inverse `H⁺ = Hᵀ(HHᵀ + λ²I)⁻¹` used by the
    /// rescheduled gains, with `λ = ρ · SlowFast::authority_scale` (the largest `‖H̄^a‖` the
    /// inertias allow). Where the arm loses authority over the base (`σ_min(H̄^a) → 0`:
    /// `N < P`, or a posture where `M_rb` loses rank, such as the paper's arm pointing
    /// straight up or down) it bounds the command by `|v| / 2λ` instead of letting it blow
    /// up; elsewhere it costs a fraction `≈ (λ/σ)²` of the damping. Default 0.1.
    pub regularization: f64,
    /// Bound on `‖u_f‖∞` (rad/s²); the command is scaled down to meet it.
    pub max_command: f64,
    /// Feed back the base rate relative to the slow manifold's own rate, `η̇ = ẋ_b − dx̄_b/dt`,
    /// instead of the paper's `ζ₂ = ε ξ̇` (which neglects `dξ̄/dt`, exact only as `ε → 0`).
    /// With it the stabilizer stops reacting to the quasi-static deflection that the slow
    /// control itself causes, which otherwise closes a loop through the joints whose gain is
    /// about `2ζ ω_slow / ω_fast`. `dx̄_b/dt` is a forward difference of the slow manifold
    /// along the predicted slow motion (`q̈ = ū`, with `ū` moving at the rate
    /// [`TrackingController::slow_control_with_rate`](super::TrackingController::slow_control_with_rate)
    /// gives), costing one more evaluation of the model's terms per step.
    pub relative_rate: bool,
}

impl<const N: usize, const P: usize> Stabilizer<N, P> {
    /// No stabilizer.
    pub fn off() -> Self {
        Self::with_gain(FastGain::Off)
    }

    /// Active damping with ratio `zeta` at the base's own frequencies.
    pub fn damping(zeta: f64) -> Self {
        Self::with_gain(FastGain::Damping { zeta })
    }

    /// Pole placement at `omega` (rad/s) with damping ratio `zeta`.
    pub fn pole_placement(omega: f64, zeta: f64) -> Self {
        Self::with_gain(FastGain::PolePlacement { omega, zeta })
    }

    /// A gain with the default regularization (1e-3) and no command bound.
    pub fn with_gain(gain: FastGain<N, P>) -> Self {
        Self {
            gain,
            regularization: 0.1,
            max_command: f64::INFINITY,
            relative_rate: false,
        }
    }

    /// An LQR gain on the fast subsystem of `sf` (physical time) with `weights`.
    ///
    /// Stabilizability is judged against what the inertias allow
    /// ([`SlowFast::authority_scale`]), not against `H̄^a` itself: where the arm loses
    /// authority over the base (the paper's arm hanging straight down), `H̄^a` is rounding
    /// noise, and a structural test would accept it and return a gain of order 1e18.
    /// Errors: the CARE's ([`crate::linalg::care`]), [`RiccatiError::NotStabilizable`] there.
    pub fn lqr(sf: &SlowFast<N, P>, weights: &LqrWeights) -> Result<Self, RiccatiError> {
        let (a, b) = sf.fast_system();
        // The authority scale in the units of B R^-½: ‖R^-½‖₂ = 1/√λ_min(R).
        // (Only for valid R; the CARE names what is wrong with any other.)
        let r = &weights.r;
        let r_min = if r.is_square() && r.nrows() > 0 && r.iter().all(|v| v.is_finite()) {
            r.clone().symmetric_eigenvalues().min()
        } else {
            1.0
        };
        let b_scale = sf.authority_scale / r_min.max(f64::MIN_POSITIVE).sqrt();
        let x = care_with_authority(&a, &b, &weights.q, &weights.r, b_scale)?;
        let k = care_gain(&b, &weights.r, &x)?;
        let kp = SMatrix::<f64, N, P>::from_fn(|i, j| k[(i, j)]);
        let kd = SMatrix::<f64, N, P>::from_fn(|i, j| k[(i, P + j)]);
        Ok(Self::with_gain(FastGain::Fixed { kp, kd }))
    }

    /// The fast control `u_f` for the base's offset `eta` from the slow manifold and rate
    /// `eta_dot`. Allocates nothing.
    pub fn command(
        &self,
        sf: &SlowFast<N, P>,
        eta: &SVector<f64, P>,
        eta_dot: &SVector<f64, P>,
    ) -> SVector<f64, N> {
        let u = match self.gain {
            FastGain::Off => return SVector::zeros(),
            FastGain::PolePlacement { omega, zeta } => {
                let v = sf.k_cl * eta - eta * (omega * omega) - eta_dot * (2.0 * zeta * omega);
                self.pseudo_inverse_apply(sf, &v)
            }
            FastGain::Damping { zeta } => {
                let v = -(sqrtm_positive(&sf.k_cl) * eta_dot) * (2.0 * zeta);
                self.pseudo_inverse_apply(sf, &v)
            }
            FastGain::Fixed { kp, kd } => -(kp * eta + kd * eta_dot),
        };
        let peak = u.amax();
        if peak > self.max_command {
            u * (self.max_command / peak)
        } else {
            u
        }
    }

    /// `Hᵀ (H Hᵀ + λ² I)⁻¹ v` with `λ = ρ · authority_scale`.
    fn pseudo_inverse_apply(&self, sf: &SlowFast<N, P>, v: &SVector<f64, P>) -> SVector<f64, N> {
        let h = &sf.h_a;
        let lambda = self.regularization * sf.authority_scale;
        let lambda2 = lambda * lambda;
        let g = h * h.transpose() + SMatrix::<f64, P, P>::identity() * lambda2;
        match ldlt(&g) {
            Some(c) => h.transpose() * c.solve(v),
            // Only when λ = 0 and H loses rank: no authority, no command.
            None => SVector::zeros(),
        }
    }
}

/// LQR weights on the fast subsystem: `∫ [η; η̇]ᵀ Q [η; η̇] + u_fᵀ R u_f dt`.
#[derive(Debug, Clone, PartialEq)]
pub struct LqrWeights {
    /// State weight (2P×2P, symmetric positive semidefinite).
    pub q: DMatrix<f64>,
    /// Input weight (N×N, symmetric positive definite).
    pub r: DMatrix<f64>,
}

impl LqrWeights {
    /// Weights that add damping ratio `zeta` to the base modes without stiffening them.
    ///
    /// With `R = I`, the input reaches the base through the effective weight
    /// `R_v = (H Hᵀ)⁻¹`; weighting only the base rate with `Q₂ = 4ζ² sym(R_v K^cl)` gives, for
    /// `P = 1` exactly (by the symmetric root locus `(s² + k)² − (Q₂/R_v) s² = 0`), closed-loop
    /// poles at the open-loop natural frequency with damping ratio `zeta`; for `P > 1` it is
    /// exact when the modes decouple and close otherwise. For `P > 1`, `sym(R_v K^cl)` can be
    /// indefinite (the CARE accepts a symmetric indefinite `Q` and still verifies a
    /// stabilizing closed loop); the positive semidefinite alternatives tried (`Sᵀ R_v S` with
    /// `S = √K^cl`, or the clamped symmetric part) overdamp coupled modes to real poles.
    /// Falls back to `R_v = 1e6 I` where `H Hᵀ` is singular (then [`Stabilizer::lqr`]
    /// reports the lost authority).
    pub fn damping<const N: usize, const P: usize>(sf: &SlowFast<N, P>, zeta: f64) -> Self {
        let hht = sf.h_a * sf.h_a.transpose();
        let r_v = hht
            .try_inverse()
            .unwrap_or_else(|| SMatrix::<f64, P, P>::identity() * 1e6);
        let w = r_v * sf.k_cl;
        let q2 = (w + w.transpose()) * (2.0 * zeta * zeta);
        let mut q = DMatrix::zeros(2 * P, 2 * P);
        for i in 0..P {
            for j in 0..P {
                q[(P + i, P + j)] = q2[(i, j)];
            }
        }
        Self {
            q,
            r: DMatrix::identity(N, N),
        }
    }
}
