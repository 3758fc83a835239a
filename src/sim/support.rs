//! A truth plant on a support that moves by itself ([`Mounting`]): its stepper, and the
//! load at the arm's mount as a per-sample output of a run.
//!
//! With [`Mounting::Springs`] the support's pull `K_b x_s + C_b ẋ_s` is added to the base
//! force `f_d(t)` at every stage of the inner stepper; with [`Mounting::Rigid`] the arm rows
//! are integrated by RK4 on the deck's given motion and the base state is set to the deck's
//! after each step. [`Sample::f_d`] records the excitation without the support's pull; a
//! base accelerometer ([`Sensors`](super::Sensors)) reads the base's acceleration through
//! the mounting ([`PlantStepper::accelerations`]), and [`MountLog`] evaluates each sample
//! through it too.

use super::SimulationError;
use super::observe::{Observer, RECORD_LIMIT_BYTES};
use super::sample::Sample;
use super::stepper::{NonFiniteStep, PlantStepper, Rk4Stepper};
use crate::integrate::Flow;
use crate::integrate::{OdeState, Rk4, System};
use crate::model::spatial::{MountWrench, SpatialArmOnBase};
use crate::model::{Accelerations, BaseManipulator, MountLoad, Mounting, State, SupportMotion};
use nalgebra::SVector;

/// Steps a truth plant held by a moving support: `inner` (for [`Mounting::Springs`]) under
/// the base force plus the support's pull, or RK4 on the rigid limit (for
/// [`Mounting::Rigid`], where `inner` is not used and the base force has nothing to act
/// on). On a rigid deck start the loop on the deck
/// ([`SupportState::carrying`](crate::model::SupportState::carrying) at `t = 0`): the base
/// state is the deck's from the first step on.
#[derive(Debug, Clone, Copy)]
pub struct SupportStepper<'a, S: ?Sized, St = Rk4Stepper> {
    /// How the support holds the base.
    pub mounting: Mounting<'a, S>,
    /// The stepper of the compliant plant.
    pub inner: St,
}

impl<'a, S: ?Sized> SupportStepper<'a, S> {
    /// RK4 for either mounting.
    pub fn new(mounting: Mounting<'a, S>) -> Self {
        Self {
            mounting,
            inner: Rk4Stepper,
        }
    }
}

/// The plant's ODE under a mounting: `(q̇, ẋ_b, q̈, ẍ_b)` from
/// [`Mounting::accelerations`] with held torques `tau` and the base force `f_d(t)`.
struct Mounted<'a, M: ?Sized, S: ?Sized, F, const N: usize> {
    plant: &'a M,
    mounting: Mounting<'a, S>,
    tau: SVector<f64, N>,
    f_d: &'a F,
}

impl<M, S, F, const N: usize, const P: usize> System<State<N, P>> for Mounted<'_, M, S, F, N>
where
    M: BaseManipulator<N, P> + ?Sized,
    S: SupportMotion<P> + ?Sized,
    F: Fn(f64) -> SVector<f64, P>,
{
    fn derivative(&self, t: f64, x: &State<N, P>, dx: &mut State<N, P>) {
        let acc = self
            .mounting
            .accelerations(self.plant, t, x, &self.tau, &(self.f_d)(t));
        *dx = State {
            q: x.qd,
            xb: x.xbd,
            qd: acc.qdd,
            xbd: acc.xbdd,
        };
    }
}

impl<M, S, St, const N: usize, const P: usize> PlantStepper<M, N, P> for SupportStepper<'_, S, St>
where
    M: BaseManipulator<N, P> + ?Sized,
    S: SupportMotion<P> + ?Sized,
    St: PlantStepper<M, N, P>,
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
        match self.mounting {
            Mounting::Springs(support) => {
                let (k, c) = (*plant.base_stiffness(), *plant.base_damping());
                let force = |t: f64| f_d(t) + support.at(t).spring_force(&k, &c);
                self.inner.steps(plant, x, t, tau, &force, h, n)
            }
            Mounting::Rigid(deck) => {
                let system = Mounted {
                    plant,
                    mounting: self.mounting,
                    tau: *tau,
                    f_d,
                };
                let rk = Rk4::new(h);
                for step in 0..n {
                    let last_finite = *x;
                    let t0 = t + step as f64 * h;
                    rk.step(&system, t0, x, h);
                    let end = deck.at(t0 + h);
                    (x.xb, x.xbd) = (end.position, end.velocity);
                    if !x.is_finite() {
                        return Err(NonFiniteStep { step, last_finite });
                    }
                }
                Ok(())
            }
        }
    }

    /// Through the mounting: the support's pull added to `f_d`, or the arm on the deck's
    /// given motion.
    fn accelerations(
        &self,
        plant: &M,
        t: f64,
        x: &State<N, P>,
        tau: &SVector<f64, N>,
        f_d: &SVector<f64, P>,
    ) -> Accelerations<N, P> {
        self.mounting.accelerations(plant, t, x, tau, f_d)
    }
}

/// Records the load at the arm's mount at every sample of a run, `(t, load)`, reserved once
/// before the run (refused, as [`Record`](super::observe::Record) is, beyond its limit in bytes):
/// the generalized force [`MountLoad::mount_force`] ([`generalized`](Self::generalized)) or
/// a spatial arm's wrench in the mount frame ([`wrench`](Self::wrench)). The accelerations
/// come from the mounting at the sample's time, state, applied torque and base force, so
/// they are the truth plant's when the mounting is the one its stepper uses.
pub struct MountLog<'a, M: ?Sized, S: ?Sized, V, const N: usize, const P: usize> {
    plant: &'a M,
    mounting: Mounting<'a, S>,
    load: fn(&M, &State<N, P>, &Accelerations<N, P>) -> V,
    loads: Vec<(f64, V)>,
}

impl<'a, M, S, const N: usize, const P: usize> MountLog<'a, M, S, SVector<f64, P>, N, P>
where
    M: MountLoad<N, P> + ?Sized,
    S: ?Sized,
{
    /// The generalized mount force of `plant` held by `mounting` (N or N m per base DOF).
    pub fn generalized(plant: &'a M, mounting: Mounting<'a, S>) -> Self {
        Self {
            plant,
            mounting,
            load: |m, s, a| m.mount_force(s, a),
            loads: Vec::new(),
        }
    }
}

impl<'a, S: ?Sized, const N: usize, const P: usize>
    MountLog<'a, SpatialArmOnBase<N, P>, S, MountWrench, N, P>
{
    /// The force and torque the spatial arm `plant` held by `mounting` exerts on its
    /// mount, in the mount frame.
    pub fn wrench(plant: &'a SpatialArmOnBase<N, P>, mounting: Mounting<'a, S>) -> Self {
        Self {
            plant,
            mounting,
            load: SpatialArmOnBase::mount_wrench,
            loads: Vec::new(),
        }
    }
}

impl<M: ?Sized, S: ?Sized, V, const N: usize, const P: usize> MountLog<'_, M, S, V, N, P> {
    /// The loads recorded, `(t (s), load)`.
    pub fn loads(&self) -> &[(f64, V)] {
        &self.loads
    }
}

impl<M, S, V, D, const N: usize, const P: usize> Observer<N, P, D> for MountLog<'_, M, S, V, N, P>
where
    M: BaseManipulator<N, P> + ?Sized,
    S: SupportMotion<P> + ?Sized,
{
    fn start(&mut self, samples: usize) -> Result<(), SimulationError> {
        let bytes = samples as f64 * std::mem::size_of::<(f64, V)>() as f64;
        if bytes > RECORD_LIMIT_BYTES as f64 {
            return Err(SimulationError::RecordTooLarge {
                samples,
                bytes,
                limit: RECORD_LIMIT_BYTES as f64,
            });
        }
        self.loads.clear();
        self.loads.reserve_exact(samples);
        Ok(())
    }

    fn observe(&mut self, sample: &Sample<N, P, D>) -> Flow {
        let acc = self.mounting.accelerations(
            self.plant,
            sample.t,
            &sample.state,
            &sample.tau,
            &sample.f_d,
        );
        self.loads
            .push((sample.t, (self.load)(self.plant, &sample.state, &acc)));
        Flow::Continue
    }
}
