//! The plant: an arm of `N` joints on a base of `P` spring–damper DOF (eqs. 1–4, Appendix A).
//!
//! Generalized coordinates are ordered as in the paper, `X = [q; x_b]`: the `N` joint angles
//! first, then the `P` base coordinates. The equations of motion are eq. (4),
//!
//! ```text
//! [ M_r     M_rb ] [ q̈  ]   [ C_r + C_b/r               ]   [ τ   ]
//! [ M_rbᵀ   M_bb ] [ ẍ_b] + [ C_b ẋ_b + C_br + K_b x_b  ] = [ f_d ]
//! ```
//!
//! with `M_bb = M_b + M_b/r`. The [`BaseManipulator`] trait is the interface the rest of the
//! crate (inverse dynamics, singular perturbation, controllers) uses: it knows nothing about
//! planar kinematics, so a spatial chain can provide the same terms.
//! [`PlanarArmOnBase`] is the planar implementation and [`SeedPaper`] builds the paper's plant,
//! as a general chain or in the closed form of Appendix A ([`AppendixA`]).

mod appendix;
mod error;
mod limits;
mod mass;
mod mount;
mod paper;
mod planar;
pub mod spatial;
mod spring;
mod support;
mod tip;
mod validate;

pub use appendix::AppendixA;
pub(crate) use appendix::PostureTrig;
pub use error::{DynamicsError, ModelError};
pub use limits::JointLimits;
pub use mass::{MassBlocks, MassFactor};
pub use mount::MountLoad;
pub use paper::SeedPaper;
pub use planar::{BaseJoint, Link, PlanarArmOnBase, PlanarBase, TipMotion};
pub use spring::{BaseOrigin, SpringBase};
pub use support::{
    AtRest, Mounting, SupportMotion, SupportState, rigid_forward_dynamics, rigid_inverse_dynamics,
};
pub use tip::{TipFrame, TipFrameKinematics, TipJacobians, twist};

use nalgebra::{SMatrix, SVector, Vector3};

/// The state `(q, x_b, q̇, ẋ_b)` of the arm on its base.
///
/// The same struct holds a time derivative `(q̇, ẋ_b, q̈, ẍ_b)` during integration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct State<const N: usize, const P: usize> {
    /// Joint angles `q` (rad).
    pub q: SVector<f64, N>,
    /// Base coordinates `x_b` (m or rad).
    pub xb: SVector<f64, P>,
    /// Joint rates `q̇` (rad/s).
    pub qd: SVector<f64, N>,
    /// Base rates `ẋ_b`.
    pub xbd: SVector<f64, P>,
}

impl<const N: usize, const P: usize> State<N, P> {
    /// A state at rest at joint angles `q` and base coordinates `xb`.
    pub fn at_rest(q: SVector<f64, N>, xb: SVector<f64, P>) -> Self {
        Self {
            q,
            xb,
            qd: SVector::zeros(),
            xbd: SVector::zeros(),
        }
    }

    /// The all-zero state.
    pub fn zeros() -> Self {
        Self::at_rest(SVector::zeros(), SVector::zeros())
    }

    /// `Ok` if every component is finite, else the first that is not.
    pub fn check(&self) -> Result<(), DynamicsError> {
        DynamicsError::check_finite("joint angle q", self.q.iter())?;
        DynamicsError::check_finite("joint rate q̇", self.qd.iter())?;
        DynamicsError::check_finite("base coordinate x_b", self.xb.iter())?;
        DynamicsError::check_finite("base rate ẋ_b", self.xbd.iter())
    }
}

impl<const N: usize, const P: usize> Default for State<N, P> {
    fn default() -> Self {
        Self::zeros()
    }
}

/// The terms on the arm rows of eq. (4): `C_r + C_b/r` split as eqs. (2)–(4) split them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArmBias<const N: usize> {
    /// `V(q, q̇)`: Coriolis and centripetal torques with the base at rest.
    pub coriolis: SVector<f64, N>,
    /// `C_b/r`: the velocity-product torques that involve the base rates `ẋ_b`.
    pub coupling: SVector<f64, N>,
    /// `G(q)`: gravity torques.
    pub gravity: SVector<f64, N>,
    /// `F_v q̇ + F_d(q̇)`: viscous and smooth dynamic (Coulomb-like) friction.
    pub friction: SVector<f64, N>,
}

impl<const N: usize> ArmBias<N> {
    /// `C_r + C_b/r`, the whole arm-row bias.
    pub fn total(&self) -> SVector<f64, N> {
        self.coriolis + self.coupling + self.gravity + self.friction
    }
}

/// The terms on the base rows of eq. (4).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BaseBias<const P: usize> {
    /// Velocity-product forces of the arm on the base (part of `C_br`).
    pub coupling: SVector<f64, P>,
    /// `C_b ẋ_b`.
    pub damping: SVector<f64, P>,
    /// The spring force `K_b (x_b − x_rest)`, with `x_rest` the spring's rest position in
    /// the chosen [`BaseOrigin`] convention (zero for [`BaseOrigin::UnstretchedSpring`]).
    pub stiffness: SVector<f64, P>,
    /// Gravity on the base coordinates: the arm's weight and the base's own (part of `C_br`).
    pub gravity: SVector<f64, P>,
}

impl<const P: usize> BaseBias<P> {
    /// The whole base-row bias `C_b ẋ_b + C_br + K_b (x_b − x_rest)`.
    pub fn total(&self) -> SVector<f64, P> {
        self.coupling + self.damping + self.stiffness + self.gravity
    }
}

/// The bias (everything but `M Ẍ`) on both row blocks of eq. (4).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bias<const N: usize, const P: usize> {
    /// Arm rows.
    pub arm: ArmBias<N>,
    /// Base rows.
    pub base: BaseBias<P>,
}

/// Everything the hot paths need at one state: the mass blocks, the whole arm-row bias
/// `C_r + C_b/r` and the split base-row bias.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Terms<const N: usize, const P: usize> {
    /// The mass matrix blocks.
    pub mass: MassBlocks<N, P>,
    /// `C_r + C_b/r` (Coriolis, centripetal, coupling, gravity and friction).
    pub arm: SVector<f64, N>,
    /// The base-row terms.
    pub base: BaseBias<P>,
}

/// Generalized accelerations `(q̈, ẍ_b)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Accelerations<const N: usize, const P: usize> {
    /// Joint accelerations.
    pub qdd: SVector<f64, N>,
    /// Base accelerations.
    pub xbdd: SVector<f64, P>,
}

/// Position and velocity of the arm's tip, which the experiments' task-space metrics read.
pub trait TipKinematics<const N: usize, const P: usize> {
    /// The tip's world position and velocity at `state` (base motion included).
    fn tip(&self, state: &State<N, P>) -> TipMotion;
}

/// The tip's world position in three dimensions (base motion included): what the test-bed
/// loop records. Planar models have it through [`TipKinematics`], in their plane (`z = 0`).
pub trait TipPosition<const N: usize, const P: usize> {
    /// The tip's world position (m).
    fn tip_position(&self, state: &State<N, P>) -> Vector3<f64>;
}

impl<T: TipKinematics<N, P> + ?Sized, const N: usize, const P: usize> TipPosition<N, P> for T {
    fn tip_position(&self, state: &State<N, P>) -> Vector3<f64> {
        let p = self.tip(state).position;
        Vector3::new(p.x, p.y, 0.0)
    }
}

impl<T: TipKinematics<N, P> + ?Sized, const N: usize, const P: usize> TipKinematics<N, P> for &T {
    fn tip(&self, state: &State<N, P>) -> TipMotion {
        (**self).tip(state)
    }
}

/// The dynamics terms of an arm of `N` joints on a base of `P` spring–damper DOF (eq. 4).
///
/// Implementors provide the mass blocks, the split bias and the base spring data; the
/// provided methods build forward dynamics and energy on them. All evaluations return
/// stack values and allocate nothing.
pub trait BaseManipulator<const N: usize, const P: usize> {
    /// The blocks `M_r`, `M_rb`, `M_bb = M_b + M_b/r` of the mass matrix at `(q, x_b)`.
    fn mass_blocks(&self, q: &SVector<f64, N>, xb: &SVector<f64, P>) -> MassBlocks<N, P>;

    /// The bias terms of eq. (4) at a state.
    fn bias(&self, state: &State<N, P>) -> Bias<N, P>;

    /// The base's springs and dampers (eq. 1), validated, with `K_b` factored.
    fn spring_base(&self) -> &SpringBase<P>;

    /// The base stiffness `K_b` (symmetric positive definite).
    fn base_stiffness(&self) -> &SMatrix<f64, P, P> {
        self.spring_base().stiffness()
    }

    /// The base damping `C_b` (symmetric positive semidefinite).
    fn base_damping(&self) -> &SMatrix<f64, P, P> {
        self.spring_base().damping()
    }

    /// The base compliance `K_b⁻¹`.
    fn base_compliance(&self) -> SMatrix<f64, P, P> {
        *self.spring_base().compliance()
    }

    /// Gravitational plus elastic potential energy at `(q, x_b)`.
    fn potential_energy(&self, q: &SVector<f64, N>, xb: &SVector<f64, P>) -> f64;

    /// The mass blocks and the bias at once, with the arm-row bias as one total. The
    /// default calls [`mass_blocks`](Self::mass_blocks) and [`bias`](Self::bias);
    /// implementations override it to share their kinematics.
    fn terms(&self, state: &State<N, P>) -> Terms<N, P> {
        let bias = self.bias(state);
        Terms {
            mass: self.mass_blocks(&state.q, &state.xb),
            arm: bias.arm.total(),
            base: bias.base,
        }
    }

    /// Whether every base DOF is a translation, so that the mass matrix and all the
    /// velocity and gravity terms are independent of `x_b` and `ẋ_b`. Controllers then
    /// evaluate the slow-manifold terms (at `x_b = ẋ_b = 0`) from the terms at the actual
    /// state, exactly. Defaults to `false` (always correct, just slower).
    fn base_translational(&self) -> bool {
        false
    }

    /// Kinetic energy `½ Ẋᵀ M Ẋ`.
    fn kinetic_energy(&self, state: &State<N, P>) -> f64 {
        let m = self.mass_blocks(&state.q, &state.xb);
        0.5 * (state.qd.dot(&(m.m_r * state.qd))
            + 2.0 * state.qd.dot(&(m.m_rb * state.xbd))
            + state.xbd.dot(&(m.m_bb * state.xbd)))
    }

    /// Total mechanical energy: kinetic + gravitational + spring.
    fn total_energy(&self, state: &State<N, P>) -> f64 {
        self.kinetic_energy(state) + self.potential_energy(&state.q, &state.xb)
    }

    /// The arm rows on a deck whose motion is given (the rigid limit): `M_r` and
    /// `h_r + M_rb ẍ_s` at `state` (its base part the deck's), `ẍ_s` the deck's
    /// acceleration `deck_acceleration`. The default takes them from
    /// [`terms`](Self::terms); models override it to skip the base rows.
    fn arm_rows_on_deck(
        &self,
        state: &State<N, P>,
        deck_acceleration: &SVector<f64, P>,
    ) -> (SMatrix<f64, N, N>, SVector<f64, N>) {
        let t = self.terms(state);
        (t.mass.m_r, t.arm + t.mass.m_rb * deck_acceleration)
    }

    /// Forward dynamics: `(q̈, ẍ_b)` under joint torques `tau` and base excitation `f_d`.
    ///
    /// The default is [`forward_dynamics_blocks`](Self::forward_dynamics_blocks); models
    /// with an articulated-body algorithm override it. For a finite state the mass matrix
    /// is positive definite and the result is finite; for a non-finite state the result is
    /// NaN (never a panic), which integrators report as divergence.
    fn forward_dynamics(
        &self,
        state: &State<N, P>,
        tau: &SVector<f64, N>,
        f_d: &SVector<f64, P>,
    ) -> Accelerations<N, P> {
        self.forward_dynamics_blocks(state, tau, f_d)
    }

    /// Forward dynamics by block elimination of eq. (4) on [`terms`](Self::terms) (see
    /// [`MassFactor`]): the default [`forward_dynamics`](Self::forward_dynamics), and the
    /// reference for the articulated-body ones. NaN at non-finite states.
    fn forward_dynamics_blocks(
        &self,
        state: &State<N, P>,
        tau: &SVector<f64, N>,
        f_d: &SVector<f64, P>,
    ) -> Accelerations<N, P> {
        let t = self.terms(state);
        match t.mass.factor() {
            Some(f) => {
                let (qdd, xbdd) = f.solve(&(tau - t.arm), &(f_d - t.base.total()));
                Accelerations { qdd, xbdd }
            }
            None => Accelerations {
                qdd: SVector::repeat(f64::NAN),
                xbdd: SVector::repeat(f64::NAN),
            },
        }
    }
}

/// Forwards every method a model may override, so that its overrides reach callers that
/// hold a reference (the spring accessors and the block elimination read the forwarded
/// [`spring_base`](BaseManipulator::spring_base) and [`terms`](BaseManipulator::terms)).
impl<T: BaseManipulator<N, P> + ?Sized, const N: usize, const P: usize> BaseManipulator<N, P>
    for &T
{
    fn mass_blocks(&self, q: &SVector<f64, N>, xb: &SVector<f64, P>) -> MassBlocks<N, P> {
        (**self).mass_blocks(q, xb)
    }
    fn bias(&self, state: &State<N, P>) -> Bias<N, P> {
        (**self).bias(state)
    }
    fn spring_base(&self) -> &SpringBase<P> {
        (**self).spring_base()
    }
    fn terms(&self, state: &State<N, P>) -> Terms<N, P> {
        (**self).terms(state)
    }
    fn base_translational(&self) -> bool {
        (**self).base_translational()
    }
    fn potential_energy(&self, q: &SVector<f64, N>, xb: &SVector<f64, P>) -> f64 {
        (**self).potential_energy(q, xb)
    }
    fn kinetic_energy(&self, state: &State<N, P>) -> f64 {
        (**self).kinetic_energy(state)
    }
    fn total_energy(&self, state: &State<N, P>) -> f64 {
        (**self).total_energy(state)
    }
    fn forward_dynamics(
        &self,
        state: &State<N, P>,
        tau: &SVector<f64, N>,
        f_d: &SVector<f64, P>,
    ) -> Accelerations<N, P> {
        (**self).forward_dynamics(state, tau, f_d)
    }
    fn arm_rows_on_deck(
        &self,
        state: &State<N, P>,
        deck_acceleration: &SVector<f64, P>,
    ) -> (SMatrix<f64, N, N>, SVector<f64, N>) {
        (**self).arm_rows_on_deck(state, deck_acceleration)
    }
}
