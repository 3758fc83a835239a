//! The redundant (3-link) variant of the Table 1 arm.
//!
//! Links 1 and 2 are Table 1's point masses (`m₁ = 0.3872 kg` at `a₁ = 0.155 m`,
//! `m₂ = 0.1194 kg` at `a₂ = 0.145 m`), a third link of `a₃ = 0.10 m` carries a `0.05 kg`
//! point mass at its end, on Table 1's base (`M_b = 3.027 kg`, `K_b = 800 N/m`, vertical,
//! 2% damping with the whole arm's mass on it). The reach is `0.40 m`, so the paper's 30 cm
//! circle lies inside it and a tip held on it leaves the arm one direction of self-motion.

use crate::error::{ParameterError, check};
use crate::model::{
    BaseJoint, BaseOrigin, Link, ModelError, PlanarArmOnBase, PlanarBase, SeedPaper,
};
use nalgebra::{SMatrix, SVector, Vector2, Vector3};

/// The 3-link arm's parameters: Table 1's (links 1 and 2, base) and the third link.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RedundantArm {
    /// Table 1 (links 1 and 2, the base, gravity, base damping ratio).
    pub table1: SeedPaper,
    /// Link 3 length `a₃` (m).
    pub a3: f64,
    /// Link 3 point mass `m₃` (kg).
    pub m3: f64,
}

impl Default for RedundantArm {
    fn default() -> Self {
        Self {
            table1: SeedPaper::default(),
            a3: 0.10,
            m3: 0.05,
        }
    }
}

/// One posture along a tip's self-motion.
#[derive(Debug, Clone, Copy, PartialEq)]
struct SelfMotionPoint {
    /// The joint angles.
    q: Vector3<f64>,
    /// Height of the arm's centre of mass above the shoulder (m).
    com_height: f64,
}

impl RedundantArm {
    /// The arm hanging straight down.
    pub fn hanging() -> Vector3<f64> {
        Vector3::new(-std::f64::consts::FRAC_PI_2, 0.0, 0.0)
    }

    /// The arm's mass `m₁ + m₂ + m₃` (kg).
    fn arm_mass(&self) -> f64 {
        self.table1.m1 + self.table1.m2 + self.m3
    }

    /// The reach `a₁ + a₂ + a₃` (m).
    pub fn reach(&self) -> f64 {
        self.table1.a1 + self.table1.a2 + self.a3
    }

    /// `C_b = 2ζ√(K_b (M_b + m₁ + m₂ + m₃))` (N s/m).
    pub fn base_damping(&self) -> f64 {
        let p = &self.table1;
        2.0 * p.damping_ratio * (p.kb * (p.mb + self.arm_mass())).sqrt()
    }

    fn links(&self) -> [Link; 3] {
        let p = &self.table1;
        [
            Link::point_mass(p.a1, p.m1),
            Link::point_mass(p.a2, p.m2),
            Link::point_mass(self.a3, self.m3),
        ]
    }

    /// The plant, `x_b = 0` at the static equilibrium (errors as [`PlanarArmOnBase::new`],
    /// naming a bad parameter).
    pub fn build(&self) -> Result<PlanarArmOnBase<3, 1>, ModelError> {
        self.build_with_links(self.links())
    }

    /// The plant with the same friction on every joint ([`Link::with_friction`]).
    pub fn build_with_friction(
        &self,
        viscous: f64,
        coulomb: f64,
        sharpness: f64,
    ) -> Result<PlanarArmOnBase<3, 1>, ModelError> {
        self.build_with_links(
            self.links()
                .map(|l| l.with_friction(viscous, coulomb, sharpness)),
        )
    }

    fn build_with_links(&self, links: [Link; 3]) -> Result<PlanarArmOnBase<3, 1>, ModelError> {
        let p = &self.table1;
        let base = PlanarBase {
            joints: [BaseJoint::Translation {
                direction: Vector2::new(0.0, 1.0),
            }],
            inertia: SMatrix::<f64, 1, 1>::new(p.mb),
            damping: SMatrix::<f64, 1, 1>::new(self.base_damping()),
            stiffness: SMatrix::<f64, 1, 1>::new(p.kb),
            own_weight: SVector::<f64, 1>::new(p.mb * p.g),
            mount: Vector2::zeros(),
        };
        PlanarArmOnBase::new(links, base, Vector2::new(0.0, -p.g))?
            .with_origin(BaseOrigin::StaticEquilibrium { q: Self::hanging() })
    }

    /// The self-motion that keeps the tip at `tip` (m, from the shoulder, base at rest),
    /// sampled at `samples` angles of link 3 over a full turn, on the elbow branch of sign
    /// `elbow` (`q₂ ≥ 0` for `+1`). Angles with the wrist out of links 1–2's reach are left
    /// out. Allocates (design time).
    fn self_motion(&self, tip: Vector2<f64>, elbow: f64, samples: usize) -> Vec<SelfMotionPoint> {
        let p = &self.table1;
        let (a1, a2, a3) = (p.a1, p.a2, self.a3);
        let m = self.arm_mass();
        (0..samples)
            .filter_map(|k| {
                let phi3 =
                    -std::f64::consts::PI + std::f64::consts::TAU * k as f64 / samples as f64;
                let w = tip - a3 * Vector2::new(phi3.cos(), phi3.sin());
                let c2 = (w.norm_squared() - a1 * a1 - a2 * a2) / (2.0 * a1 * a2);
                if !(-1.0..=1.0).contains(&c2) {
                    return None;
                }
                let q2 = elbow.signum() * c2.acos();
                let q1 = w.y.atan2(w.x) - (a2 * q2.sin()).atan2(a1 + a2 * q2.cos());
                let q3 = phi3 - q1 - q2;
                let y1 = a1 * q1.sin();
                let y2 = y1 + a2 * (q1 + q2).sin();
                let com_height = (p.m1 * y1 + p.m2 * y2 + self.m3 * tip.y) / m;
                Some(SelfMotionPoint {
                    q: Vector3::new(q1, q2, q3),
                    com_height,
                })
            })
            .collect()
    }

    /// The posture that holds the tip at `tip` with the arm's vertical centre of mass
    /// mid-way between its lowest and highest along the self-motion (elbow branch `elbow`),
    /// and that range `(lowest, highest)` (m). Errors if `tip` is out of reach or not
    /// finite.
    pub fn mid_range_posture(
        &self,
        tip: Vector2<f64>,
        elbow: f64,
    ) -> Result<(Vector3<f64>, (f64, f64)), ParameterError> {
        check::finite("RedundantArm::mid_range_posture tip x (m)", tip.x)?;
        check::finite("RedundantArm::mid_range_posture tip y (m)", tip.y)?;
        let points = self.self_motion(tip, elbow, 7200);
        if points.is_empty() {
            return Err(ParameterError {
                name: "RedundantArm::mid_range_posture tip distance (m)",
                value: tip.norm(),
                expected: "within the arm's reach",
            });
        }
        let lo = points
            .iter()
            .map(|p| p.com_height)
            .fold(f64::INFINITY, f64::min);
        let hi = points
            .iter()
            .map(|p| p.com_height)
            .fold(f64::NEG_INFINITY, f64::max);
        let mid = 0.5 * (lo + hi);
        let best = points
            .iter()
            .min_by(|a, b| {
                (a.com_height - mid)
                    .abs()
                    .total_cmp(&(b.com_height - mid).abs())
            })
            .map(|p| p.q)
            .unwrap_or_else(Vector3::zeros);
        Ok((best, (lo, hi)))
    }
}
