//! No heap allocation in the hot paths: a counting global allocator proves zero
//! allocations per controller step (PD and fuzzy slow parts, both stabilizer laws, the
//! add-on structure), per RK4 plant step, and per forward-dynamics and fuzzy evaluation.

use basedamp::control::{AddOnController, CompositeController, FastGain, Pd, Stabilizer};
use basedamp::fuzzy::{FuzzyTracking, MembershipFn, Tsk};
use basedamp::integrate::Rk4;
use basedamp::model::{BaseManipulator, SeedPaper, State};
use basedamp::reference::Reference;
use basedamp::sim::{CarriedTrigRk4, DrivenPlant, PlantStepper, Rk4Stepper};
use nalgebra::{Vector1, Vector2};

use crate::common::counting;
use counting::allocations_in;

#[test]
fn hot_paths_allocate_nothing() {
    let plant = SeedPaper::default().build().unwrap();
    let s = State {
        q: Vector2::new(0.3, 0.4),
        xb: Vector1::new(0.01),
        qd: Vector2::new(0.5, 0.3),
        xbd: Vector1::new(0.1),
    };
    let r = Reference::hold(Vector2::new(0.5, 0.5));
    // Joint 1 with genfis1's integer slopes, joint 2 with trained-like fractional ones (the
    // table-driven powers).
    let mut fractional = Tsk::<2, 5>::grid([[-1.0, 1.0], [-5.0, 5.0]]).unwrap();
    for i in 0..2 {
        for m in 0..5 {
            let MembershipFn::Bell { a, c, .. } = fractional.inputs()[i].mfs[m] else {
                unreachable!()
            };
            let bell = MembershipFn::bell(a, 2.37, c).unwrap();
            fractional.set_membership(i, m, bell).unwrap();
        }
    }
    let fuzzy = FuzzyTracking {
        joints: [
            Tsk::<2, 5>::grid([[-1.0, 1.0], [-5.0, 5.0]]).unwrap(),
            fractional,
        ],
        feedforward: true,
    };
    let closed = SeedPaper::default().closed_form().unwrap();
    let stabilizers = [
        Stabilizer::damping(0.7).unwrap(),
        Stabilizer::pole_placement(20.0, 0.7).unwrap(),
        // The paper's law: the rate without the slow manifold's.
        Stabilizer::paper(FastGain::Damping { zeta: 0.3 }).unwrap(),
    ];
    for st in stabilizers {
        let pd = CompositeController::new(&plant, Pd::from_poles(5.0, 1.0), st);
        let fz = CompositeController::new(&plant, &fuzzy, st);
        let addon = AddOnController::new(&plant, &fuzzy, st);
        let fz_closed = CompositeController::new(&closed, &fuzzy, st);
        // Warm up once (lazy statics in the standard library, if any), then count.
        let _ = (pd.step(&s, &r), fz.step(&s, &r), addon.step(&s, &r));
        let _ = fz_closed.step(&s, &r);
        let n = allocations_in(|| {
            for _ in 0..100 {
                let _ = std::hint::black_box(pd.step(std::hint::black_box(&s), &r));
                let _ = std::hint::black_box(fz.step(std::hint::black_box(&s), &r));
                let _ = std::hint::black_box(addon.step(std::hint::black_box(&s), &r));
                let _ = std::hint::black_box(fz_closed.step(std::hint::black_box(&s), &r));
            }
        });
        assert_eq!(
            n,
            0,
            "controller steps allocated {n} times with {:?}",
            st.gain()
        );
    }
    let sys = DrivenPlant::unexcited(&plant, Vector2::new(0.1, 0.2));
    let sys_closed = DrivenPlant::unexcited(&closed, Vector2::new(0.1, 0.2));
    let rk = Rk4::new(1e-4);
    let (mut x, mut y, mut z) = (s, s, s);
    let n = allocations_in(|| {
        for _ in 0..100 {
            rk.step(&sys, 0.0, &mut x, 1e-4);
            rk.step(&sys_closed, 0.0, &mut y, 1e-4);
            let (tau, f_d) = (Vector2::new(0.1, 0.2), |_t: f64| Vector1::zeros());
            let carried = CarriedTrigRk4::new().steps(&closed, &mut z, 0.0, &tau, &f_d, 1e-4, 10);
            std::hint::black_box(carried.is_ok());
            let classical = Rk4Stepper.steps(&plant, &mut x, 0.0, &tau, &f_d, 1e-4, 2);
            std::hint::black_box(classical.is_ok());
            std::hint::black_box(plant.forward_dynamics(&x, &Vector2::zeros(), &Vector1::zeros()));
            std::hint::black_box(fuzzy.joints[0].eval(&[0.3, -0.2]));
            std::hint::black_box(fuzzy.joints[1].eval(&[0.3, -0.2]));
        }
    });
    assert_eq!(n, 0, "RK4 steps allocated {n} times");
    // The counter does count: a Vec allocates.
    assert!(allocations_in(|| drop(std::hint::black_box(vec![1u8; 16]))) > 0);
}

/// The test-bed loop with every option on (a 2-DOF truth plant under a 1-DOF model, a
/// random base excitation, lag, delay, saturation and rate limit, noisy quantized sensors
/// with an accelerometer, the base rate estimated): the allocations of a run do not grow
/// with its length, so a loop step allocates nothing (the record and the delay line are
/// allocated once).
#[test]
fn a_test_bed_loop_step_allocates_nothing() {
    use basedamp::control::{Controller, Estimated, FilteredDifference};
    use basedamp::experiments::PaperExperiment;
    use basedamp::presets::Rocking;
    use basedamp::reference::StepPulse;
    use basedamp::sim::{Actuators, Excitation, LoopOptions, Sensors, Spectrum, Testbed, simulate};
    use nalgebra::SVector;
    let e = PaperExperiment::default();
    let truth = Rocking::default().plant(&e.truth_paper()).unwrap();
    let model = SeedPaper::default().closed_form().unwrap();
    let sea = Spectrum::Jonswap {
        hs: 0.02,
        tp: 2.0,
        gamma: 3.3,
    };
    let testbed = |duration| Testbed::<2, 2> {
        timing: LoopOptions {
            duration,
            ..LoopOptions::default()
        },
        excitation: Excitation::random(&sea, SVector::<f64, 2>::new(200.0, 5.0), 64, 3).unwrap(),
        actuators: Actuators {
            lag: SVector::repeat(0.01),
            delay: 2,
            torque_limit: SVector::repeat(5.0),
            rate_limit: SVector::repeat(500.0),
        },
        sensors: Sensors {
            encoder_resolution: Some(1e-3),
            encoder_noise: 1e-4,
            joint_rate_noise: 1e-3,
            rate_resolution: Some(1e-3),
            base_noise: 1e-4,
            base_bias: 1e-5,
            base_rate: None,
            accelerometer: Some(1e-2),
            seed: 5,
        },
    };
    let traj = StepPulse::paper(SVector::zeros());
    let x0 = State::<2, 2>::at_rest(Vector2::zeros(), SVector::zeros());
    let count = |duration| {
        let mut ctrl = Estimated::new(
            CompositeController::new(
                &model,
                Pd::from_poles(8.0, 1.0),
                Stabilizer::damping(0.3).unwrap(),
            ),
            FilteredDifference::<1>::new(60.0).unwrap(),
        );
        let tb = testbed(duration);
        let mut stepper = basedamp::sim::Rk4Stepper;
        let run = allocations_in(|| {
            let run = simulate(&truth, &mut stepper, &mut ctrl, &traj, x0, &tb).unwrap();
            assert_eq!(run.len(), (duration * 1000.0).round() as usize + 1);
        });
        // The damping report the loop asks for once, at the end (its eigenvalues).
        let report = allocations_in(|| {
            std::hint::black_box(ctrl.damping_report());
        });
        (run, report)
    };
    let ((short, report), (long, _)) = (count(0.1), count(2.0));
    assert_eq!(short, long, "{short} allocations in 0.1 s, {long} in 2 s");
    // At most 3 for the loop itself, 1 for the sea's synthesis, and the damping report's.
    assert!(
        short <= 4 + report,
        "{short} allocations per run, {report} of them the damping report's"
    );
}
