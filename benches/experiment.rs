//! The full 10 s step experiment: plant at 10 kHz, control at 1 kHz (one run with the
//! stabilizer, controllers trained beforehand), on the ideal loop and with the whole
//! test-bed preset, and the whole example's work (training both fuzzy controllers and
//! running both runs).

use basedamp::control::{BaseEstimator, CompositeController, FilteredDifference, Measurement};
use basedamp::experiments::{BaseRate, PaperExperiment};
use basedamp::model::State;
use basedamp::reference::Reference;
use basedamp::reference::StepPulse;
use basedamp::sim::{CarriedTrigRk4, PlantStepper};
use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{SVector, Vector2};
use std::hint::black_box;

fn experiment(c: &mut Criterion) {
    let e = PaperExperiment::default();
    let tracking = e.fuzzy_tracking().unwrap();
    let traj = StepPulse::paper(SVector::zeros());
    let x0 = State::at_rest(Vector2::zeros(), SVector::zeros());
    let mut g = c.benchmark_group("experiment");
    g.sample_size(10);
    g.bench_function("step_10s_one_run", |b| {
        b.iter(|| e.run(&tracking, &traj, x0, 10.0, true).unwrap())
    });
    // The whole test-bed preset: lag and delay (the plant stepped one plant step at a
    // time), friction (the general chain), a noisy displacement sensor, the filtered
    // difference, encoders; and the same with the Kalman estimate instead.
    let testbed = e.clone().with_testbed();
    g.bench_function("step_10s_one_run_testbed", |b| {
        b.iter(|| testbed.run(&tracking, &traj, x0, 10.0, true).unwrap())
    });
    let mut kalman = testbed.clone();
    kalman.design.base_rate = BaseRate::Kalman { process_noise: 0.5 };
    g.bench_function("step_10s_one_run_testbed_kalman", |b| {
        b.iter(|| kalman.run(&tracking, &traj, x0, 10.0, true).unwrap())
    });
    g.bench_function("step_example_train_and_both_runs", |b| {
        b.iter(|| e.step().unwrap())
    });
    g.finish();
}

/// One control period's stages, at a state the step experiment passes through: the plant's
/// ten RK4 steps (held torque in one call on the ideal loop; ten single-step calls under
/// the preset's lagging actuators, on the plant with friction), the experiments' controller
/// (two fuzzy slow parts, relative-rate stabilizer), and the two estimators. What a run
/// costs beyond 10 000 of these is the loop's own (measuring, actuators, recording).
fn stages(c: &mut Criterion) {
    let e = PaperExperiment::default();
    let tracking = e.fuzzy_tracking().unwrap();
    let model = e.build_model().unwrap();
    let ideal = e.build_plant().unwrap();
    let with_friction = e
        .clone()
        .with_testbed()
        .truth_paper()
        .closed_form()
        .unwrap();
    let s = State {
        q: Vector2::new(0.6, 0.8),
        xb: SVector::<f64, 1>::new(1e-3),
        qd: Vector2::new(1.5, -2.0),
        xbd: SVector::<f64, 1>::new(0.05),
    };
    let tau = Vector2::new(0.4, 0.1);
    let f_d = |_t: f64| SVector::<f64, 1>::zeros();
    let mut g = c.benchmark_group("loop_stages");
    g.bench_function("plant_10_steps_held", |b| {
        let mut stepper = CarriedTrigRk4::new();
        b.iter(|| {
            let mut x = black_box(s);
            stepper
                .steps(&ideal, &mut x, 0.0, &tau, &f_d, 1e-4, 10)
                .unwrap();
            x
        })
    });
    g.bench_function("plant_10_single_steps_friction", |b| {
        let mut stepper = CarriedTrigRk4::new();
        b.iter(|| {
            let mut x = black_box(s);
            for i in 0..10 {
                let t = i as f64 * 1e-4;
                stepper
                    .steps(&with_friction, &mut x, t, &tau, &f_d, 1e-4, 1)
                    .unwrap();
            }
            x
        })
    });
    let ctrl = CompositeController::new(&model, &tracking, e.design.stabilizer);
    let r = Reference::hold(Vector2::new(1.0, 1.0));
    g.bench_function("controller_fuzzy_relative_rate", |b| {
        b.iter(|| ctrl.step(black_box(&s), &r))
    });
    let m = Measurement {
        xbd: None,
        ..Measurement::exact(&s)
    };
    let qdd = Vector2::new(0.5, -0.3);
    g.bench_function("estimator_filtered_difference", |b| {
        let mut f = FilteredDifference::<1>::new(60.0).unwrap();
        let mut t = 0.0;
        b.iter(|| {
            t += 1e-3;
            f.estimate(t, black_box(&m), &qdd)
        })
    });
    g.bench_function("estimator_kalman", |b| {
        let mut k = e.kalman(0.5).unwrap();
        let mut t = 0.0;
        b.iter(|| {
            t += 1e-3;
            k.estimate(t, black_box(&m), &qdd)
        })
    });
    g.finish();
}

criterion_group!(benches, experiment, stages);
criterion_main!(benches);
