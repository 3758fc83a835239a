//! Linear analysis of the plant, for design and for export to python-control or MATLAB:
//! the linearization `(A, B, E)` of the whole plant at a state (eq. 4 differentiated), and
//! the base's modes at a posture with the joints held, which is also the base's motion under
//! the linearizing torque of eq. (9) (`q̈ = u`, the fast subsystem of eq. 26 with `C_b`).
//!
//! State order is `[q, x_b, q̇, ẋ_b]` (`n = 2(N+P)` states), inputs `τ` (`N`) and `f_d`
//! (`P`). These functions allocate (they return `DMatrix`); they are for design time, not
//! for a controller's step.
//!
//! [`achievability`] answers what damping the arm can add to each base mode at a posture
//! within its torque, rate and joint-motion limits, and [`scan`] where it can add the most.

mod achievable;

pub use achievable::{
    Achievability, AchievabilityError, Binding, JointLimits, ModeAuthority, achievability,
    best_posture, scan,
};

use crate::linalg::ldlt;
use crate::model::DynamicsError;
use crate::model::{BaseManipulator, State};
use nalgebra::{DMatrix, DVector, SVector};

/// The plant linearized at one operating point: `δẋ = A δx + B δτ + E δf_d`.
#[derive(Debug, Clone, PartialEq)]
pub struct Linearization {
    /// State matrix, `2(N+P) × 2(N+P)`.
    pub a: DMatrix<f64>,
    /// Torque input matrix, `2(N+P) × N`.
    pub b: DMatrix<f64>,
    /// Base excitation input matrix, `2(N+P) × P`.
    pub e: DMatrix<f64>,
}

/// A state as the flat vector `[q, x_b, q̇, ẋ_b]`.
pub fn state_vector<const N: usize, const P: usize>(s: &State<N, P>) -> DVector<f64> {
    DVector::from_iterator(
        2 * (N + P),
        s.q.iter()
            .chain(s.xb.iter())
            .chain(s.qd.iter())
            .chain(s.xbd.iter())
            .copied(),
    )
}

/// The state with flat component `i` (order `[q, x_b, q̇, ẋ_b]`) changed by `d`.
fn nudge<const N: usize, const P: usize>(s: &State<N, P>, i: usize, d: f64) -> State<N, P> {
    let mut s = *s;
    match i {
        i if i < N => s.q[i] += d,
        i if i < N + P => s.xb[i - N] += d,
        i if i < 2 * N + P => s.qd[i - N - P] += d,
        i => s.xbd[i - 2 * N - P] += d,
    }
    s
}

/// Central-difference step for a variable of size `x`: `ε^(1/3)` scaled to the variable
/// (at least to 1), which balances truncation (`O(h²)`) against rounding (`O(ε/h)`).
fn step_for(x: f64) -> f64 {
    f64::EPSILON.cbrt() * x.abs().max(1.0)
}

/// Write the accelerations' central difference into column `col` of the lower half of `m`
/// (the upper half of a state column is the identity block, done by the caller).
fn accel_column<const N: usize, const P: usize>(
    m: &mut DMatrix<f64>,
    col: usize,
    plus: (SVector<f64, N>, SVector<f64, P>),
    minus: (SVector<f64, N>, SVector<f64, P>),
    h: f64,
) {
    for r in 0..N {
        m[(N + P + r, col)] = (plus.0[r] - minus.0[r]) / (2.0 * h);
    }
    for r in 0..P {
        m[(2 * N + P + r, col)] = (plus.1[r] - minus.1[r]) / (2.0 * h);
    }
}

/// The linearization of the plant at `state` under torque `tau` and excitation `f_d`, by
/// central finite differences of [`BaseManipulator::forward_dynamics`] (the step scaled to
/// each variable, `ε^(1/3) max(1, |x|)`; error `O(h²)`, about 1e-10 relative for smooth
/// models). The kinematic rows are exact: `d q/dt = q̇`, `d x_b/dt = ẋ_b`.
///
/// Errors with [`DynamicsError::NotFinite`] naming the first non-finite input or derivative
/// (a mass matrix that cannot be factored gives NaN accelerations).
pub fn linearize<M, const N: usize, const P: usize>(
    model: &M,
    state: &State<N, P>,
    tau: &SVector<f64, N>,
    f_d: &SVector<f64, P>,
) -> Result<Linearization, DynamicsError>
where
    M: BaseManipulator<N, P> + ?Sized,
{
    state.check()?;
    DynamicsError::check_finite("torque τ", tau.iter())?;
    DynamicsError::check_finite("excitation f_d", f_d.iter())?;
    let n = 2 * (N + P);
    let acc = |s: &State<N, P>, t: &SVector<f64, N>, f: &SVector<f64, P>| {
        let a = model.forward_dynamics(s, t, f);
        (a.qdd, a.xbdd)
    };
    let mut a = DMatrix::zeros(n, n);
    for i in 0..N + P {
        a[(i, N + P + i)] = 1.0;
    }
    let flat = state_vector(state);
    for j in 0..n {
        let h = step_for(flat[j]);
        accel_column(
            &mut a,
            j,
            acc(&nudge(state, j, h), tau, f_d),
            acc(&nudge(state, j, -h), tau, f_d),
            h,
        );
    }
    let mut b = DMatrix::zeros(n, N);
    for j in 0..N {
        let h = step_for(tau[j]);
        let mut up = *tau;
        let mut down = *tau;
        up[j] += h;
        down[j] -= h;
        accel_column(&mut b, j, acc(state, &up, f_d), acc(state, &down, f_d), h);
    }
    let mut e = DMatrix::zeros(n, P);
    for j in 0..P {
        let h = step_for(f_d[j]);
        let mut up = *f_d;
        let mut down = *f_d;
        up[j] += h;
        down[j] -= h;
        accel_column(&mut e, j, acc(state, tau, &up), acc(state, tau, &down), h);
    }
    DynamicsError::check_finite("linearization A", a.iter())?;
    DynamicsError::check_finite("linearization B", b.iter())?;
    DynamicsError::check_finite("linearization E", e.iter())?;
    Ok(Linearization { a, b, e })
}

/// One mode of the base.
#[derive(Debug, Clone, PartialEq)]
pub struct BaseMode {
    /// Undamped natural frequency `ω_n = |λ|` (rad/s).
    pub natural_frequency: f64,
    /// Damping ratio `ζ = −Re λ / |λ|` (for an overdamped pair of real eigenvalues
    /// `λ₁, λ₂`: `ω_n = √(λ₁λ₂)`, `ζ = −(λ₁+λ₂)/(2ω_n)`).
    pub damping_ratio: f64,
    /// Damped natural frequency `ω_n √(1 − ζ²)` (zero when overdamped) (rad/s).
    pub damped_frequency: f64,
    /// Mode shape over the `P` base coordinates: the undamped shape (`K φ = ω² M φ`) of the
    /// same rank in frequency, mass-normalized (`φᵀ M φ = 1`). It is the exact shape when the
    /// damping is proportional; otherwise the damped shapes are complex and these are their
    /// undamped limits.
    pub shape: DVector<f64>,
}

/// The base's modes at posture `q` with the joints held (`q̇ = q̈ = 0`), which is also the
/// base's motion under the linearizing torque of eq. (9) with a constant `u`: the base row of
/// eq. (4) gives `M_bb ẍ_b + C ẋ_b + K x_b = 0`, whose stiffness `K = K̄^cl`'s `M_bb K̄^cl`
/// (`K_b`, plus any gravity stiffness of a rotational base) and damping `C` (`C_b`) are
/// differentiated from the model's base-row bias at `x_b = x_rest`, `ẋ_b = 0`.
///
/// The frequencies and damping ratios come from the eigenvalues of the first-order system
/// `[0 I; −M⁻¹K −M⁻¹C]` (`2P × 2P`), sorted by natural frequency. `xb` is the base
/// displacement to linearize at (the static deflection at `q` for a rotational base; any
/// value for a translational one).
///
/// Errors with [`DynamicsError::Singular`] if `M_bb` or the stiffness is not positive
/// definite, or [`DynamicsError::NotFinite`] for a non-finite posture.
pub fn base_modes<M, const N: usize, const P: usize>(
    model: &M,
    q: &SVector<f64, N>,
    xb: &SVector<f64, P>,
) -> Result<Vec<BaseMode>, DynamicsError>
where
    M: BaseManipulator<N, P> + ?Sized,
{
    DynamicsError::check_finite("posture q", q.iter())?;
    DynamicsError::check_finite("base displacement x_b", xb.iter())?;
    let rest = State::at_rest(*q, *xb);
    let mass = model.mass_blocks(q, xb).m_bb;
    let base_force = |s: &State<N, P>| model.bias(s).base.total();
    let mut k = DMatrix::zeros(P, P);
    let mut c = DMatrix::zeros(P, P);
    for j in 0..P {
        let h = step_for(xb[j]);
        let (mut up, mut down) = (rest, rest);
        up.xb[j] += h;
        down.xb[j] -= h;
        let dk = (base_force(&up) - base_force(&down)) / (2.0 * h);
        let hv = step_for(0.0);
        let (mut vu, mut vd) = (rest, rest);
        vu.xbd[j] += hv;
        vd.xbd[j] -= hv;
        let dc = (base_force(&vu) - base_force(&vd)) / (2.0 * hv);
        for i in 0..P {
            k[(i, j)] = dk[i];
            c[(i, j)] = dc[i];
        }
    }
    let m = DMatrix::from_iterator(P, P, mass.iter().copied());
    modes_of(&m, &k, &c)
}

/// The modes of `M ẍ + C ẋ + K x = 0` (`M`, `K` symmetric positive definite; `K` is
/// symmetrized first, as a difference quotient is symmetric only to rounding).
pub fn modes_of(
    m: &DMatrix<f64>,
    k: &DMatrix<f64>,
    c: &DMatrix<f64>,
) -> Result<Vec<BaseMode>, DynamicsError> {
    let p = m.nrows();
    DynamicsError::check_finite("mass M", m.iter())?;
    DynamicsError::check_finite("stiffness K", k.iter())?;
    DynamicsError::check_finite("damping C", c.iter())?;
    let chol = m.clone().cholesky().ok_or(DynamicsError::Singular {
        what: "base mass M_bb",
    })?;
    let m_inv = chol.inverse();
    let ks = (k + k.transpose()) * 0.5;
    let mut first = DMatrix::zeros(2 * p, 2 * p);
    first.view_mut((0, p), (p, p)).fill_with_identity();
    first.view_mut((p, 0), (p, p)).copy_from(&(-&m_inv * &ks));
    first.view_mut((p, p), (p, p)).copy_from(&(-&m_inv * c));
    let eig = crate::linalg::eigenvalues(&first);
    // One (ω_n, ζ) per pair: complex pairs from their upper member, real ones paired in
    // order of magnitude.
    let scale = eig.iter().map(|l| l.norm()).fold(0.0, f64::max).max(1e-300);
    let mut pairs: Vec<(f64, f64)> = Vec::with_capacity(p);
    let mut real: Vec<f64> = Vec::new();
    for l in eig.iter() {
        if l.im.abs() > 1e-12 * scale {
            if l.im > 0.0 {
                let w = l.norm();
                pairs.push((w, -l.re / w));
            }
        } else {
            real.push(l.re);
        }
    }
    real.sort_by(|a, b| b.total_cmp(a));
    for r in real.chunks(2) {
        if let [l1, l2] = *r {
            let w = (l1 * l2).max(0.0).sqrt();
            pairs.push((w, if w > 0.0 { -(l1 + l2) / (2.0 * w) } else { 0.0 }));
        }
    }
    pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
    // Undamped shapes: L⁻¹ K L⁻ᵀ ψ = ω² ψ, φ = L⁻ᵀ ψ.
    let l = chol.l();
    let l_inv = l.clone().try_inverse().ok_or(DynamicsError::Singular {
        what: "base mass M_bb",
    })?;
    let sym = &l_inv * &ks * l_inv.transpose();
    let se = sym.symmetric_eigen();
    if se.eigenvalues.iter().any(|v| v.is_nan() || *v <= 0.0) {
        return Err(DynamicsError::Singular {
            what: "base stiffness K",
        });
    }
    let mut order: Vec<usize> = (0..p).collect();
    order.sort_by(|a, b| se.eigenvalues[*a].total_cmp(&se.eigenvalues[*b]));
    let modes = pairs
        .iter()
        .zip(order)
        .map(|(&(w, z), i)| {
            let shape = l_inv.transpose() * se.eigenvectors.column(i);
            BaseMode {
                natural_frequency: w,
                damping_ratio: z,
                damped_frequency: if z < 1.0 {
                    w * (1.0 - z * z).sqrt()
                } else {
                    0.0
                },
                shape,
            }
        })
        .collect();
    Ok(modes)
}

/// `K̄^cl = M̄_bb⁻¹ K_b`'s modes at posture `q` (the paper's fast subsystem, eq. 26, with
/// `C_b` added): like [`base_modes`] but with the model's `K_b` and `C_b` directly rather
/// than differentiated (the two agree for a translational base).
pub fn fast_subsystem_modes<M, const N: usize, const P: usize>(
    model: &M,
    q: &SVector<f64, N>,
) -> Result<Vec<BaseMode>, DynamicsError>
where
    M: BaseManipulator<N, P> + ?Sized,
{
    DynamicsError::check_finite("posture q", q.iter())?;
    let m_bb = model.mass_blocks(q, &SVector::zeros()).m_bb;
    ldlt(&m_bb).ok_or(DynamicsError::Singular {
        what: "base mass block M_bb",
    })?;
    let d = |x: &nalgebra::SMatrix<f64, P, P>| DMatrix::from_iterator(P, P, x.iter().copied());
    modes_of(
        &d(&m_bb),
        &d(model.base_stiffness()),
        &d(model.base_damping()),
    )
}
