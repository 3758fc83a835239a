//! The Table 1 plant whose base also rocks: an unmodelled DOF for a truth plant.

use super::{HeaveRoll, modal_spring};
use crate::model::{ModelError, PlanarArmOnBase, SeedPaper};
use nalgebra::Matrix2;

/// An unmodelled rocking of the base in the truth plant: besides translating, the base
/// rotates about a pivot below the shoulder on a rotational spring, so the truth plant
/// has two base DOF (translation, rocking) while the controller models the translation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rocking {
    /// The rocking mode's frequency with the arm hanging (Hz); the spring is sized for it.
    pub frequency: f64,
    /// Depth of the pivot below the shoulder (m).
    pub pivot_depth: f64,
    /// The base's own rotational inertia about the pivot (kg m²).
    pub inertia: f64,
    /// Damping ratio of the rocking mode.
    pub damping_ratio: f64,
}

impl Default for Rocking {
    fn default() -> Self {
        Self {
            frequency: 4.0,
            pivot_depth: 0.1,
            inertia: 0.02,
            damping_ratio: 0.02,
        }
    }
}

impl Rocking {
    /// The plant `table1` (its links, friction included, and its base translation) with
    /// this rocking added: a rotation about a pivot `pivot_depth` below the shoulder, its
    /// spring sized so that the rocking mode (arm hanging, translation held) has the given
    /// frequency; `x_b = 0` at the static equilibrium with the arm hanging. Errors as
    /// [`PlanarArmOnBase::new`] (a rocking spring or damper that is not positive, say).
    pub fn plant(&self, table1: &SeedPaper) -> Result<PlanarArmOnBase<2, 2>, ModelError> {
        let deck = HeaveRoll {
            mass: table1.mb,
            roll_inertia: self.inertia,
            pivot_depth: self.pivot_depth,
            g: table1.g,
        };
        let links = *table1.build()?.links();
        deck.plant(links, SeedPaper::hanging(), |m_bb| {
            let omega = std::f64::consts::TAU * self.frequency;
            let (k, c) = modal_spring(m_bb[(1, 1)], omega, self.damping_ratio);
            (
                Matrix2::new(table1.kb, 0.0, 0.0, k),
                Matrix2::new(table1.base_damping(), 0.0, 0.0, c),
            )
        })
    }
}
