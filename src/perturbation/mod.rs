//! The singular-perturbation (two-time-scale) decomposition of the feedback-linearized
//! system (eqs. 13–26).
//!
//! After eq. (9) the joints obey `q̈ = u` and the base `ẍ_b = −H22^a(C_b ẋ_b + C_br) −
//! K^cl x_b + H^a u` with the closed-loop stiffness `K^cl = H22^a K_b = M_bb⁻¹ K_b`
//! (eq. 15). Factoring `K^cl = κ K̃^cl` (eq. 16), `ε = κ^(−1/2)` and `ξ = x_b / ε²` give the
//! standard form (17)–(18). Setting `ε = 0` gives
//!
//! - the slow manifold (eq. 22), here in physical units:
//!   `x̄_b = ε² ξ̄ = −K_b⁻¹ (C̄_br + M̄_rbᵀ ū)`, the quasi-static deflection of the springs under
//!   the arm's reaction, with bars meaning evaluation at `x_b = 0, ẋ_b = 0`;
//! - the fast (boundary-layer) subsystem (eqs. 24–26) in `ζ₁ = ξ − ξ̄`, `ζ₂ = ε ξ̇` and the
//!   stretched time `σ = t/ε`: `dζ₁/dσ = ζ₂`, `dζ₂/dσ = −K̃^cl ζ₁ + H̄^a u_f`. The paper prints
//!   `K̄^cl` in eqs. (21)–(26) where the scaled `K̃^cl` (evaluated at `ε = 0`) is meant; in
//!   physical time, with `η = x_b − x̄_b`, it reads `η̈ = −K̄^cl η + H̄^a u_f`.
//!
//! **Choice of κ.** For `P = 1`, `κ = K^cl`. For `P > 1` the crate takes `κ` as the smallest
//! eigenvalue of `K^cl` (real and positive: it is similar to `L⁻¹ K_b L⁻ᵀ` with
//! `M_bb = L Lᵀ`), the squared lowest natural frequency of the base with the joints held,
//! so that `ε` is the slowest fast time scale and `K̃^cl` has eigenvalues `≥ 1`.

use crate::inverse::{FeedbackLinearization, M_BB_SINGULAR};
use crate::linalg::{Ldlt, ldlt};
use crate::model::DynamicsError;
use crate::model::{BaseManipulator, MassBlocks, State, Terms};
use nalgebra::{DMatrix, SMatrix, SVector};

/// The time-scale parameters `κ` and `ε = κ^(−1/2)` (eq. 16), built from the model so
/// that the two agree and `κ` is positive.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimeScale {
    kappa: f64,
    epsilon: f64,
}

impl TimeScale {
    /// Stiffness scale `κ` (1/s²).
    pub fn kappa(&self) -> f64 {
        self.kappa
    }

    /// Perturbation parameter `ε = κ^(−1/2)` (s).
    pub fn epsilon(&self) -> f64 {
        self.epsilon
    }

    /// `κ` as the smallest eigenvalue of `K^cl = M_bb⁻¹ K_b`. Errors with
    /// [`DynamicsError::Singular`] if `M_bb` or `K_b` is not positive definite.
    pub fn from_blocks<const P: usize>(
        m_bb: &SMatrix<f64, P, P>,
        k_b: &SMatrix<f64, P, P>,
    ) -> Result<Self, DynamicsError> {
        let l = m_bb.cholesky().ok_or(M_BB_SINGULAR)?.l();
        let l_inv = l.try_inverse().ok_or(M_BB_SINGULAR)?;
        let c = l_inv * k_b * l_inv.transpose();
        let sym = DMatrix::from_iterator(P, P, ((c + c.transpose()) * 0.5).iter().copied());
        let kappa = sym.symmetric_eigenvalues().min();
        if kappa > 0.0 && kappa.is_finite() {
            Ok(Self {
                kappa,
                epsilon: kappa.powf(-0.5),
            })
        } else {
            Err(K_B_SINGULAR)
        }
    }

    /// The time scale of a model at posture `q` with the base at `x_b = 0`.
    pub fn of<M: BaseManipulator<N, P>, const N: usize, const P: usize>(
        model: &M,
        q: &SVector<f64, N>,
    ) -> Result<Self, DynamicsError> {
        let m = model.mass_blocks(q, &SVector::zeros());
        Self::from_blocks(&m.m_bb, model.base_stiffness())
    }
}

/// The slow/fast decomposition at one slow state `(q, q̇)` and slow control `ū`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlowFast<const N: usize, const P: usize> {
    /// `K̄^cl = M̄_bb⁻¹ K_b` (eq. 15 at `ε = 0`).
    pub k_cl: SMatrix<f64, P, P>,
    /// `H̄^a = −M̄_bb⁻¹ M̄_rbᵀ`.
    pub h_a: SMatrix<f64, P, N>,
    /// The slow manifold in physical units, `x̄_b = ε² ξ̄` (eq. 22).
    pub slow_manifold: SVector<f64, P>,
    /// The scale of `‖H̄^a‖` the inertias allow, `√(‖M̄_r‖ / ‖M̄_bb‖)` (Frobenius norms:
    /// positive definiteness bounds `‖M_rb‖` by `√(‖M_r‖ ‖M_bb‖)`, and `H^a = −M_bb⁻¹M_rbᵀ`),
    /// in the units of `H̄^a`: the scale that controllability margins and the stabilizer's
    /// regularization are judged against.
    pub(crate) authority_scale: f64,
}

/// `√(‖M_r‖/‖M_bb‖)` (Frobenius norms), with two square roots rather than three.
#[inline]
fn authority<const N: usize, const P: usize>(mass: &MassBlocks<N, P>) -> f64 {
    (mass.m_r.norm_squared() / mass.m_bb.norm_squared())
        .sqrt()
        .sqrt()
}

/// The error of a base stiffness that cannot be factored.
const K_B_SINGULAR: DynamicsError = DynamicsError::Singular {
    what: "base stiffness K_b",
};

/// The model's terms on the slow manifold's chart, `x_b = ẋ_b = 0`, and there the base-row
/// bias, which is exactly `C̄_br` (velocity coupling, gravity, and the spring preload of the
/// chosen origin).
#[inline]
fn slow_terms<M: BaseManipulator<N, P>, const N: usize, const P: usize>(
    model: &M,
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
) -> (Terms<N, P>, SVector<f64, P>) {
    let slow = State {
        q: *q,
        xb: SVector::zeros(),
        qd: *qd,
        xbd: SVector::zeros(),
    };
    let t = model.terms(&slow);
    let c_br = t.base.total();
    (t, c_br)
}

/// `x̄_b = −K_b⁻¹ (C̄_br + M̄_rbᵀ ū)` (eq. 22 in physical units).
#[inline]
fn slow_manifold<const N: usize, const P: usize>(
    mass: &MassBlocks<N, P>,
    c_br: &SVector<f64, P>,
    compliance: &SMatrix<f64, P, P>,
    u_bar: &SVector<f64, N>,
) -> SVector<f64, P> {
    -(compliance * (c_br + mass.m_rb.transpose() * u_bar))
}

impl<const N: usize, const P: usize> SlowFast<N, P> {
    /// The scale of `‖H̄^a‖` the inertias allow, `√(‖M̄_r‖ / ‖M̄_bb‖)` (Frobenius norms):
    /// what controllability margins and the stabilizer's regularization are judged against.
    pub fn authority_scale(&self) -> f64 {
        self.authority_scale
    }

    /// A decomposition from its parts computed elsewhere (for instance literally, from the
    /// inverse blocks of eqs. 5–8), with the authority scale taken from the slow mass
    /// blocks `mass` as [`new`](Self::new) takes it.
    pub fn from_parts(
        k_cl: SMatrix<f64, P, P>,
        h_a: SMatrix<f64, P, N>,
        slow_manifold: SVector<f64, P>,
        mass: &MassBlocks<N, P>,
    ) -> Self {
        Self {
            k_cl,
            h_a,
            slow_manifold,
            authority_scale: authority(mass),
        }
    }

    /// Evaluate at `(q, q̇)` with the fast states at zero, for slow control `ū`. Errors with
    /// [`DynamicsError::Singular`] if a block is not positive definite (a non-finite state).
    pub fn new<M: BaseManipulator<N, P>>(
        model: &M,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        u_bar: &SVector<f64, N>,
    ) -> Result<Self, DynamicsError> {
        let (t, c_br) = slow_terms(model, q, qd);
        Self::from_mass(
            &t.mass,
            &c_br,
            model.base_stiffness(),
            &model.base_compliance(),
            u_bar,
        )
    }

    /// Only the slow manifold of [`new`](Self::new), without the rest of the
    /// decomposition (what a difference of the manifold along the motion needs).
    pub fn manifold<M: BaseManipulator<N, P>>(
        model: &M,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        u_bar: &SVector<f64, N>,
    ) -> SVector<f64, P> {
        let (t, c_br) = slow_terms(model, q, qd);
        slow_manifold(&t.mass, &c_br, &model.base_compliance(), u_bar)
    }

    /// The decomposition at `state`'s slow variables. When the model's base is
    /// translational, `M` and the bias do not depend on `x_b, ẋ_b`, so the terms and the
    /// linearization already evaluated at `state` serve (`C̄_br` is the base-row bias less
    /// its damping and linear spring parts); otherwise the model is evaluated at
    /// `x_b = ẋ_b = 0`.
    pub fn at<M: BaseManipulator<N, P>>(
        model: &M,
        state: &State<N, P>,
        terms: &Terms<N, P>,
        fl: &FeedbackLinearization<N, P>,
        u_bar: &SVector<f64, N>,
    ) -> Result<Self, DynamicsError> {
        if model.base_translational() {
            let k_b = model.base_stiffness();
            let c_br =
                terms.base.coupling + terms.base.gravity + terms.base.stiffness - k_b * state.xb;
            let compliance = model.base_compliance();
            Ok(Self::from_factored(
                &terms.mass,
                &fl.ldl_bb,
                &fl.bb_inv_rbt,
                &c_br,
                k_b,
                &compliance,
                u_bar,
            ))
        } else {
            Self::new(model, &state.q, &state.qd, u_bar)
        }
    }

    /// The decomposition from terms already evaluated at `x_b = ẋ_b = 0`.
    pub fn from_terms(
        mass: &MassBlocks<N, P>,
        c_br: &SVector<f64, P>,
        k_b: &SMatrix<f64, P, P>,
        u_bar: &SVector<f64, N>,
    ) -> Result<Self, DynamicsError> {
        let compliance = ldlt(k_b).ok_or(K_B_SINGULAR)?.inverse();
        Self::from_mass(mass, c_br, k_b, &compliance, u_bar)
    }

    /// [`from_terms`](Self::from_terms) with the compliance `K_b⁻¹` already known.
    fn from_mass(
        mass: &MassBlocks<N, P>,
        c_br: &SVector<f64, P>,
        k_b: &SMatrix<f64, P, P>,
        compliance: &SMatrix<f64, P, P>,
        u_bar: &SVector<f64, N>,
    ) -> Result<Self, DynamicsError> {
        let ldl_bb = ldlt(&mass.m_bb).ok_or(M_BB_SINGULAR)?;
        let bb_inv_rbt = ldl_bb.solve(&mass.m_rb.transpose());
        Ok(Self::from_factored(
            mass,
            &ldl_bb,
            &bb_inv_rbt,
            c_br,
            k_b,
            compliance,
            u_bar,
        ))
    }

    /// The decomposition from factored terms: `M̄_bb = LDLᵀ`, `M̄_bb⁻¹ M̄_rbᵀ`, and the
    /// compliance `K_b⁻¹`.
    fn from_factored(
        mass: &MassBlocks<N, P>,
        ldl_bb: &Ldlt<P>,
        bb_inv_rbt: &SMatrix<f64, P, N>,
        c_br: &SVector<f64, P>,
        k_b: &SMatrix<f64, P, P>,
        compliance: &SMatrix<f64, P, P>,
        u_bar: &SVector<f64, N>,
    ) -> Self {
        Self {
            k_cl: ldl_bb.solve(k_b),
            h_a: -bb_inv_rbt,
            slow_manifold: slow_manifold(mass, c_br, compliance, u_bar),
            authority_scale: authority(mass),
        }
    }

    /// The fast subsystem of eq. (26) in physical time, `d/dt [η; η̇] = A [η; η̇] + B u_f`:
    /// `A = [0 I; −K̄^cl 0]`, `B = [0; H̄^a]`.
    pub fn fast_system(&self) -> (DMatrix<f64>, DMatrix<f64>) {
        fast_matrices(&self.k_cl, &self.h_a)
    }

    /// The fast subsystem in the stretched time `σ = t/ε` and states `ζ₁ = ξ − ξ̄`,
    /// `ζ₂ = ε ξ̇` (eq. 26): `A = [0 I; −K̃^cl 0]`, `B = [0; H̄^a]`.
    pub fn fast_system_stretched(&self, scale: &TimeScale) -> (DMatrix<f64>, DMatrix<f64>) {
        fast_matrices(&(self.k_cl / scale.kappa), &self.h_a)
    }

    /// Controllability of the fast subsystem, that is of the pair `(K̄^cl, H̄^a)`.
    pub fn controllability(&self) -> Controllability {
        let h = DMatrix::from_iterator(P, N, self.h_a.iter().copied());
        let k = DMatrix::from_iterator(P, P, self.k_cl.iter().copied());
        let mut kalman = DMatrix::zeros(P, N * P);
        let mut block = h.clone();
        for i in 0..P {
            kalman.view_mut((0, i * N), (P, N)).copy_from(&block);
            block = &k * block;
        }
        let sigma_ha = smallest_singular_value(&h, P);
        let sigma_kalman = smallest_singular_value(&kalman, P);
        // Rank to rounding, judged against what the inertias allow (not against H itself,
        // which vanishes exactly where authority is lost).
        let tol = 1e-10 * self.authority_scale * k.norm().max(1.0).powi(P as i32 - 1);
        Controllability {
            sigma_min_ha: sigma_ha,
            sigma_min_kalman: sigma_kalman,
            controllable: N >= P && sigma_kalman > tol,
        }
    }
}

/// How well the arm can push the base at a posture.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Controllability {
    /// Smallest singular value of `H̄^a` (zero when `N < P` or `M_rb` loses rank): the margin
    /// the stabilizer's authority depends on (compare with [`SlowFast::authority_scale`]).
    pub sigma_min_ha: f64,
    /// Smallest singular value of the Kalman matrix `[H, K H, …, K^(P−1) H]`.
    pub sigma_min_kalman: f64,
    /// Whether the pair `(K̄^cl, H̄^a)` is controllable (Kalman rank `P`, to rounding).
    pub controllable: bool,
}

fn fast_matrices<const N: usize, const P: usize>(
    k: &SMatrix<f64, P, P>,
    h: &SMatrix<f64, P, N>,
) -> (DMatrix<f64>, DMatrix<f64>) {
    let mut a = DMatrix::zeros(2 * P, 2 * P);
    a.view_mut((0, P), (P, P)).fill_with_identity();
    for i in 0..P {
        for j in 0..P {
            a[(P + i, j)] = -k[(i, j)];
        }
    }
    let mut b = DMatrix::zeros(2 * P, N);
    for i in 0..P {
        for j in 0..N {
            b[(P + i, j)] = h[(i, j)];
        }
    }
    (a, b)
}

/// The `rank`-th largest singular value (zero if the matrix has fewer).
fn smallest_singular_value(m: &DMatrix<f64>, rank: usize) -> f64 {
    if rank == 0 {
        return f64::INFINITY;
    }
    let mut s: Vec<f64> = m.singular_values().iter().copied().collect();
    s.sort_by(|a, b| b.total_cmp(a));
    s.get(rank - 1).copied().unwrap_or(0.0)
}
