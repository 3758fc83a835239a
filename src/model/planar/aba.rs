//! Forward dynamics by the articulated-body algorithm (the block elimination on the mass
//! blocks, its reference, is the trait's).

use super::PlanarArmOnBase;
use super::crba::Composite;
use super::kinematics::Axis;
use crate::linalg::ldlt;
use crate::model::{Accelerations, State};
use nalgebra::{SMatrix, SVector, Vector3};

/// The planar motion cross product `v × m` (motion vectors `[ω, v_O]`).
#[inline]
pub(super) fn cross_motion(v: &Vector3<f64>, m: &Vector3<f64>) -> Vector3<f64> {
    Vector3::new(0.0, m.x * v.z - v.x * m.z, v.x * m.y - m.x * v.y)
}

/// The planar force cross product `v ×* f` (force vectors `[n_O, f]`).
#[inline]
pub(super) fn cross_force(v: &Vector3<f64>, f: &Vector3<f64>) -> Vector3<f64> {
    Vector3::new(v.y * f.z - v.z * f.y, -v.x * f.z, v.x * f.y)
}

impl Composite {
    /// The planar spatial inertia as a matrix (what [`apply`](Self::apply) multiplies by).
    #[inline]
    pub(super) fn matrix(&self) -> nalgebra::Matrix3<f64> {
        nalgebra::Matrix3::new(
            self.j, -self.h.y, self.h.x, -self.h.y, self.m, 0.0, self.h.x, 0.0, self.m,
        )
    }
}

impl<const N: usize, const P: usize> PlanarArmOnBase<N, P> {
    /// The articulated-body algorithm over the arm, in world-frame planar spatial algebra,
    /// then the `P` base rows: the arm seen through its first joint is one articulated
    /// inertia `I^a` and bias `p^a` on the base's last frame, so the base accelerations solve
    /// `(M_b + J_bᵀ I^a J_b) ẍ_b = f_d − C_b ẋ_b − K_b (x_b − x_rest) − g_b,own
    /// − J_bᵀ (I^a (c_B + a_g) + p^a)`, with `J_b` the base axes' motion vectors and `c_B`
    /// the base chain's velocity-product acceleration. `O(N + P³)`.
    pub(super) fn articulated(
        &self,
        s: &State<N, P>,
        tau: &SVector<f64, N>,
        f_d: &SVector<f64, P>,
    ) -> Accelerations<N, P> {
        let nan = Accelerations {
            qdd: SVector::repeat(f64::NAN),
            xbdd: SVector::repeat(f64::NAN),
        };
        let k = self.kinematics(s);
        let jb = SMatrix::<f64, 3, P>::from_fn(|r, j| k.base_axes[j].motion()[r]);
        let mut v = Vector3::zeros();
        let mut c_base = Vector3::zeros();
        for j in 0..P {
            let sq = jb.column(j) * s.xbd[j];
            c_base += cross_motion(&v, &sq);
            v += sq;
        }
        let mut axes = [Vector3::zeros(); N];
        let mut c = [Vector3::zeros(); N];
        let mut ia = [nalgebra::Matrix3::zeros(); N];
        let mut pa = [Vector3::zeros(); N];
        for (i, link) in self.links.iter().enumerate() {
            axes[i] = Axis::Revolute(k.pivots[i]).motion();
            let sq = axes[i] * s.qd[i];
            c[i] = cross_motion(&v, &sq);
            v += sq;
            let com = k.coms[i];
            let body = Composite {
                m: link.mass,
                h: com * link.mass,
                j: link.inertia + link.mass * com.norm_squared(),
            };
            ia[i] = body.matrix();
            pa[i] = cross_force(&v, &body.apply(&v));
        }
        let mut u_vec = [Vector3::zeros(); N];
        let mut inv_d = [0.0; N];
        let mut u = [0.0; N];
        let (mut ia_root, mut pa_root) = (nalgebra::Matrix3::zeros(), Vector3::zeros());
        for i in (0..N).rev() {
            let ui = ia[i] * axes[i];
            let d = axes[i].dot(&ui);
            if d.is_nan() || d <= 0.0 {
                return nan;
            }
            inv_d[i] = 1.0 / d;
            u[i] = tau[i] - self.links[i].friction(s.qd[i]) - axes[i].dot(&pa[i]);
            u_vec[i] = ui;
            let ia_a = ia[i] - ui * ui.transpose() * inv_d[i];
            let pa_a = pa[i] + ia_a * c[i] + ui * (u[i] * inv_d[i]);
            if i > 0 {
                ia[i - 1] += ia_a;
                pa[i - 1] += pa_a;
            } else {
                (ia_root, pa_root) = (ia_a, pa_a);
            }
        }
        let a_g = Vector3::new(0.0, -self.gravity.x, -self.gravity.y);
        let lhs = self.base.inertia + jb.transpose() * ia_root * jb;
        let (damping, stiffness) = self.springs.forces(&s.xb, &s.xbd);
        let rhs = f_d
            - damping
            - stiffness
            - self.base.own_weight
            - jb.transpose() * (ia_root * (c_base + a_g) + pa_root);
        let Some(f) = ldlt(&lhs) else {
            return nan;
        };
        let xbdd = f.solve(&rhs);
        let mut a = jb * xbdd + c_base + a_g;
        let mut qdd = SVector::<f64, N>::zeros();
        for i in 0..N {
            let ai = a + c[i];
            qdd[i] = inv_d[i] * (u[i] - u_vec[i].dot(&ai));
            a = ai + axes[i] * qdd[i];
        }
        Accelerations { qdd, xbdd }
    }
}
