//! The composite-rigid-body algorithm: the mass blocks of eq. (4).

use super::algebra::{Inertia, V3, V6, join};
use super::{Positions, Split};
use crate::model::MassBlocks;

/// The mass blocks, and the composite inertias `I_c(k) = Σ_{j ≥ k} I_j` they came from.
///
/// `M_ik = S_iᵀ I_c(k) S_k` for `i ≤ k`: the composite outboard of the later joint.
#[inline]
pub(crate) fn mass_blocks<const N: usize, const P: usize>(
    pos: &Positions<N, P>,
) -> (MassBlocks<N, P>, Split<Inertia, N, P>) {
    let mut comp = Split::<_, N, P>::splat(Inertia::ZERO);
    let mut acc = Inertia::ZERO;
    for k in (0..N + P).rev() {
        acc += pos.body[k];
        comp[k] = acc;
    }
    let mut m = MassBlocks {
        m_r: nalgebra::SMatrix::zeros(),
        m_rb: nalgebra::SMatrix::zeros(),
        m_bb: nalgebra::SMatrix::zeros(),
    };
    for k in 0..N + P {
        let f = comp[k].apply(&pos.s[k]);
        for i in 0..=k {
            let v = pos.s[i].dot(&f);
            if k < P {
                m.m_bb[(i, k)] = v;
                m.m_bb[(k, i)] = v;
            } else if i < P {
                m.m_rb[(k - P, i)] = v;
            } else {
                m.m_r[(i - P, k - P)] = v;
                m.m_r[(k - P, i - P)] = v;
            }
        }
    }
    (m, comp)
}

/// Gravity generalized forces from the composites: `S_kᵀ I_c(k) a_g`, `a_g = [0; −g]`.
#[inline]
pub(crate) fn gravity_from_composites<const N: usize, const P: usize>(
    pos: &Positions<N, P>,
    comp: &Split<Inertia, N, P>,
    g: &V3,
) -> Split<f64, N, P> {
    let a: V6 = join(V3::zeros(), -g);
    let mut out = Split::<_, N, P>::splat(0.0);
    for k in 0..N + P {
        out[k] = pos.s[k].dot(&comp[k].apply(&a));
    }
    out
}

/// The arm block `M_r` alone: the composites of the arm's bodies, the arm joints' rows.
#[inline]
pub(crate) fn arm_block<const N: usize, const P: usize>(
    pos: &Positions<N, P>,
) -> nalgebra::SMatrix<f64, N, N> {
    let mut m = nalgebra::SMatrix::zeros();
    let mut acc = Inertia::ZERO;
    for k in (P..N + P).rev() {
        acc += pos.body[k];
        let f = acc.apply(&pos.s[k]);
        for i in P..=k {
            let v = pos.s[i].dot(&f);
            m[(i - P, k - P)] = v;
            m[(k - P, i - P)] = v;
        }
    }
    m
}
