//! The plant as an ODE: joint torques held over a step (zero-order hold) and a base
//! excitation `f_d(t)`.

use crate::integrate::System;
use crate::model::{BaseManipulator, State};
use nalgebra::SVector;

/// The plant of eq. (4) driven by held joint torques `tau` and an excitation `f_d(t)`.
///
/// The derivative of `(q, x_b, q̇, ẋ_b)` is written as `(q̇, ẋ_b, q̈, ẍ_b)` in a [`State`].
#[derive(Debug, Clone, Copy)]
pub struct DrivenPlant<'a, M: ?Sized, F, const N: usize, const P: usize> {
    /// The plant.
    pub plant: &'a M,
    /// Joint torques, held constant by the integrator.
    pub tau: SVector<f64, N>,
    /// The base excitation force `f_d(t)` of eq. (1).
    pub excitation: F,
}

/// No excitation: `f_d = 0`.
pub fn no_excitation<const P: usize>(_t: f64) -> SVector<f64, P> {
    SVector::zeros()
}

impl<'a, M: ?Sized, const N: usize, const P: usize>
    DrivenPlant<'a, M, fn(f64) -> SVector<f64, P>, N, P>
{
    /// The plant with torques `tau` and no base excitation.
    pub fn unexcited(plant: &'a M, tau: SVector<f64, N>) -> Self {
        Self {
            plant,
            tau,
            excitation: no_excitation::<P>,
        }
    }
}

impl<M, F, const N: usize, const P: usize> System<State<N, P>> for DrivenPlant<'_, M, F, N, P>
where
    M: BaseManipulator<N, P> + ?Sized,
    F: Fn(f64) -> SVector<f64, P>,
{
    fn derivative(&self, t: f64, x: &State<N, P>, dx: &mut State<N, P>) {
        let acc = self
            .plant
            .forward_dynamics(x, &self.tau, &(self.excitation)(t));
        *dx = State {
            q: x.qd,
            xb: x.xbd,
            qd: acc.qdd,
            xbd: acc.xbdd,
        };
    }
}

/// The plant under a continuous state-feedback torque law `τ = law(t, x)` (evaluated at
/// every right-hand-side call, so the controller acts in continuous time) and a base
/// excitation `f_d(t)`.
#[derive(Debug, Clone, Copy)]
pub struct ClosedLoop<'a, M, L, F> {
    /// The plant.
    plant: &'a M,
    /// The torque law; return NaN torques when the controller cannot act (the integrator
    /// then stops with a divergence error naming the time and state).
    law: L,
    /// The base excitation force `f_d(t)` of eq. (1).
    excitation: F,
}

impl<'a, M, L, F> ClosedLoop<'a, M, L, F> {
    /// `plant` under the torque law `law` and the base excitation `excitation` (`f_d(t)`).
    /// The law returns NaN torques when it cannot act: the integrator then stops with a
    /// divergence error naming the time and state.
    pub fn new(plant: &'a M, law: L, excitation: F) -> Self {
        Self {
            plant,
            law,
            excitation,
        }
    }
}

impl<'a, M, L> ClosedLoop<'a, M, L, fn(f64) -> SVector<f64, 1>> {
    /// The loop with no base excitation.
    pub fn unexcited<const P: usize>(
        plant: &'a M,
        law: L,
    ) -> ClosedLoop<'a, M, L, fn(f64) -> SVector<f64, P>> {
        ClosedLoop::new(plant, law, no_excitation::<P>)
    }
}

impl<M, L, F, const N: usize, const P: usize> System<State<N, P>> for ClosedLoop<'_, M, L, F>
where
    M: BaseManipulator<N, P>,
    L: Fn(f64, &State<N, P>) -> SVector<f64, N>,
    F: Fn(f64) -> SVector<f64, P>,
{
    fn derivative(&self, t: f64, x: &State<N, P>, dx: &mut State<N, P>) {
        let tau = (self.law)(t, x);
        let acc = self.plant.forward_dynamics(x, &tau, &(self.excitation)(t));
        *dx = State {
            q: x.qd,
            xb: x.xbd,
            qd: acc.qdd,
            xbd: acc.xbdd,
        };
    }
}
