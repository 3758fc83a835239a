//! A 3-link arm on a deck that heaves and rolls.

use super::{HeaveRoll, modal_spring};
use crate::model::{Link, ModelError, PlanarArmOnBase};
use nalgebra::{Matrix2, Vector2, Vector3};

/// A 3-link arm of uniform rods (0.4 m and 3 kg, 0.3 m and 2 kg, 0.2 m and 1 kg) on a deck
/// that heaves and rolls about a pivot 0.1 m below the shoulder. Each deck spring and damper
/// is sized for its DOF's frequency and damping ratio with the other DOF held and the arm
/// locked at [`start`](Self::start). The defaults are a 20 kg deck (2 kg m² in roll) heaving
/// at 2 Hz and rolling at 1.5 Hz, 2% damping each.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DeckArm {
    /// The deck's own mass (kg).
    pub mass: f64,
    /// The deck's own rotational inertia about the roll pivot (kg m²).
    pub roll_inertia: f64,
    /// The heave frequency, roll held and the arm locked at the start posture (Hz).
    pub heave_frequency: f64,
    /// The roll frequency, heave held and the arm locked at the start posture (Hz).
    pub roll_frequency: f64,
    /// Damping ratio of both deck DOF, sized the same way.
    pub damping_ratio: f64,
}

impl Default for DeckArm {
    fn default() -> Self {
        Self {
            mass: 20.0,
            roll_inertia: 2.0,
            heave_frequency: 2.0,
            roll_frequency: 1.5,
            damping_ratio: 0.02,
        }
    }
}

impl DeckArm {
    /// The arm's start posture (rad), at which the deck's modes are sized and `x_b = 0`
    /// is the static equilibrium.
    pub fn start() -> Vector3<f64> {
        Vector3::new(0.6, -0.9, 0.5)
    }

    /// The plant, `x_b = [heave (m), roll (rad)]` (errors as [`PlanarArmOnBase::new`],
    /// naming a bad parameter).
    pub fn build(&self) -> Result<PlanarArmOnBase<3, 2>, ModelError> {
        let links = [
            Link::uniform_rod(0.4, 3.0),
            Link::uniform_rod(0.3, 2.0),
            Link::uniform_rod(0.2, 1.0),
        ];
        let deck = HeaveRoll {
            mass: self.mass,
            roll_inertia: self.roll_inertia,
            pivot_depth: 0.1,
            g: 9.81,
        };
        deck.plant(links, Self::start(), |m_bb| {
            let tau = std::f64::consts::TAU;
            let zeta = self.damping_ratio;
            let heave = modal_spring(m_bb[(0, 0)], tau * self.heave_frequency, zeta);
            let roll = modal_spring(m_bb[(1, 1)], tau * self.roll_frequency, zeta);
            (
                Matrix2::from_diagonal(&Vector2::new(heave.0, roll.0)),
                Matrix2::from_diagonal(&Vector2::new(heave.1, roll.1)),
            )
        })
    }
}
