//! Recursive Newton–Euler in world coordinates: joint velocities and the generalized forces
//! of given accelerations, velocities and gravity.

use super::algebra::{V3, V6, cross_force, cross_motion, join};
use super::{Positions, Split};

/// Body velocities `v_k` and the velocity-product accelerations `c_k = v_k × S_k q̇_k`
/// (`Ṡ_k q̇_k` in world coordinates).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Velocities<const N: usize, const P: usize> {
    pub v: Split<V6, N, P>,
    pub c: Split<V6, N, P>,
}

/// The outward velocity pass.
#[inline]
pub(crate) fn velocities<const N: usize, const P: usize>(
    pos: &Positions<N, P>,
    rates: &Split<f64, N, P>,
) -> Velocities<N, P> {
    let mut out = Velocities {
        v: Split::<_, N, P>::splat(V6::zeros()),
        c: Split::<_, N, P>::splat(V6::zeros()),
    };
    let mut v = V6::zeros();
    for k in 0..N + P {
        let sq = pos.s[k] * rates[k];
        // v_k × S_k q̇_k = v_{k−1} × S_k q̇_k: the joint's own motion drops out.
        out.c[k] = cross_motion(&v, &sq);
        v += sq;
        out.v[k] = v;
    }
    out
}

/// `S_kᵀ Σ_{j ≥ k} f_j`: the generalized forces of body forces `f` (the inward pass).
#[inline]
fn project<const N: usize, const P: usize>(
    pos: &Positions<N, P>,
    f: &Split<V6, N, P>,
) -> Split<f64, N, P> {
    let mut out = Split::<_, N, P>::splat(0.0);
    let mut total = V6::zeros();
    for k in (0..N + P).rev() {
        total += f[k];
        out[k] = pos.s[k].dot(&total);
    }
    out
}

/// The generalized forces `M(X) Ẍ + c(X, Ẋ) [+ g(X)]` of accelerations `qdd` (none: zero)
/// with velocities `vel`, and with gravity `g` if given (as a base acceleration `−g`).
#[inline]
pub(crate) fn rnea<const N: usize, const P: usize>(
    pos: &Positions<N, P>,
    vel: &Velocities<N, P>,
    qdd: Option<&Split<f64, N, P>>,
    gravity: Option<&V3>,
) -> Split<f64, N, P> {
    project(pos, &body_forces(pos, vel, qdd, gravity))
}

/// The arm rows of [`rnea`] with gravity `g`: the inward pass stopped at the first arm
/// joint.
#[inline]
pub(crate) fn arm_rows<const N: usize, const P: usize>(
    pos: &Positions<N, P>,
    vel: &Velocities<N, P>,
    qdd: &Split<f64, N, P>,
    g: &V3,
) -> nalgebra::SVector<f64, N> {
    let f = body_forces(pos, vel, Some(qdd), Some(g));
    let mut out = nalgebra::SVector::zeros();
    let mut total = V6::zeros();
    for k in (P..N + P).rev() {
        total += f[k];
        out[k - P] = pos.s[k].dot(&total);
    }
    out
}

/// The outward pass of [`rnea`]: each body's net force `f_k = I_k a_k + v_k ×* I_k v_k`
/// (world coordinates, about the origin), with gravity as a base acceleration `−g`: the
/// wrench its inboard joint must transmit to it beyond what its outboard bodies take.
#[inline]
pub(crate) fn body_forces<const N: usize, const P: usize>(
    pos: &Positions<N, P>,
    vel: &Velocities<N, P>,
    qdd: Option<&Split<f64, N, P>>,
    gravity: Option<&V3>,
) -> Split<V6, N, P> {
    let mut a = gravity.map_or(V6::zeros(), |g| join(V3::zeros(), -g));
    let mut f = Split::<_, N, P>::splat(V6::zeros());
    for k in 0..N + P {
        a += vel.c[k];
        if let Some(qdd) = qdd {
            a += pos.s[k] * qdd[k];
        }
        let body = &pos.body[k];
        if body.m > 0.0 {
            let v = vel.v[k];
            f[k] = body.apply(&a) + cross_force(&v, &body.apply(&v));
        }
    }
    f
}

/// Gravity generalized forces `∂V_g/∂X`: the forces of the bodies' weights, reversed.
#[inline]
pub(crate) fn gravity<const N: usize, const P: usize>(
    pos: &Positions<N, P>,
    g: &V3,
) -> Split<f64, N, P> {
    let a = join(V3::zeros(), -g);
    let mut f = Split::<_, N, P>::splat(V6::zeros());
    for k in 0..N + P {
        f[k] = pos.body[k].apply(&a);
    }
    project(pos, &f)
}
