//! The common case in one call: a plant, a controller, a reference and the test bed, the
//! run starting at rest on the reference and the plant integrated by its own stepper.

use super::carried::CarriedTrigRk4;
use super::sample::Sample;
use super::stepper::{PlantStepper, Rk4Stepper};
use super::testbed::{Testbed, simulate};
use crate::control::Controller;
use crate::model::{
    AppendixA, BaseManipulator, PlanarArmOnBase, State, TipPosition, spatial::SpatialArmOnBase,
};
use crate::reference::Trajectory;
use crate::sim::SimulationError;
use nalgebra::SVector;

/// A truth plant that names the stepper [`run`] integrates it with: the fastest one the
/// crate has for it that equals classical RK4 to rounding.
pub trait DefaultStepper<const N: usize, const P: usize>:
    BaseManipulator<N, P> + TipPosition<N, P> + Sized
{
    /// The stepper.
    type Stepper: PlantStepper<Self, N, P>;

    /// A fresh stepper, with nothing carried from another run.
    fn default_stepper(&self) -> Self::Stepper;
}

/// The closed form carries its trigonometric functions from stage to stage.
impl DefaultStepper<2, 1> for AppendixA {
    type Stepper = CarriedTrigRk4;

    fn default_stepper(&self) -> CarriedTrigRk4 {
        CarriedTrigRk4::new()
    }
}

impl<const N: usize, const P: usize> DefaultStepper<N, P> for PlanarArmOnBase<N, P> {
    type Stepper = Rk4Stepper;

    fn default_stepper(&self) -> Rk4Stepper {
        Rk4Stepper
    }
}

impl<const N: usize, const P: usize> DefaultStepper<N, P> for SpatialArmOnBase<N, P> {
    type Stepper = Rk4Stepper;

    fn default_stepper(&self) -> Rk4Stepper {
        Rk4Stepper
    }
}

/// Run `controller` on `plant` along `trajectory` in the loop `testbed` describes, for
/// `testbed.timing.duration`, and keep every sample: [`simulate`] with the plant's
/// [`DefaultStepper`], starting at rest at the reference's posture at `t = 0` with the
/// base at the springs' rest position (`x_b = 0`). For another initial state, another
/// stepper, or an observer that streams the run instead of keeping it, call [`simulate`] or
/// [`simulate_with`](super::simulate_with).
///
/// ```
/// use basedamp::control::{CompositeController, Pd, Stabilizer};
/// use basedamp::model::SeedPaper;
/// use basedamp::reference::Reference;
/// use basedamp::sim::{LoopOptions, Testbed, run};
/// use nalgebra::Vector2;
///
/// let plant = SeedPaper::default().closed_form()?;
/// let mut controller =
///     CompositeController::new(&plant, Pd::from_poles(8.0, 1.0), Stabilizer::damping(0.3)?);
/// let testbed = Testbed::ideal(LoopOptions { duration: 0.5, ..LoopOptions::default() });
/// let samples = run(&plant, &mut controller, &Reference::hold(Vector2::new(0.4, 0.6)), &testbed)?;
/// assert_eq!(samples.len(), 501);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
///
/// Errors: those of [`simulate`].
pub fn run<M, C, T, const N: usize, const PT: usize, const PC: usize>(
    plant: &M,
    controller: &mut C,
    trajectory: &T,
    testbed: &Testbed<N, PT>,
) -> Result<Vec<Sample<N, PT, C::Diagnostics>>, SimulationError>
where
    M: DefaultStepper<N, PT>,
    C: Controller<N, PC> + ?Sized,
    T: Trajectory<N> + ?Sized,
{
    let x0 = State::at_rest(trajectory.at(0.0).q, SVector::zeros());
    simulate(
        plant,
        &mut plant.default_stepper(),
        controller,
        trajectory,
        x0,
        testbed,
    )
}
