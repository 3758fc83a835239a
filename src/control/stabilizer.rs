//! The boundary-layer stabilizer (active damping controller) of eq. (28): `u_f = −K ζ`, a
//! PD law on the fast subsystem `η̈ = −K̄^cl η + H̄^a u_f`, with `η = x_b − x̄_b` the base's
//! distance from the slow manifold and `η̇ = ẋ_b` (`ζ₁ = η/ε²`, `ζ₂ = ẋ_b/ε`).

use crate::error::{ParameterError, check};
use crate::linalg::care_internal::{care_gain, care_with_authority};
use crate::linalg::{
    RiccatiError, eigenvalues, ldlt, sqrtm_positive, symmetric_eigen, symmetric_eigenvalues,
};
use crate::perturbation::SlowFast;
use nalgebra::{Complex, DMatrix, SMatrix, SVector};

/// The default of [`Stabilizer::with_regularization`].
const DEFAULT_REGULARIZATION: f64 = 0.05;

/// The default of [`Stabilizer::with_motion_budget`] (rad).
pub const DEFAULT_MOTION_BUDGET: f64 = 0.05;

/// The default of [`Stabilizer::with_authority_floor`].
pub const DEFAULT_AUTHORITY_FLOOR: f64 = 0.5;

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

/// The boundary-layer stabilizer: a gain law and the settings that make it safe where the
/// arm cannot give the damping asked.
///
/// Its settings are private and checked once, by the constructors and the `with_…`
/// builders, so that every stabilizer a controller holds is valid and the loop checks
/// nothing per sample:
///
/// ```
/// use basedamp::control::Stabilizer;
/// let st = Stabilizer::<2, 1>::damping(0.3)?.with_motion_budget(0.2)?;
/// assert_eq!(st.motion_budget(), 0.2);
/// assert!(Stabilizer::<2, 1>::damping(-0.3).is_err());
/// # Ok::<(), basedamp::error::ParameterError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stabilizer<const N: usize, const P: usize> {
    /// The gain law.
    gain: FastGain<N, P>,
    /// Relative damping `ρ` of the damped pseudo-inverse ([`with_regularization`](Self::with_regularization)).
    regularization: f64,
    /// Bound on `‖u_f‖∞` (rad/s²) ([`with_max_command`](Self::with_max_command)).
    max_command: f64,
    /// The rate relative to the slow manifold ([`with_relative_rate`](Self::with_relative_rate)).
    relative_rate: bool,
    /// Joint-motion budget (rad) ([`with_motion_budget`](Self::with_motion_budget)).
    motion_budget: f64,
    /// Authority below which the command fades ([`with_authority_floor`](Self::with_authority_floor)).
    authority_floor: f64,
}

impl<const N: usize, const P: usize> Stabilizer<N, P> {
    /// No stabilizer.
    pub fn off() -> Self {
        Self::safe(FastGain::Off)
    }

    /// Active damping with ratio `zeta` at the base's own frequencies, in the safe variant
    /// ([`with_gain`](Self::with_gain)). Errors if `zeta` is negative or not finite.
    pub fn damping(zeta: f64) -> Result<Self, ParameterError> {
        Self::with_gain(FastGain::Damping { zeta })
    }

    /// Pole placement at `omega` (rad/s) with damping ratio `zeta`, in the safe variant.
    /// Errors if `omega` is not positive or `zeta` is negative (or either is not finite).
    pub fn pole_placement(omega: f64, zeta: f64) -> Result<Self, ParameterError> {
        Self::with_gain(FastGain::PolePlacement { omega, zeta })
    }

    /// A gain in the safe variant that does no harm when the base moves more than the arm
    /// can counter (issue 23): the rate relative to the slow manifold
    /// ([`with_relative_rate`](Self::with_relative_rate)), the joint-motion budget
    /// [`DEFAULT_MOTION_BUDGET`] ([`with_motion_budget`](Self::with_motion_budget)), the
    /// authority floor [`DEFAULT_AUTHORITY_FLOOR`]
    /// ([`with_authority_floor`](Self::with_authority_floor)), the default regularization
    /// (0.05, see [`with_regularization`](Self::with_regularization)) and no other command
    /// bound. [`paper`](Self::paper) gives the paper's exact law. Errors name the gain's
    /// first invalid parameter: damping ratios finite and `≥ 0` (a negative one
    /// destabilizes), the pole-placement frequency finite and `> 0`, fixed gains finite.
    pub fn with_gain(gain: FastGain<N, P>) -> Result<Self, ParameterError> {
        check_gain(&gain)?;
        Ok(Self::safe(gain))
    }

    /// The paper's law exactly (eq. 28): the paper's rate `ζ₂ = ε ξ̇`, no joint-motion
    /// budget, no authority floor, no command bound, the default regularization. It can
    /// raise the base's motion and diverge under large excitations (issue 23);
    /// [`with_gain`](Self::with_gain) is the safe variant. Errors as `with_gain`'s.
    pub fn paper(gain: FastGain<N, P>) -> Result<Self, ParameterError> {
        check_gain(&gain)?;
        Ok(Self::paper_law(gain))
    }

    /// [`with_gain`](Self::with_gain) for a gain known to be valid.
    fn safe(gain: FastGain<N, P>) -> Self {
        Self {
            relative_rate: true,
            motion_budget: DEFAULT_MOTION_BUDGET,
            authority_floor: DEFAULT_AUTHORITY_FLOOR,
            ..Self::paper_law(gain)
        }
    }

    /// [`paper`](Self::paper) for a gain known to be valid (the crate's own defaults).
    pub(crate) fn paper_law(gain: FastGain<N, P>) -> Self {
        Self {
            gain,
            regularization: DEFAULT_REGULARIZATION,
            max_command: f64::INFINITY,
            relative_rate: false,
            motion_budget: f64::INFINITY,
            authority_floor: 0.0,
        }
    }

    /// The same law with relative damping `rho` of the damped pseudo-inverse
    /// `H⁺ = Hᵀ(HHᵀ + λ²I)⁻¹` used by the rescheduled gains, with a damping factor `λ` that
    /// depends on the posture through `σ = σ_min(H̄^a)` (damped least squares with a
    /// variable damping factor). With `λ_max = ρ · SlowFast::authority_scale` (the largest
    /// `‖H̄^a‖` the inertias allow): `λ = λ_max` for `σ ≤ λ_max`, `λ² = σ (2λ_max − σ)` up to
    /// `σ = 2λ_max`, and `λ = 0` beyond ([`damping_factor`](Self::damping_factor)).
    ///
    /// Why this profile: where the arm loses authority over the base (`σ → 0`: `N < P`, or a
    /// posture where `M_rb` loses rank, such as the paper's arm pointing straight up or
    /// down) the command stays bounded by `|v| / 2λ_max`, the bound of a constant `λ_max`;
    /// it is the smallest damping that keeps that bound (the gain `σ/(σ² + λ²)` equals
    /// `1/2λ_max` on the transition), and wherever `σ ≥ 2λ_max` the requested poles are met
    /// exactly. A constant `λ` would instead cost a fraction `≈ (λ/σ)²` of the damping at
    /// every posture. `0` gives the plain pseudo-inverse. Default 0.05: on the Table 1 plant
    /// (`σ/authority_scale` up to 0.35) exact wherever `σ ≥ 0.1 · authority_scale`, that is
    /// away from about ±16° of the vertical with the arm straight. Errors if `rho` is
    /// negative or not finite (NaN would silently zero the command).
    pub fn with_regularization(self, rho: f64) -> Result<Self, ParameterError> {
        check::non_negative("Stabilizer::regularization", rho)?;
        Ok(Self {
            regularization: rho,
            ..self
        })
    }

    /// The same law with its command `‖u_f‖∞` bounded by `bound` (rad/s²; `+∞` for none,
    /// the default): the command is scaled down to meet it. Errors unless `bound > 0` (a
    /// negative one would flip the command's sign).
    pub fn with_max_command(self, bound: f64) -> Result<Self, ParameterError> {
        check::positive_or_infinite("Stabilizer::max_command", bound)?;
        Ok(Self {
            max_command: bound,
            ..self
        })
    }

    /// The same law feeding back (`true`) the base rate relative to the slow manifold's own
    /// rate, `η̇ = ẋ_b − dx̄_b/dt`, or (`false`) the paper's `ζ₂ = ε ξ̇` (which neglects
    /// `dξ̄/dt`, exact only as `ε → 0`). With it the stabilizer stops reacting to the
    /// quasi-static deflection that the slow control itself causes, which otherwise closes a
    /// loop through the joints whose gain is about `2ζ ω_slow / ω_fast`. `dx̄_b/dt` is a
    /// forward difference of the slow manifold along the predicted slow motion (`q̈ = ū`,
    /// with `ū` moving at the rate
    /// [`TrackingController::slow_control_with_rate`](super::TrackingController::slow_control_with_rate)
    /// gives), costing one more evaluation of the model's terms per step.
    #[must_use]
    pub fn with_relative_rate(self, relative: bool) -> Self {
        Self {
            relative_rate: relative,
            ..self
        }
    }

    /// The same law with joint-motion budget `budget` (rad; `+∞` for none, the paper's
    /// law): the command is scaled down (every joint by the same factor, so that its
    /// direction is kept) to at most `ω₁² · budget`, `ω₁` the base's lowest fast frequency
    /// (`ω₁²` bounded below by `1/‖K̄^cl⁻¹‖`): the joint motion of amplitude `|u_f|/ω²` the
    /// damping may cause at the base's frequencies. Errors unless `budget > 0`.
    ///
    /// Why: a damping law asks for joint motion in proportion to the base's motion, which an
    /// excitation can make as large as it likes; past a few hundredths of a radian the arm's
    /// own nonlinear dynamics and the slow tracking law are driven by the damping command
    /// rather than the other way round, and large sea states then diverge or raise the base
    /// motion (issue 23). With the budget the damping degrades gracefully to what the budget
    /// allows (reported as the command's share in [`DampingReport`](super::DampingReport)).
    /// The law is linear, and exact, below it.
    pub fn with_motion_budget(self, budget: f64) -> Result<Self, ParameterError> {
        check::positive_or_infinite("Stabilizer::motion_budget (rad)", budget)?;
        Ok(Self {
            motion_budget: budget,
            ..self
        })
    }

    /// The same law with authority-aware gain scheduling: where the regularized
    /// pseudo-inverse keeps less than the share `floor` of the law on the arm's weakest
    /// direction (`σ²/(σ² + λ²)`), the command fades linearly, to zero at half of it. `0`
    /// for none (the paper's law). Errors unless `floor` is between 0 and 1.
    ///
    /// Why: there the arm cannot give the damping asked, and the bounded command mostly
    /// moves the joints; for `P > 1` the regularized realization `G v` (`G = HHᵀ(HHᵀ+λ²I)⁻¹`)
    /// of the virtual damping `v = −2ζ√K̄^cl η̇` is moreover not passive (`M̄_bb G √K̄^cl` need
    /// not be positive definite), and on a 200 kg platform under a 6 kg arm it raised the
    /// roll it could not damp (issue 23). Such a request is reported
    /// ([`DampingWarning::Unachievable`](super::DampingWarning)), not clamped silently.
    pub fn with_authority_floor(self, floor: f64) -> Result<Self, ParameterError> {
        if !(0.0..=1.0).contains(&floor) {
            return Err(ParameterError {
                name: "Stabilizer::authority_floor",
                value: floor,
                expected: "between 0 and 1",
            });
        }
        Ok(Self {
            authority_floor: floor,
            ..self
        })
    }

    /// The gain law.
    pub fn gain(&self) -> FastGain<N, P> {
        self.gain
    }

    /// The relative damping `ρ` of the pseudo-inverse
    /// ([`with_regularization`](Self::with_regularization)).
    pub fn regularization(&self) -> f64 {
        self.regularization
    }

    /// The joint-motion budget (rad; [`with_motion_budget`](Self::with_motion_budget)).
    pub fn motion_budget(&self) -> f64 {
        self.motion_budget
    }

    /// Whether the rate fed back is relative to the slow manifold's
    /// ([`with_relative_rate`](Self::with_relative_rate)); never for no gain.
    pub(crate) fn relative_rate(&self) -> bool {
        self.relative_rate && !matches!(self.gain, FastGain::Off)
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
            symmetric_eigen(r).0.min()
        } else {
            1.0
        };
        let b_scale = sf.authority_scale / r_min.max(f64::MIN_POSITIVE).sqrt();
        let x = care_with_authority(&a, &b, &weights.q, &weights.r, b_scale)?;
        let k = care_gain(&b, &weights.r, &x)?;
        if let Some(v) = k.iter().find(|v| !v.is_finite()) {
            return Err(RiccatiError::VerificationFailed {
                what: "LQR gain entry",
                value: *v,
                limit: f64::MAX,
            });
        }
        let kp = SMatrix::<f64, N, P>::from_fn(|i, j| k[(i, j)]);
        let kd = SMatrix::<f64, N, P>::from_fn(|i, j| k[(i, P + j)]);
        Ok(Self::safe(FastGain::Fixed { kp, kd }))
    }

    /// The fast control `u_f` for the base's offset `eta` from the slow manifold and rate
    /// `eta_dot`. Allocates nothing.
    #[must_use]
    pub fn command(
        &self,
        sf: &SlowFast<N, P>,
        eta: &SVector<f64, P>,
        eta_dot: &SVector<f64, P>,
    ) -> SVector<f64, N> {
        self.command_with_share(sf, eta, eta_dot).command
    }

    /// [`command`](Self::command) with what it delivers of the law: the authority the
    /// regularized pseudo-inverse keeps at this posture and the share the bounds let
    /// through. Allocates nothing.
    #[must_use]
    pub(crate) fn command_with_share(
        &self,
        sf: &SlowFast<N, P>,
        eta: &SVector<f64, P>,
        eta_dot: &SVector<f64, P>,
    ) -> FastCommand<N> {
        let (u, authority) = self.linear_command(sf, eta, eta_dot);
        let bound = self.max_command.min(self.motion_bound(sf));
        let peak = u.amax();
        let share = if peak > bound { bound / peak } else { 1.0 };
        FastCommand {
            command: u * (share * self.fade(authority)),
            authority,
            share,
        }
    }

    /// The gain schedule on the authority kept ([`with_authority_floor`](Self::with_authority_floor)):
    /// 1 above the floor, 0 below half of it, linear between.
    #[must_use]
    pub(crate) fn fade(&self, authority: f64) -> f64 {
        let floor = self.authority_floor;
        if floor == 0.0 {
            1.0
        } else {
            ((authority - 0.5 * floor) / (0.5 * floor)).clamp(0.0, 1.0)
        }
    }

    /// The largest `‖u_f‖∞` the joint-motion budget allows at `sf` ([`motion_bound`]).
    fn motion_bound(&self, sf: &SlowFast<N, P>) -> f64 {
        motion_bound(&sf.k_cl, self.motion_budget)
    }

    /// The command before the bounds, linear in `(η, η̇)`, and the authority the
    /// pseudo-inverse keeps (`σ²/(σ² + λ²)`, 1 for the fixed gains).
    fn linear_command(
        &self,
        sf: &SlowFast<N, P>,
        eta: &SVector<f64, P>,
        eta_dot: &SVector<f64, P>,
    ) -> (SVector<f64, N>, f64) {
        match self.gain {
            FastGain::Off => (SVector::zeros(), 1.0),
            FastGain::PolePlacement { omega, zeta } => {
                let v = sf.k_cl * eta - eta * (omega * omega) - eta_dot * (2.0 * zeta * omega);
                self.pseudo_inverse_apply(sf, &v)
            }
            FastGain::Damping { zeta } => {
                let v = -(sqrtm_positive(&sf.k_cl) * eta_dot) * (2.0 * zeta);
                self.pseudo_inverse_apply(sf, &v)
            }
            FastGain::Fixed { kp, kd } => (-(kp * eta + kd * eta_dot), 1.0),
        }
    }

    /// The damping factor `λ` of the pseudo-inverse at `sf`'s posture (see
    /// [`with_regularization`](Self::with_regularization)). Allocates nothing.
    #[must_use]
    pub fn damping_factor(&self, sf: &SlowFast<N, P>) -> f64 {
        let hht = sf.h_a * sf.h_a.transpose();
        self.damping_factor_squared(sf, &hht).0.sqrt()
    }

    /// `λ²` from `H Hᵀ`: `λ_max²` up to `σ = λ_max`, `σ (2λ_max − σ)` up to `2λ_max`, then 0;
    /// and the authority kept on the weakest direction, `σ²/(σ² + λ²)` (1 where `λ = 0`).
    fn damping_factor_squared(&self, sf: &SlowFast<N, P>, hht: &SMatrix<f64, P, P>) -> (f64, f64) {
        let lambda_max = self.regularization * sf.authority_scale;
        if lambda_max == 0.0 {
            return (0.0, 1.0);
        }
        // σ_min ≥ 2λ_max exactly when H Hᵀ − 4λ_max² I is positive definite, which one LDLᵀ
        // decides (Sylvester); only near a singular posture is σ_min itself needed.
        let threshold = 4.0 * lambda_max * lambda_max;
        if ldlt(&(hht - SMatrix::<f64, P, P>::identity() * threshold)).is_some() {
            return (0.0, 1.0);
        }
        // σ_min² = λ_min(H Hᵀ), clamped at 0 against rounding. Past the LDLᵀ test σ_min is
        // below 2λ_max but for rounding, which the ramp's clamp at 0 absorbs.
        let sigma2 = symmetric_eigenvalues(hht)[0].max(0.0);
        let sigma = sigma2.sqrt();
        let lambda2 = if sigma <= lambda_max {
            lambda_max * lambda_max
        } else {
            (sigma * (2.0 * lambda_max - sigma)).max(0.0)
        };
        let kept = if sigma2 + lambda2 > 0.0 {
            sigma2 / (sigma2 + lambda2)
        } else {
            1.0
        };
        (lambda2, kept)
    }

    /// The closed-loop poles of the fast subsystem `d/dt [η; η̇] = A [η; η̇] + B u_f` of
    /// eq. (26) (physical time) under this law at `sf` (before the `max_command` bound,
    /// which only acts on large states): the eigenvalues of `A − B [K_p K_d]`, the gains
    /// read off the linear law. Allocates (design-time use).
    #[must_use]
    pub fn fast_poles(&self, sf: &SlowFast<N, P>) -> Vec<Complex<f64>> {
        let (mut acl, b) = sf.fast_system();
        for j in 0..2 * P {
            let eta = SVector::<f64, P>::from_fn(|i, _| if i == j { 1.0 } else { 0.0 });
            let eta_dot = SVector::<f64, P>::from_fn(|i, _| if i + P == j { 1.0 } else { 0.0 });
            let (u, _) = self.linear_command(sf, &eta, &eta_dot);
            let bu = &b * DMatrix::from_column_slice(N, 1, u.as_slice());
            for i in 0..2 * P {
                acl[(i, j)] += bu[(i, 0)];
            }
        }
        eigenvalues(&acl)
    }

    /// The damping ratios `−Re λ / |λ|` of [`fast_poles`](Self::fast_poles), ascending
    /// (1 for a real stable pole, 0 for a pole at the origin): what the law achieves at
    /// `sf`, to compare with the ratio asked.
    #[must_use]
    pub fn achieved_damping_ratios(&self, sf: &SlowFast<N, P>) -> Vec<f64> {
        let mut z: Vec<f64> = self
            .fast_poles(sf)
            .iter()
            .map(|l| {
                let r = l.norm();
                if r > 0.0 { -l.re / r } else { 0.0 }
            })
            .collect();
        z.sort_by(f64::total_cmp);
        z
    }

    /// `Hᵀ (H Hᵀ + λ² I)⁻¹ v` with the posture-dependent `λ`, and the authority it keeps.
    fn pseudo_inverse_apply(
        &self,
        sf: &SlowFast<N, P>,
        v: &SVector<f64, P>,
    ) -> (SVector<f64, N>, f64) {
        let h = &sf.h_a;
        let hht = h * h.transpose();
        let (lambda2, kept) = self.damping_factor_squared(sf, &hht);
        let g = hht + SMatrix::<f64, P, P>::identity() * lambda2;
        match ldlt(&g) {
            Some(c) => (h.transpose() * c.solve(v), kept),
            // Only when λ = 0 and H loses rank: no authority, no command.
            None => (SVector::zeros(), 0.0),
        }
    }

    /// The damping ratio the law asks for (`None` for a fixed gain or none).
    pub(crate) fn requested_damping(&self) -> Option<f64> {
        match self.gain {
            FastGain::Damping { zeta } | FastGain::PolePlacement { zeta, .. } => Some(zeta),
            FastGain::Off | FastGain::Fixed { .. } => None,
        }
    }
}

/// Check a gain law's parameters, naming the first invalid one: damping ratios finite and
/// `≥ 0`, the pole-placement frequency finite and `> 0`, fixed gains finite.
fn check_gain<const N: usize, const P: usize>(gain: &FastGain<N, P>) -> Result<(), ParameterError> {
    match *gain {
        FastGain::Off => {}
        FastGain::Damping { zeta } => {
            check::non_negative("FastGain::Damping::zeta", zeta)?;
        }
        FastGain::PolePlacement { omega, zeta } => {
            check::positive("FastGain::PolePlacement::omega", omega)?;
            check::non_negative("FastGain::PolePlacement::zeta", zeta)?;
        }
        FastGain::Fixed { kp, kd } => {
            check::all_finite("FastGain::Fixed::kp", kp.iter())?;
            check::all_finite("FastGain::Fixed::kd", kd.iter())?;
        }
    }
    Ok(())
}

/// The largest joint acceleration `‖u‖∞` a joint-motion budget `budget` (rad) allows on a
/// base of closed-loop stiffness `k_cl` (`K̄^cl`): `ω₁² · budget`, with
/// `ω₁² ≥ 1/‖K̄^cl⁻¹‖_F` (the Frobenius norm bounds the spectral radius of the inverse), the
/// acceleration amplitude of that joint motion at the base's lowest frequency. Allocates
/// nothing.
pub(crate) fn motion_bound<const P: usize>(k_cl: &SMatrix<f64, P, P>, budget: f64) -> f64 {
    if budget == f64::INFINITY {
        return f64::INFINITY;
    }
    let omega2 = k_cl.try_inverse().map_or(0.0, |inv| 1.0 / inv.norm());
    omega2 * budget
}

/// The stabilizer's command at one sample and what it delivers of its law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct FastCommand<const N: usize> {
    /// The fast control `u_f` (rad/s²).
    pub command: SVector<f64, N>,
    /// The authority the regularized pseudo-inverse keeps on the weakest direction at this
    /// posture, `σ²/(σ² + λ²)` (1 where the poles are met exactly).
    pub authority: f64,
    /// The share of the linear command the bounds let through (1 when neither
    /// [`Stabilizer::with_max_command`] nor [`Stabilizer::with_motion_budget`] acts).
    pub share: f64,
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
    #[must_use]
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
