//! One kinematic pass over the chain: base axes, joint pivots, link centres of mass and
//! their velocity-product accelerations, and the tip frame.

use super::{BaseJoint, PlanarArmOnBase, Vec2};
use crate::model::State;
use nalgebra::Vector3;

/// A joint axis in world coordinates.
#[derive(Debug, Clone, Copy)]
pub(super) enum Axis {
    Revolute(Vec2),
    Prismatic(Vec2),
}

impl Axis {
    #[inline]
    pub(super) fn motion(self) -> Vector3<f64> {
        match self {
            Axis::Revolute(a) => Vector3::new(1.0, a.y, -a.x),
            Axis::Prismatic(e) => Vector3::new(0.0, e.x, e.y),
        }
    }

    /// Generalized force of a world wrench (moment `n` about the origin, force `f`).
    #[inline]
    pub(super) fn project(self, n: f64, f: Vec2) -> f64 {
        match self {
            Axis::Revolute(a) => n - cross(a, f),
            Axis::Prismatic(e) => e.dot(&f),
        }
    }
}

#[inline]
pub(super) fn cross(a: Vec2, b: Vec2) -> f64 {
    a.x * b.y - a.y * b.x
}

/// `ẑ × v`.
#[inline]
pub(super) fn perp(v: Vec2) -> Vec2 {
    Vec2::new(-v.y, v.x)
}

/// A moving frame: origin position, velocity and velocity-product acceleration (the
/// acceleration with all generalized accelerations zero), angle (with its cosine and sine,
/// so that a rotation costs one `sin_cos` however many points are placed) and angular
/// velocity.
#[derive(Debug, Clone, Copy)]
pub(super) struct Frame {
    pub(super) o: Vec2,
    pub(super) v: Vec2,
    pub(super) a: Vec2,
    pub(super) phi: f64,
    pub(super) cos: f64,
    pub(super) sin: f64,
    pub(super) omega: f64,
}

impl Frame {
    pub(super) const WORLD: Frame = Frame {
        o: Vec2::new(0.0, 0.0),
        v: Vec2::new(0.0, 0.0),
        a: Vec2::new(0.0, 0.0),
        phi: 0.0,
        cos: 1.0,
        sin: 0.0,
        omega: 0.0,
    };

    /// Turn the frame by `dphi` at additional rate `domega` about its origin.
    #[inline]
    pub(super) fn turned(&self, dphi: f64, domega: f64) -> Frame {
        let phi = self.phi + dphi;
        let (sin, cos) = phi.sin_cos();
        Frame {
            phi,
            cos,
            sin,
            omega: self.omega + domega,
            ..*self
        }
    }

    /// A local vector expressed in world axes.
    #[inline]
    pub(super) fn world_axes(&self, local: Vec2) -> Vec2 {
        Vec2::new(
            self.cos * local.x - self.sin * local.y,
            self.sin * local.x + self.cos * local.y,
        )
    }

    /// Position, velocity and velocity-product acceleration of a point fixed in the frame.
    #[inline]
    pub(super) fn point(&self, local: Vec2) -> (Vec2, Vec2, Vec2) {
        let r = self.world_axes(local);
        (
            self.o + r,
            self.v + perp(r) * self.omega,
            self.a - r * (self.omega * self.omega),
        )
    }

    #[inline]
    pub(super) fn shifted(&self, local: Vec2) -> Frame {
        let (o, v, a) = self.point(local);
        Frame { o, v, a, ..*self }
    }
}

/// Everything one kinematic pass gives.
pub(super) struct Kinematics<const N: usize, const P: usize> {
    pub(super) base_axes: [Axis; P],
    pub(super) pivots: [Vec2; N],
    pub(super) coms: [Vec2; N],
    pub(super) com_acc: [Vec2; N],
    pub(super) tip: Frame,
}

impl<const N: usize, const P: usize> PlanarArmOnBase<N, P> {
    pub(super) fn kinematics(&self, s: &State<N, P>) -> Kinematics<N, P> {
        let mut f = Frame::WORLD;
        let mut base_axes = [Axis::Prismatic(Vec2::zeros()); P];
        for (j, joint) in self.base.joints.iter().enumerate() {
            let (x, xd) = (s.xb[j], s.xbd[j]);
            match *joint {
                BaseJoint::Translation { direction } => {
                    let e = f.world_axes(direction);
                    base_axes[j] = Axis::Prismatic(e);
                    let (o, v, a) = f.point(direction * x);
                    // Sliding along a rotating axis adds the Coriolis term 2 ω ẑ×(e ẋ).
                    f.o = o;
                    f.v = v + e * xd;
                    f.a = a + perp(e) * (2.0 * f.omega * xd);
                }
                BaseJoint::Rotation { pivot } => {
                    let p = f.shifted(pivot);
                    base_axes[j] = Axis::Revolute(p.o);
                    f = p.turned(x, xd).shifted(-pivot);
                }
            }
        }
        let mut f = f.shifted(self.base.mount);
        let mut pivots = [Vec2::zeros(); N];
        let mut coms = [Vec2::zeros(); N];
        let mut com_acc = [Vec2::zeros(); N];
        for (i, link) in self.links.iter().enumerate() {
            f = f.turned(s.q[i], s.qd[i]);
            pivots[i] = f.o;
            let (c, _, a) = f.point(Vec2::new(link.com, 0.0));
            coms[i] = c;
            com_acc[i] = a;
            f = f.shifted(Vec2::new(link.length, 0.0));
        }
        Kinematics {
            base_axes,
            pivots,
            coms,
            com_acc,
            tip: f,
        }
    }
}
