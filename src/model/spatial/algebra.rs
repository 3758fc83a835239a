//! 6-D spatial algebra in world coordinates (Featherstone's notation).
//!
//! Motion vectors are `[ω; v_O]` and force vectors `[n_O; f]`, with `v_O` the velocity of
//! the body point at the world origin and `n_O` the moment about it. Working in one fixed
//! frame makes joint motion vectors, velocities and inertias add without transforms.

use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

pub(crate) type V3 = Vector3<f64>;
pub(crate) type V6 = Vector6<f64>;
pub(crate) type M3 = Matrix3<f64>;

#[inline]
pub(crate) fn top(v: &V6) -> V3 {
    V3::new(v[0], v[1], v[2])
}

#[inline]
pub(crate) fn bottom(v: &V6) -> V3 {
    V3::new(v[3], v[4], v[5])
}

#[inline]
pub(crate) fn join(a: V3, b: V3) -> V6 {
    V6::new(a.x, a.y, a.z, b.x, b.y, b.z)
}

/// `[a]×`, the matrix of `a × ·`.
#[inline]
pub(crate) fn skew(a: &V3) -> M3 {
    M3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

/// The motion cross product `v × m`.
#[inline]
pub(crate) fn cross_motion(v: &V6, m: &V6) -> V6 {
    let (w, u) = (top(v), bottom(v));
    let (a, b) = (top(m), bottom(m));
    join(w.cross(&a), w.cross(&b) + u.cross(&a))
}

/// The force cross product `v ×* f`.
#[inline]
pub(crate) fn cross_force(v: &V6, f: &V6) -> V6 {
    let (w, u) = (top(v), bottom(v));
    let (n, g) = (top(f), bottom(f));
    join(w.cross(&n) + u.cross(&g), w.cross(&g))
}

/// The spatial inertia of a rigid body (or a rigid set of bodies) about the world origin
/// in world axes, kept compact: mass `m`, first moment `h = m c`, and rotational inertia
/// `j = I_c + m [c]×ᵀ[c]×` about the origin.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Inertia {
    pub m: f64,
    pub h: V3,
    pub j: M3,
}

impl Inertia {
    pub const ZERO: Inertia = Inertia {
        m: 0.0,
        h: V3::new(0.0, 0.0, 0.0),
        j: M3::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
    };

    /// A body of mass `m` with centre of mass `c` and inertia `ic` about it (world axes).
    #[inline]
    pub fn from_com(m: f64, c: &V3, ic: &M3) -> Inertia {
        let cc = c.norm_squared();
        let mut j = *ic - (c * c.transpose()) * m;
        j[(0, 0)] += m * cc;
        j[(1, 1)] += m * cc;
        j[(2, 2)] += m * cc;
        Inertia { m, h: c * m, j }
    }

    /// The momentum `I v` of motion `v`.
    #[inline]
    pub fn apply(&self, v: &V6) -> V6 {
        let (w, u) = (top(v), bottom(v));
        join(self.j * w + self.h.cross(&u), u * self.m + w.cross(&self.h))
    }

    /// The same inertia as a 6×6 matrix.
    pub fn matrix(&self) -> Matrix6<f64> {
        let hx = skew(&self.h);
        let mut a = Matrix6::zeros();
        a.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.j);
        a.fixed_view_mut::<3, 3>(0, 3).copy_from(&hx);
        a.fixed_view_mut::<3, 3>(3, 0).copy_from(&(-hx));
        a[(3, 3)] = self.m;
        a[(4, 4)] = self.m;
        a[(5, 5)] = self.m;
        a
    }
}

impl std::ops::AddAssign for Inertia {
    #[inline]
    fn add_assign(&mut self, o: Inertia) {
        self.m += o.m;
        self.h += o.h;
        self.j += o.j;
    }
}

/// A symmetric tensor in `rot` axes: `rot · ic · rotᵀ`, the upper triangle computed and
/// mirrored (symmetric by construction, 45 multiplications instead of 54).
#[inline]
pub(crate) fn rotate_inertia(rot: &M3, ic: &M3) -> M3 {
    let a = rot * ic;
    let mut out = M3::zeros();
    for i in 0..3 {
        for j in i..3 {
            let v = a[(i, 0)] * rot[(j, 0)] + a[(i, 1)] * rot[(j, 1)] + a[(i, 2)] * rot[(j, 2)];
            out[(i, j)] = v;
            out[(j, i)] = v;
        }
    }
    out
}
