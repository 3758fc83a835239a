//! Plant steppers: how the loop advances the truth plant between two control samples.
//!
//! A model says what its dynamics are ([`BaseManipulator`]); a stepper says how they are
//! integrated. [`Rk4Stepper`] is classical RK4 on any model's forward dynamics;
//! [`CarriedTrigRk4`](super::CarriedTrigRk4::new()) is the same method specialized to the closed
//! form of Appendix A, built from that model's public terms.

use crate::integrate::{OdeState, Rk4};
use crate::model::{Accelerations, BaseManipulator, State};
use crate::sim::DrivenPlant;
use nalgebra::SVector;

/// Advances a plant of type `M` under held joint torques and a base excitation.
pub trait PlantStepper<M: ?Sized, const N: usize, const P: usize> {
    /// `n` RK4 steps of length `h` from time `t`, with joint torques `tau` held and the
    /// base force `f_d(t)` evaluated at the stages' times; stops at the first step whose
    /// result is not finite ([`NonFiniteStep`] says which, and `x` is left where that
    /// step took it).
    #[allow(clippy::too_many_arguments)]
    fn steps<F: Fn(f64) -> SVector<f64, P>>(
        &mut self,
        plant: &M,
        x: &mut State<N, P>,
        t: f64,
        tau: &SVector<f64, N>,
        f_d: &F,
        h: f64,
        n: usize,
    ) -> Result<(), NonFiniteStep<N, P>>;

    /// The accelerations the steps integrate at time `t` and state `x` under the torques
    /// `tau` and the base force `f_d`: what a base accelerometer on the truth plant reads.
    /// The plant's forward dynamics, for a stepper that adds no forces of its own.
    fn accelerations(
        &self,
        plant: &M,
        _t: f64,
        x: &State<N, P>,
        tau: &SVector<f64, N>,
        f_d: &SVector<f64, P>,
    ) -> Accelerations<N, P>
    where
        M: BaseManipulator<N, P>,
    {
        plant.forward_dynamics(x, tau, f_d)
    }
}

/// Where a [`PlantStepper`] stopped: the first step whose result was not finite.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NonFiniteStep<const N: usize, const P: usize> {
    /// Its index, from 0.
    pub step: usize,
    /// The state it started from.
    pub last_finite: State<N, P>,
}

/// Classical RK4 on [`BaseManipulator::forward_dynamics`]: the stepper for any model.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Rk4Stepper;

impl<M, const N: usize, const P: usize> PlantStepper<M, N, P> for Rk4Stepper
where
    M: BaseManipulator<N, P> + ?Sized,
{
    fn steps<F: Fn(f64) -> SVector<f64, P>>(
        &mut self,
        plant: &M,
        x: &mut State<N, P>,
        t: f64,
        tau: &SVector<f64, N>,
        f_d: &F,
        h: f64,
        n: usize,
    ) -> Result<(), NonFiniteStep<N, P>> {
        let system = DrivenPlant {
            plant,
            tau: *tau,
            excitation: f_d,
        };
        let rk = Rk4::new(h);
        for step in 0..n {
            let last_finite = *x;
            rk.step(&system, t + step as f64 * h, x, h);
            if !x.is_finite() {
                return Err(NonFiniteStep { step, last_finite });
            }
        }
        Ok(())
    }
}
