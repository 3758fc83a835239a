//! The articulated-body algorithm in world coordinates: forward dynamics in `O(N + P)`.

use super::algebra::{V3, V6, cross_force, join};
use super::rnea::Velocities;
use super::{Positions, Split};
use nalgebra::Matrix6;

/// Generalized accelerations under generalized forces `forces` (everything on the right of
/// eq. 4 except the velocity and gravity terms, which the algorithm adds itself).
///
/// NaN where an articulated pivot `D_k = S_kᵀ I^A_k S_k` is not positive.
#[inline]
pub(crate) fn accelerations<const N: usize, const P: usize>(
    pos: &Positions<N, P>,
    vel: &Velocities<N, P>,
    forces: &Split<f64, N, P>,
    g: &V3,
) -> Split<f64, N, P> {
    // Articulated inertias and bias forces, initialised to the bodies' own.
    let mut ia = Split::<_, N, P>::splat(Matrix6::<f64>::zeros());
    let mut pa = Split::<_, N, P>::splat(V6::zeros());
    for k in 0..N + P {
        let body = &pos.body[k];
        if body.m > 0.0 {
            ia[k] = body.matrix();
            let v = vel.v[k];
            pa[k] = cross_force(&v, &body.apply(&v));
        }
    }
    let mut u_vec = Split::<_, N, P>::splat(V6::zeros());
    let mut inv_d = Split::<_, N, P>::splat(0.0);
    let mut u = Split::<_, N, P>::splat(0.0);
    for k in (0..N + P).rev() {
        let s = pos.s[k];
        let uk_vec = ia[k] * s;
        let d = s.dot(&uk_vec);
        if d.is_nan() || d <= 0.0 {
            return Split::<_, N, P>::splat(f64::NAN);
        }
        let dinv = 1.0 / d;
        let uk = forces[k] - s.dot(&pa[k]);
        if k > 0 {
            // The articulated inertia the parent sees through joint k, and its bias.
            let ia_a = ia[k] - uk_vec * uk_vec.transpose() * dinv;
            let pa_a = pa[k] + ia_a * vel.c[k] + uk_vec * (uk * dinv);
            ia[k - 1] += ia_a;
            pa[k - 1] += pa_a;
        }
        u_vec[k] = uk_vec;
        inv_d[k] = dinv;
        u[k] = uk;
    }
    let mut out = Split::<_, N, P>::splat(0.0);
    let mut a = join(V3::zeros(), -g);
    for k in 0..N + P {
        let ak = a + vel.c[k];
        let qdd = inv_d[k] * (u[k] - u_vec[k].dot(&ak));
        out[k] = qdd;
        a = ak + pos.s[k] * qdd;
    }
    out
}
