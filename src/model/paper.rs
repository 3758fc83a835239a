//! The seed paper's plant: a two-link planar elbow arm on a one-DOF vertical base
//! (Fig. 2, Table 1, Appendix A).
//!
//! # Where the crate differs from the printed Appendix A
//!
//! The general model ([`PlanarArmOnBase`]) is derived independently; its terms for this
//! plant agree with Appendix A except at these misprints. The corrected closed form is
//! [`AppendixA`](super::AppendixA) ([`SeedPaper::closed_form`]), held term by term to the
//! general model in `tests/suite/model/dynamics.rs`:
//!
//! 1. `K₂` prints `2a₁a₂(θ̇₁ + θ̇₁θ̇₂)cos θ₂`; the correct term is `2a₁a₂(θ̇₁² + θ̇₁θ̇₂)cos θ₂`
//!    (`M_r` as printed is consistent with the correct form).
//! 2. `C_b/r` prints `[−(m₁+m₂)a₁ẋ_bθ̇₁ sin θ₁, 0]ᵀ`. That is only the `d/dt(∂T/∂θ̇)` half:
//!    `−∂T/∂θ` contributes the same term with the opposite sign, and for a translating base
//!    `C_b/r = 0` exactly (the base acceleration enters the arm rows only through `M_rb ẍ_b`).
//! 3. `C_br` prints the gravity term as `(m₁+m₂) g x_b`; `∂P/∂x_b` gives `(m₁+m₂) g`,
//!    without `x_b`. The base's own weight `M_b g` is missing from the potential energy; it is
//!    included here ([`PlanarBase::own_weight`]) and cancels under
//!    [`BaseOrigin::StaticEquilibrium`], the default, which is the paper's "deflection from its
//!    equilibrium point" (eq. 1).
//! 4. The Lagrange equation is labelled (5), clashing with eq. (5) of section 3.1, and uses
//!    `K_b` both for the base's kinetic energy and its stiffness; its right side needs the
//!    base damping `−C_b ẋ_b` and excitation `f_d` as generalized forces on the base row.
//! 5. Table 1 labels two rows `m₂` and two `a₂`: the values are `m₁ = 0.3872 kg`,
//!    `m₂ = 0.1194 kg`, `a₁ = 0.155 m`, `a₂ = 0.145 m`.
//!
//! The paper gives no `C_b`; the crate uses a light damping ratio of 2% of critical for the
//! base with the arm's mass on it (a parameter, [`SeedPaper::damping_ratio`]).

use super::{BaseJoint, BaseOrigin, Link, PlanarArmOnBase, PlanarBase};
use crate::model::ModelError;
use nalgebra::{SMatrix, SVector, Vector2};

/// Parameters of the seed paper's plant, with Table 1's values as defaults.
///
/// Joint angles follow Appendix A: `θ₁` from the horizontal, gravity along `−y`, the base
/// translating along `+y`; the arm hangs at `q = (−π/2, 0)`.
///
/// ```
/// use basedamp::model::SeedPaper;
/// let plant = SeedPaper { damping_ratio: 0.05, ..SeedPaper::default() }.build().unwrap();
/// assert_eq!(plant.links().len(), 2);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SeedPaper {
    /// Link 1 point mass `m₁` (kg).
    pub m1: f64,
    /// Link 2 point mass `m₂` (kg).
    pub m2: f64,
    /// Link 1 length `a₁` (m).
    pub a1: f64,
    /// Link 2 length `a₂` (m).
    pub a2: f64,
    /// Base mass `M_b` (kg).
    pub mb: f64,
    /// Base stiffness `K_b` (N/m) (four 200 N/m springs).
    pub kb: f64,
    /// Base damping as a fraction of critical, `C_b = 2ζ√(K_b (M_b + m₁ + m₂))`.
    pub damping_ratio: f64,
    /// Gravitational acceleration (m/s²).
    pub g: f64,
    /// Whether `x_b = 0` is the static equilibrium (default) or the unstretched spring.
    pub static_equilibrium_origin: bool,
    /// Joint friction, the same on both joints (Table 1 has none): viscous `F_v`
    /// (N m s/rad), dynamic level `F_d` (N m) and the sharpness of its smooth sign
    /// (s/rad), as [`Link::with_friction`] defines them.
    pub friction: (f64, f64, f64),
}

impl Default for SeedPaper {
    fn default() -> Self {
        Self {
            m1: 0.3872,
            m2: 0.1194,
            a1: 0.155,
            a2: 0.145,
            mb: 3.027,
            kb: 800.0,
            damping_ratio: 0.02,
            g: 9.81,
            static_equilibrium_origin: true,
            friction: (0.0, 0.0, 100.0),
        }
    }
}

impl SeedPaper {
    /// The posture with the arm hanging straight down.
    pub fn hanging() -> SVector<f64, 2> {
        SVector::<f64, 2>::new(-std::f64::consts::FRAC_PI_2, 0.0)
    }

    /// The base damping `C_b` these parameters give (N s/m).
    pub fn base_damping(&self) -> f64 {
        2.0 * self.damping_ratio * (self.kb * (self.mb + self.m1 + self.m2)).sqrt()
    }

    /// Build the plant (errors as [`PlanarArmOnBase::new`]).
    pub fn build(&self) -> Result<PlanarArmOnBase<2, 1>, ModelError> {
        let base = PlanarBase {
            joints: [BaseJoint::Translation {
                direction: Vector2::new(0.0, 1.0),
            }],
            inertia: SMatrix::<f64, 1, 1>::new(self.mb),
            damping: SMatrix::<f64, 1, 1>::new(self.base_damping()),
            stiffness: SMatrix::<f64, 1, 1>::new(self.kb),
            own_weight: SVector::<f64, 1>::new(self.mb * self.g),
            mount: Vector2::zeros(),
        };
        let (viscous, coulomb, sharpness) = self.friction;
        let links = [
            Link::point_mass(self.a1, self.m1).with_friction(viscous, coulomb, sharpness),
            Link::point_mass(self.a2, self.m2).with_friction(viscous, coulomb, sharpness),
        ];
        let plant = PlanarArmOnBase::new(links, base, Vector2::new(0.0, -self.g))?;
        let origin = if self.static_equilibrium_origin {
            BaseOrigin::StaticEquilibrium { q: Self::hanging() }
        } else {
            BaseOrigin::UnstretchedSpring
        };
        plant.with_origin(origin)
    }
}
