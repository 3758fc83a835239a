//! Plants ready to simulate, beside the paper's own ([`SeedPaper`](crate::model::SeedPaper)):
//! the redundant (3-link) Table 1 arm, the Table 1 plant whose base also rocks, and a
//! 3-link arm on a deck that heaves and rolls. The examples and the tests build them from
//! here, so that a plant they share is defined once.

mod deck;
mod redundant;
mod rocking;

pub use deck::DeckArm;
pub use redundant::RedundantArm;
pub use rocking::Rocking;

use crate::model::{
    BaseJoint, BaseManipulator, BaseOrigin, Link, ModelError, PlanarArmOnBase, PlanarBase,
};
use nalgebra::{Matrix2, SVector, Vector2};

/// The inertia, gravity and pivot of a base that heaves (translates vertically) and rolls
/// (rotates about a pivot below the shoulder): base coordinates `x_b = [heave, roll]`.
struct HeaveRoll {
    /// The base's own mass (kg).
    mass: f64,
    /// The base's own rotational inertia about the pivot (kg m²).
    roll_inertia: f64,
    /// Depth of the roll pivot below the shoulder (m).
    pivot_depth: f64,
    /// Gravitational acceleration (m/s²).
    g: f64,
}

impl HeaveRoll {
    fn base(&self, stiffness: Matrix2<f64>, damping: Matrix2<f64>) -> PlanarBase<2> {
        PlanarBase {
            joints: [
                BaseJoint::Translation {
                    direction: Vector2::new(0.0, 1.0),
                },
                BaseJoint::Rotation {
                    pivot: Vector2::new(0.0, -self.pivot_depth),
                },
            ],
            inertia: Matrix2::new(self.mass, 0.0, 0.0, self.roll_inertia),
            damping,
            stiffness,
            own_weight: SVector::<f64, 2>::new(self.mass * self.g, 0.0),
            mount: Vector2::zeros(),
        }
    }

    /// The arm `links` on this base, with the springs and dampers that `springs` sizes from
    /// the base's inertia with the arm at `posture` (`M_bb`, arm included), and `x_b = 0` at
    /// the static equilibrium in that posture.
    fn plant<const N: usize>(
        &self,
        links: [Link; N],
        posture: SVector<f64, N>,
        springs: impl FnOnce(&Matrix2<f64>) -> (Matrix2<f64>, Matrix2<f64>),
    ) -> Result<PlanarArmOnBase<N, 2>, ModelError> {
        let gravity = Vector2::new(0.0, -self.g);
        let probe = PlanarArmOnBase::new(
            links,
            self.base(Matrix2::identity(), Matrix2::zeros()),
            gravity,
        )?;
        let m_bb = probe.mass_blocks(&posture, &SVector::zeros()).m_bb;
        let (stiffness, damping) = springs(&m_bb);
        PlanarArmOnBase::new(links, self.base(stiffness, damping), gravity)?
            .with_origin(BaseOrigin::StaticEquilibrium { q: posture })
    }
}

/// The spring `k = ω² m` and damper `c = 2ζω m` that give a DOF of inertia `m` the natural
/// frequency `ω` (rad/s) and damping ratio `ζ`.
fn modal_spring(inertia: f64, omega: f64, damping_ratio: f64) -> (f64, f64) {
    (
        omega * omega * inertia,
        2.0 * damping_ratio * omega * inertia,
    )
}
