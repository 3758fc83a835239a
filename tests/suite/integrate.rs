//! RK4 convergence order on the plant, early stop, and divergence reporting.

use basedamp::integrate::IntegrationError;
use basedamp::integrate::{Flow, OdeState, integrate};
use basedamp::model::{SeedPaper, State};
use basedamp::sim::DrivenPlant;
use nalgebra::{SVector, Vector1, Vector2};

fn run(h: f64) -> State<2, 1> {
    let plant = SeedPaper::default().build().unwrap();
    let s0 = State {
        q: Vector2::new(0.3, 1.2),
        xb: Vector1::new(0.02),
        qd: Vector2::new(1.0, -2.0),
        xbd: Vector1::new(0.0),
    };
    let sys = DrivenPlant::unexcited(&plant, Vector2::new(0.2, -0.1));
    integrate(&sys, 0.0, s0, 1.0, h, |_t, _s: &State<2, 1>| Flow::Continue)
        .unwrap()
        .x
}

fn distance(a: &State<2, 1>, b: &State<2, 1>) -> f64 {
    let mut d = *a;
    d.axpy(-1.0, b);
    d.to_vec().iter().fold(0.0f64, |m, v| m.max(v.abs()))
}

#[test]
fn global_error_is_fourth_order() {
    let reference = run(1e-4);
    let e: Vec<f64> = [8e-3, 4e-3, 2e-3]
        .iter()
        .map(|&h| distance(&run(h), &reference))
        .collect();
    let o1 = (e[0] / e[1]).log2();
    let o2 = (e[1] / e[2]).log2();
    println!("errors {e:?}, orders {o1:.3} {o2:.3}");
    assert!((o1 - 4.0).abs() < 0.25 && (o2 - 4.0).abs() < 0.25);
}

#[test]
fn last_partial_step_lands_on_the_end() {
    let f = |_t: f64, _x: &SVector<f64, 1>, dx: &mut SVector<f64, 1>| dx[0] = 1.0;
    let out = integrate(
        &f,
        0.0,
        SVector::<f64, 1>::zeros(),
        1.05,
        0.1,
        |_t, _x: &_| Flow::Continue,
    )
    .unwrap();
    assert_eq!(out.steps, 11);
    assert_eq!(out.t, 1.05);
    assert!((out.x[0] - 1.05).abs() < 1e-14);
}

#[test]
fn observer_stops_early() {
    let f = |_t: f64, x: &SVector<f64, 1>, dx: &mut SVector<f64, 1>| dx[0] = -x[0];
    let out = integrate(
        &f,
        0.0,
        SVector::<f64, 1>::new(1.0),
        10.0,
        0.01,
        |t, _x: &_| {
            if t >= 0.5 { Flow::Stop } else { Flow::Continue }
        },
    )
    .unwrap();
    assert!(out.stopped_early);
    assert_eq!(out.steps, 50);
}

#[test]
fn divergence_names_time_and_state() {
    // ẋ = x², x(0) = 1 blows up at t = 1.
    let f = |_t: f64, x: &SVector<f64, 1>, dx: &mut SVector<f64, 1>| dx[0] = x[0] * x[0];
    let err = integrate(
        &f,
        0.0,
        SVector::<f64, 1>::new(1.0),
        2.0,
        0.01,
        |_t, _x: &_| Flow::Continue,
    )
    .unwrap_err();
    match &err {
        IntegrationError::Diverged {
            time,
            state,
            last_finite_state,
        } => {
            assert!(*time > 0.9 && *time < 1.2, "time {time}");
            assert!(!state[0].is_finite());
            assert!(last_finite_state[0].is_finite());
        }
        other => panic!("unexpected {other:?}"),
    }
    assert!(err.to_string().contains("diverged at t ="));
}

#[test]
fn bad_steps_are_errors() {
    let f = |_t: f64, _x: &SVector<f64, 1>, dx: &mut SVector<f64, 1>| dx[0] = 0.0;
    for (h, t_end) in [
        (0.0, 1.0),
        (-0.1, 1.0),
        (f64::NAN, 1.0),
        (0.1, f64::INFINITY),
        (0.1, -1.0),
    ] {
        let r = integrate(
            &f,
            0.0,
            SVector::<f64, 1>::zeros(),
            t_end,
            h,
            |_t, _x: &_| Flow::Continue,
        );
        assert!(
            matches!(r, Err(IntegrationError::BadStep { .. })),
            "h {h} t_end {t_end}"
        );
    }
}

#[test]
fn plant_blowing_up_is_reported_not_panicking() {
    // A huge torque on a stiff base with a coarse step makes RK4 unstable.
    let plant = SeedPaper {
        kb: 1e9,
        ..SeedPaper::default()
    }
    .build()
    .unwrap();
    let sys = DrivenPlant::unexcited(&plant, Vector2::new(1e3, -1e3));
    let r = integrate(
        &sys,
        0.0,
        State::at_rest(Vector2::new(0.0, 0.5), Vector1::new(0.0)),
        5.0,
        0.01,
        |_t, _s: &State<2, 1>| Flow::Continue,
    );
    assert!(matches!(r, Err(IntegrationError::Diverged { .. })), "{r:?}");
}
