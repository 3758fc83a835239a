//! The one-call entry: it runs the plant with the stepper the plant names, from rest at the
//! reference's posture, and refuses what `simulate` refuses.

use basedamp::control::{CompositeController, Pd, Stabilizer};
use basedamp::model::{SeedPaper, State};
use basedamp::reference::Reference;
use basedamp::sim::{
    CarriedTrigRk4, Excitation, LoopOptions, Rk4Stepper, SimulationError, Testbed, run, simulate,
};
use nalgebra::{Vector1, Vector2};

fn testbed() -> Testbed<2, 1> {
    Testbed {
        timing: LoopOptions {
            duration: 1.0,
            ..LoopOptions::default()
        },
        excitation: Excitation::sinusoid(Vector1::new(2.0), 2.4, 0.0).unwrap(),
        ..Testbed::default()
    }
}

fn stabilizer() -> Stabilizer<2, 1> {
    Stabilizer::damping(0.3).unwrap()
}

#[test]
fn the_closed_form_runs_on_the_carried_trigonometry_stepper_from_rest() {
    let plant = SeedPaper::default().closed_form().unwrap();
    let q = Vector2::new(0.4, 0.6);
    let hold = Reference::hold(q);
    let controller = || CompositeController::new(&plant, Pd::from_poles(8.0, 1.0), stabilizer());
    let one_call = run(&plant, &mut controller(), &hold, &testbed()).unwrap();
    let start = State::at_rest(q, Vector1::zeros());
    assert_eq!(one_call[0].state, start);
    let carried = simulate(
        &plant,
        &mut CarriedTrigRk4::new(),
        &mut controller(),
        &hold,
        start,
        &testbed(),
    )
    .unwrap();
    let classical = simulate(
        &plant,
        &mut Rk4Stepper,
        &mut controller(),
        &hold,
        start,
        &testbed(),
    )
    .unwrap();
    assert_eq!(one_call.len(), 1001);
    // Bit for bit the carried stepper's run; the classical one differs by rounding only,
    // which tells the two steppers apart.
    let last = |s: &[basedamp::sim::Sample<2, 1, _>]| s[s.len() - 1].state;
    assert_eq!(last(&one_call), last(&carried));
    let (a, b) = (last(&one_call), last(&classical));
    assert_ne!(a, b);
    assert!((a.xb - b.xb).norm() < 1e-12 && (a.q - b.q).norm() < 1e-10);
}

#[test]
fn a_general_chain_runs_on_classical_rk4() {
    let plant = SeedPaper::default().build().unwrap();
    let q = Vector2::new(0.4, 0.6);
    let hold = Reference::hold(q);
    let controller = || CompositeController::new(&plant, Pd::from_poles(8.0, 1.0), stabilizer());
    let one_call = run(&plant, &mut controller(), &hold, &testbed()).unwrap();
    let explicit = simulate(
        &plant,
        &mut Rk4Stepper,
        &mut controller(),
        &hold,
        State::at_rest(q, Vector1::zeros()),
        &testbed(),
    )
    .unwrap();
    assert_eq!(one_call.len(), explicit.len());
    assert!(
        one_call
            .iter()
            .zip(&explicit)
            .all(|(a, b)| a.state == b.state)
    );
}

#[test]
fn a_non_finite_reference_posture_is_an_invalid_initial_state() {
    let plant = SeedPaper::default().closed_form().unwrap();
    let mut controller = CompositeController::new(&plant, Pd::from_poles(8.0, 1.0), stabilizer());
    let hold = Reference::hold(Vector2::new(f64::NAN, 0.6));
    let err = run(&plant, &mut controller, &hold, &testbed()).unwrap_err();
    assert!(matches!(err, SimulationError::InitialState(_)), "{err}");
}
