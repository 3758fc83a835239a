//! The loop on a support that moves by itself: a rigid deck carries the base exactly, the
//! springs' stepper is the plain loop with the support's pull as its excitation, the mount's
//! load is logged per sample with the deck's period, and none of it allocates per step.

use crate::common::counting::allocations_in;
use crate::common::mixed_model;
use crate::model::spatial::random_model;

use basedamp::control::{Command, ControlError, Controller, Measurement};
use basedamp::experiments::metrics::load_summary;
use basedamp::model::{BaseManipulator, Mounting, State, SupportMotion, SupportState};
use basedamp::reference::Reference;
use basedamp::sim::observe::{Observer, Record};
use basedamp::sim::{
    Excitation, LoopOptions, MountLog, PlantStepper, Rk4Stepper, Sample, Seen, SupportStepper,
    Testbed, no_excitation, simulate, simulate_with,
};
use nalgebra::SVector;
use std::f64::consts::TAU;
use std::sync::Arc;

/// Joint PD about the reference with the gravity of the controller's model at the measured
/// state (its base part the measured one).
struct HoldPd<'a, M> {
    model: &'a M,
    kp: f64,
    kd: f64,
}

impl<M: BaseManipulator<N, P>, const N: usize, const P: usize> Controller<N, P> for HoldPd<'_, M> {
    type Diagnostics = ();

    fn control(
        &mut self,
        _t: f64,
        m: &Measurement<N, P>,
        r: &Reference<N>,
    ) -> Result<Command<N>, ControlError> {
        let at = State::at_rest(m.q, m.xb);
        let g = self.model.bias(&at).arm.gravity;
        Ok(Command::torque(g + (r.q - m.q) * self.kp - m.qd * self.kd))
    }
}

/// A heaving deck: DOF `dof` moves as `a sin(2π t / period)`, the others stay.
fn heave<const P: usize>(
    dof: usize,
    a: f64,
    period: f64,
) -> impl Fn(f64) -> SupportState<P> + Copy {
    move |t| {
        let w = TAU / period;
        let (sin, cos) = (w * t).sin_cos();
        let mut s = SupportState::at_rest();
        s.position[dof] = a * sin;
        s.velocity[dof] = a * w * cos;
        s.acceleration[dof] = -a * w * w * sin;
        s
    }
}

fn testbed<const N: usize, const P: usize>(duration: f64) -> Testbed<N, P> {
    Testbed::ideal(LoopOptions {
        duration,
        plant_step: 5e-4,
        ..LoopOptions::default()
    })
}

/// On a rigid deck the base state is the deck's at every sample, and the arm held still
/// loads its mount with its weight plus its mass times the deck's acceleration, at the
/// deck's period.
#[test]
fn a_rigid_deck_carries_the_base_and_loads_the_mount_at_its_period() {
    let model = random_model::<3, 6>(17, true, false);
    let (amplitude, period) = (0.4, 2.5);
    let deck = heave::<6>(2, amplitude, period);
    let q = SVector::from([0.3, -0.5, 0.4]);
    let x0 = deck.at(0.0).carrying(&q, &SVector::zeros());
    let mut ctrl = HoldPd {
        model: &model,
        kp: 4000.0,
        kd: 150.0,
    };
    let mounting = Mounting::Rigid(&deck);
    let mut log = (Record::new(), MountLog::generalized(&model, mounting));
    let bed = testbed::<3, 6>(10.0);
    simulate_with(
        &model,
        &mut SupportStepper::new(mounting),
        &mut ctrl,
        &Reference::hold(q),
        x0,
        &bed,
        &mut log,
    )
    .unwrap();
    let (record, loads) = log;
    for s in record.samples() {
        let d = deck.at(s.t);
        assert!((s.state.xb - d.position).amax() < 1e-12, "t = {}", s.t);
        assert!((s.state.xbd - d.velocity).amax() < 1e-12, "t = {}", s.t);
    }
    let worst = record
        .samples()
        .iter()
        .map(|s| (s.state.q - q).amax())
        .fold(0.0, f64::max);
    assert!(worst < 2e-3, "the arm held within {worst} rad");
    // The heave row: the arm's mass times (g − ẍ_s) along the heave axis, fluctuating as
    // m ω² a sin(ω t) about the weight's component.
    let heave_row: Vec<f64> = loads.loads().iter().map(|(_, f)| f[2]).collect();
    let summary = load_summary(heave_row.iter().copied(), 1e-3).unwrap();
    let dominant = summary.dominant_period.unwrap();
    assert!(
        (dominant / period - 1.0).abs() < 0.01,
        "{dominant} s against {period} s"
    );
    let mass: f64 =
        model.arm().root.mass + model.arm().links.iter().map(|l| l.body.mass).sum::<f64>();
    let w = TAU / period;
    let expected = mass * w * w * amplitude / 2f64.sqrt();
    assert!(
        (summary.fluctuation / expected - 1.0).abs() < 0.05,
        "fluctuation {} N against {expected} N",
        summary.fluctuation
    );
    // The same run's wrench in the mount frame: its force has the heave row's magnitude
    // bound and its mean is the weight (the deck's mean acceleration is zero).
    let mut wrenches = MountLog::wrench(&model, mounting);
    simulate_with(
        &model,
        &mut SupportStepper::new(mounting),
        &mut ctrl,
        &Reference::hold(q),
        x0,
        &bed,
        &mut wrenches,
    )
    .unwrap();
    let weight = mass * model.gravity().norm();
    let n = wrenches.loads().len() as f64;
    let mean_force = wrenches
        .loads()
        .iter()
        .map(|(_, w)| w.force)
        .sum::<nalgebra::Vector3<f64>>()
        / n;
    assert!(
        (mean_force.norm() / weight - 1.0).abs() < 0.01,
        "{mean_force} vs {weight} N"
    );
}

/// Springs to a support at rest are the plain loop, bit for bit; springs to a moving
/// support are the plain loop with the support's pull `K_b x_s + C_b ẋ_s` as its
/// excitation.
#[test]
fn springs_to_a_support_are_the_plain_loop_with_the_supports_pull() {
    let model = mixed_model::<3, 2>();
    let q = SVector::from([0.4, -0.3, 0.6]);
    let x0 = State::at_rest(q, SVector::zeros());
    let mut ctrl = HoldPd {
        model: &model,
        kp: 300.0,
        kd: 20.0,
    };
    let bed = testbed::<3, 2>(2.0);
    let plain = simulate(
        &model,
        &mut Rk4Stepper,
        &mut ctrl,
        &Reference::hold(q),
        x0,
        &bed,
    )
    .unwrap();
    let still = simulate(
        &model,
        &mut SupportStepper::new(Mounting::fixed()),
        &mut ctrl,
        &Reference::hold(q),
        x0,
        &bed,
    )
    .unwrap();
    assert_eq!(plain, still);

    let deck = heave::<2>(1, 0.05, 0.8);
    let (k, c) = (*model.base_stiffness(), *model.base_damping());
    let pulled = Testbed {
        excitation: Excitation::Custom(Arc::new(move |t| deck.at(t).spring_force(&k, &c))),
        ..testbed::<3, 2>(2.0)
    };
    let through_excitation = simulate(
        &model,
        &mut Rk4Stepper,
        &mut ctrl,
        &Reference::hold(q),
        x0,
        &pulled,
    )
    .unwrap();
    let on_support = simulate(
        &model,
        &mut SupportStepper::new(Mounting::Springs(&deck)),
        &mut ctrl,
        &Reference::hold(q),
        x0,
        &bed,
    )
    .unwrap();
    let moved = on_support
        .iter()
        .map(|s| s.state.xb.amax())
        .fold(0.0, f64::max);
    assert!(moved > 1e-3, "the support moves the base ({moved})");
    for (a, b) in through_excitation.iter().zip(&on_support) {
        assert!(
            (a.state.xb - b.state.xb).amax() <= 1e-12 * moved,
            "t = {}",
            a.t
        );
        assert!((a.state.q - b.state.q).amax() <= 1e-12, "t = {}", a.t);
    }
}

#[test]
fn support_steps_and_mount_logging_allocate_nothing() {
    let model = mixed_model::<3, 2>();
    let deck = heave::<2>(0, 0.05, 0.8);
    let mut x = deck
        .at(0.0)
        .carrying(&SVector::from([0.4, -0.3, 0.6]), &SVector::zeros());
    let tau = SVector::from([1.0, 0.5, -0.2]);
    for mounting in [Mounting::Rigid(&deck), Mounting::Springs(&deck)] {
        let mut stepper = SupportStepper::new(mounting);
        let mut log = MountLog::generalized(&model, mounting);
        Observer::<3, 2>::start(&mut log, 100).unwrap();
        let sample = Sample {
            t: 0.0,
            state: x,
            q_d: x.q,
            tau_command: tau,
            tau,
            diagnostics: (),
            f_d: SVector::zeros(),
            tip: Default::default(),
            tip_d: Default::default(),
            seen: Seen::exact(&x),
        };
        let n = allocations_in(|| {
            for k in 0..100 {
                stepper
                    .steps(
                        &model,
                        &mut x,
                        k as f64 * 1e-3,
                        &tau,
                        &no_excitation::<2>,
                        1e-4,
                        10,
                    )
                    .unwrap();
                log.observe(&Sample {
                    t: k as f64 * 1e-3,
                    state: x,
                    ..sample
                });
            }
        });
        assert_eq!(n, 0);
        assert_eq!(log.loads().len(), 100);
    }
}

/// [`HoldPd`] keeping every base acceleration its accelerometer reads.
struct Reading<'a, M> {
    hold: HoldPd<'a, M>,
    read: Vec<(f64, SVector<f64, 6>)>,
}

impl<M: BaseManipulator<3, 6>> Controller<3, 6> for Reading<'_, M> {
    type Diagnostics = ();

    fn control(
        &mut self,
        t: f64,
        m: &Measurement<3, 6>,
        r: &Reference<3>,
    ) -> Result<Command<3>, ControlError> {
        self.read.push((t, m.xbdd.expect("an accelerometer")));
        self.hold.control(t, m, r)
    }
}

/// A base accelerometer on a moving support reads the base's acceleration through the
/// mounting: on a rigid deck, the deck's own (in closed form), not the free plant's.
#[test]
fn an_accelerometer_on_a_rigid_deck_reads_the_decks_acceleration() {
    let model = random_model::<3, 6>(17, true, false);
    let deck = heave::<6>(2, 0.4, 2.5);
    let q = SVector::from([0.3, -0.5, 0.4]);
    let mut reading = Reading {
        hold: HoldPd {
            model: &model,
            kp: 4000.0,
            kd: 150.0,
        },
        read: Vec::new(),
    };
    let bed = Testbed {
        sensors: basedamp::sim::Sensors {
            accelerometer: Some(0.0),
            base_rate: Some(0.0),
            ..Default::default()
        },
        ..testbed::<3, 6>(2.0)
    };
    simulate(
        &model,
        &mut SupportStepper::new(Mounting::Rigid(&deck)),
        &mut reading,
        &Reference::hold(q),
        deck.at(0.0).carrying(&q, &SVector::zeros()),
        &bed,
    )
    .unwrap();
    let peak = 0.4 * (TAU / 2.5).powi(2);
    assert_eq!(reading.read.len(), 2001);
    for (t, xbdd) in &reading.read {
        let want = deck.at(*t).acceleration;
        assert!(
            (xbdd - want).amax() <= 1e-9 * peak,
            "t = {t}: {xbdd} vs {want}"
        );
    }
}
