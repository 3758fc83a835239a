//! The support a base is mounted on (a deck, the ground, a gantry), when it moves by itself,
//! and the arm on a deck whose motion is given (the rigid limit).
//!
//! The springs and dampers of eq. (1) act between the base and its support. A support that
//! moves as prescribed — a ship's deck in a sea state, ground motion — is given, per base
//! DOF and in the base's own coordinates, by its position, velocity and acceleration at each
//! instant: a [`SupportMotion`].
//!
//! # Coordinates
//!
//! The base coordinates `x_b` stay inertial: the base chain is rooted in the world frame,
//! whether or not its support moves, so the model's mass blocks and bias hold unchanged and
//! no frame adds fictitious forces. The springs and dampers act on the difference of
//! coordinates, with the potential `½ (x_b − x_rest − x_s)ᵀ K_b (x_b − x_rest − x_s)` and
//! the dissipation `½ (ẋ_b − ẋ_s)ᵀ C_b (ẋ_b − ẋ_s)`, so the support's generalized force
//! on the base rows is the plant's own `−K_b (x_b − x_rest) − C_b ẋ_b` plus
//! `K_b x_s + C_b ẋ_s` ([`SupportState::spring_force`]): the support enters as a force,
//! exactly, on every base DOF. For a rotational DOF of the spatial base this is the
//! model's spring read literally: a spring on the joint coordinates, `x_s` the support's
//! angles in the same joint sequence. It equals a spring on the relative rotation
//! `R_sᵀ R_b` to first order in the angles (exactly for one axis, or for axes that
//! commute), which is how a structural engineer linearizes a deck's mount.
//!
//! # The rigid limit
//!
//! As `K_b → ∞` the base follows its support and the base rows of eq. (4) become the
//! mount's reaction; the arm rows are then the arm on a deck whose motion is given,
//! `M_r q̈ = τ − h_r − M_rb ẍ_s`, with every term evaluated at `x_b = x_s`, `ẋ_b = ẋ_s`
//! ([`rigid_forward_dynamics`], [`rigid_inverse_dynamics`]). [`Mounting`] says which of the
//! two a truth plant is.

use super::{Accelerations, BaseManipulator, DynamicsError, State};
use crate::linalg::ldlt;
use nalgebra::{SMatrix, SVector};

/// The support's position, velocity and acceleration on every base DOF at one instant, in
/// the base coordinates `x_b` (m or rad; per s; per s²).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SupportState<const P: usize> {
    /// Position `x_s`.
    pub position: SVector<f64, P>,
    /// Velocity `ẋ_s`.
    pub velocity: SVector<f64, P>,
    /// Acceleration `ẍ_s`.
    pub acceleration: SVector<f64, P>,
}

impl<const P: usize> SupportState<P> {
    /// A support at rest at the origin.
    pub fn at_rest() -> Self {
        Self {
            position: SVector::zeros(),
            velocity: SVector::zeros(),
            acceleration: SVector::zeros(),
        }
    }

    /// The support's pull `K_b x_s + C_b ẋ_s` on the base rows: what a moving support adds
    /// to the plant's own spring and damper forces (see the module's coordinates).
    #[inline]
    pub fn spring_force(
        &self,
        stiffness: &SMatrix<f64, P, P>,
        damping: &SMatrix<f64, P, P>,
    ) -> SVector<f64, P> {
        stiffness * self.position + damping * self.velocity
    }

    /// The plant's state with the arm at `(q, q̇)` and the base riding on the support
    /// (`x_b = x_s`, `ẋ_b = ẋ_s`): where the rigid limit's terms are evaluated.
    #[inline]
    pub fn carrying<const N: usize>(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> State<N, P> {
        State {
            q: *q,
            xb: self.position,
            qd: *qd,
            xbd: self.velocity,
        }
    }

    /// `Ok` if every component is finite, else the first that is not.
    pub fn check(&self) -> Result<(), DynamicsError> {
        DynamicsError::check_finite("support position x_s", self.position.iter())?;
        DynamicsError::check_finite("support velocity ẋ_s", self.velocity.iter())?;
        DynamicsError::check_finite("support acceleration ẍ_s", self.acceleration.iter())
    }
}

/// A support whose motion is given as a function of time.
///
/// Implementors that cache (a synthesis advanced along the run) do so behind `&self` with
/// interior mutability, so that the motion can be read from an ODE's right-hand side.
pub trait SupportMotion<const P: usize> {
    /// The support's state at time `t` (s).
    fn at(&self, t: f64) -> SupportState<P>;
}

impl<F: Fn(f64) -> SupportState<P>, const P: usize> SupportMotion<P> for F {
    fn at(&self, t: f64) -> SupportState<P> {
        self(t)
    }
}

/// A support that never moves: with it, [`Mounting::Springs`] is the plain plant of eq. (4).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct AtRest;

impl<const P: usize> SupportMotion<P> for AtRest {
    fn at(&self, _t: f64) -> SupportState<P> {
        SupportState::at_rest()
    }
}

/// Forward dynamics of the arm on a rigid deck (the rigid limit): the joint accelerations
/// `q̈ = M_r⁻¹ (τ − h_r − M_rb ẍ_s)` with the deck's motion as input.
///
/// `state` carries the deck's position and velocity as its base part (see
/// [`SupportState::carrying`]), `deck_acceleration` is `ẍ_s`; `h_r` is the whole arm-row
/// bias `C_r + C_b/r` there (gravity and friction included). Any `N` and `P`, planar or
/// spatial. NaN (never a panic) where `M_r` cannot be factored, which for a valid model
/// only happens at non-finite states.
pub fn rigid_forward_dynamics<M, const N: usize, const P: usize>(
    model: &M,
    state: &State<N, P>,
    deck_acceleration: &SVector<f64, P>,
    tau: &SVector<f64, N>,
) -> SVector<f64, N>
where
    M: BaseManipulator<N, P> + ?Sized,
{
    let (m_r, h) = model.arm_rows_on_deck(state, deck_acceleration);
    ldlt(&m_r).map_or(SVector::repeat(f64::NAN), |f| f.solve(&(tau - h)))
}

/// Inverse dynamics of the arm on a rigid deck: the joint torques
/// `τ = M_r q̈ + M_rb ẍ_s + h_r` that give joint accelerations `qdd` on a deck at the base
/// part of `state` accelerating at `deck_acceleration`.
pub fn rigid_inverse_dynamics<M, const N: usize, const P: usize>(
    model: &M,
    state: &State<N, P>,
    qdd: &SVector<f64, N>,
    deck_acceleration: &SVector<f64, P>,
) -> SVector<f64, N>
where
    M: BaseManipulator<N, P> + ?Sized,
{
    let (m_r, h) = model.arm_rows_on_deck(state, deck_acceleration);
    m_r * qdd + h
}

/// How a truth plant's base is held by a support whose motion is given.
#[derive(Debug)]
pub enum Mounting<'a, S: ?Sized> {
    /// Eq. (1)'s springs and dampers between the base and the moving support: the base
    /// state is the plant's own, the support adds `K_b x_s + C_b ẋ_s` to the base force.
    Springs(&'a S),
    /// The base rigidly on the support (a deck): the base state is the support's, the arm
    /// obeys [`rigid_forward_dynamics`], and a base force has nothing to act on.
    Rigid(&'a S),
}

impl<S: ?Sized> Clone for Mounting<'_, S> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<S: ?Sized> Copy for Mounting<'_, S> {}

impl Mounting<'static, AtRest> {
    /// The plain plant: springs on a support at rest.
    pub fn fixed() -> Self {
        Mounting::Springs(&AtRest)
    }
}

impl<'a, S: ?Sized> Mounting<'a, S> {
    /// The support, however it holds the base.
    pub fn support(&self) -> &'a S {
        match *self {
            Self::Springs(s) | Self::Rigid(s) => s,
        }
    }

    /// The accelerations `(q̈, ẍ_b)` of the plant at time `t` and `state` under joint
    /// torques `tau` and the base force `f_d`: forward dynamics of eq. (4) with the
    /// support's pull added, or the rigid limit with `ẍ_b = ẍ_s` (`f_d` ignored).
    #[inline]
    pub fn accelerations<M, const N: usize, const P: usize>(
        &self,
        model: &M,
        t: f64,
        state: &State<N, P>,
        tau: &SVector<f64, N>,
        f_d: &SVector<f64, P>,
    ) -> Accelerations<N, P>
    where
        M: BaseManipulator<N, P> + ?Sized,
        S: SupportMotion<P>,
    {
        let deck = self.support().at(t);
        match self {
            Self::Springs(_) => {
                let pull = deck.spring_force(model.base_stiffness(), model.base_damping());
                model.forward_dynamics(state, tau, &(f_d + pull))
            }
            Self::Rigid(_) => Accelerations {
                qdd: rigid_forward_dynamics(
                    model,
                    &deck.carrying(&state.q, &state.qd),
                    &deck.acceleration,
                    tau,
                ),
                xbdd: deck.acceleration,
            },
        }
    }
}
