//! The composite controller in closed loop: Tikhonov's theorem (the full solution stays O(ε)
//! close to the reduced one when the boundary layer is exponentially stable), the faster
//! decay of the base oscillation with the stabilizer, and tracking at several (N, P).

use crate::common;

use basedamp::control::{CompositeController, FastGain, Pd, Stabilizer};
use basedamp::integrate::{Flow, integrate};
use basedamp::model::{BaseManipulator, PlanarArmOnBase, PlanarBase, SeedPaper, State};
use basedamp::perturbation::TimeScale;
use basedamp::reference::Reference;
use basedamp::sim::ClosedLoop;
use nalgebra::{SVector, Vector1, Vector2};

const H: f64 = 1e-4;

fn nan_torque<const N: usize>() -> SVector<f64, N> {
    SVector::repeat(f64::NAN)
}

struct Run {
    /// max |q − q̄| over the run.
    slow_error: f64,
    /// max |ξ − ξ̄| = κ |x_b − x̄_b| after the boundary layer (t ≥ 0.5 s).
    fast_error: f64,
    epsilon: f64,
}

/// Full plant under the composite controller against the slow system q̄̈ = ū(q̄).
fn tikhonov_run(k: i32, stabilized: bool) -> Run {
    // The base damping C_b is held at its Table 1 value (2% of critical at k = 0), so the
    // damping ratio falls as the stiffness rises: the open-loop boundary layer gets no help.
    let damping_ratio = 0.02 / 2f64.powi(k);
    let plant = SeedPaper {
        kb: 800.0 * 4f64.powi(k),
        damping_ratio,
        ..SeedPaper::default()
    }
    .build()
    .unwrap();
    let q0 = Vector2::new(0.2, 0.3);
    let target = Reference::hold(Vector2::new(0.8, 1.0));
    let ts = TimeScale::of(&plant, &q0).unwrap();
    let pd = Pd::from_poles(5.0, 1.0);
    // Fast gains scaled with 1/ε so the fast damping ratio stays 0.7.
    let stabilizer = if stabilized {
        Stabilizer::paper(FastGain::PolePlacement {
            omega: ts.kappa().sqrt(),
            zeta: 0.7,
        })
        .unwrap()
    } else {
        Stabilizer::off()
    };
    let ctrl = CompositeController::new(&plant, pd, stabilizer);
    let law = |_t: f64, s: &State<2, 1>| ctrl.step(s, &target).map_or(nan_torque(), |o| o.tau);
    let sys = ClosedLoop::unexcited(&plant, law);

    // The slow system, integrated on the same grid.
    let slow = |_t: f64, x: &SVector<f64, 4>, dx: &mut SVector<f64, 4>| {
        let q = Vector2::new(x[0], x[1]);
        let qd = Vector2::new(x[2], x[3]);
        let u = basedamp::control::TrackingController::slow_control(
            &pd,
            &(target.q - q),
            &(-qd),
            &target,
        );
        *dx = SVector::<f64, 4>::new(x[2], x[3], u[0], u[1]);
    };
    let mut slow_path = Vec::new();
    integrate(
        &slow,
        0.0,
        SVector::<f64, 4>::new(q0[0], q0[1], 0.0, 0.0),
        2.0,
        H,
        |_t, x: &SVector<f64, 4>| {
            slow_path.push(Vector2::new(x[0], x[1]));
            Flow::Continue
        },
    )
    .unwrap();

    let mut i = 0;
    let (mut slow_error, mut fast_error) = (0.0f64, 0.0f64);
    integrate(
        &sys,
        0.0,
        State::at_rest(q0, Vector1::zeros()),
        2.0,
        H,
        |t: f64, s: &State<2, 1>| {
            slow_error = slow_error.max((s.q - slow_path[i]).amax());
            if t >= 0.5 {
                let out = ctrl.step(s, &target).unwrap();
                fast_error = fast_error.max(ts.kappa() * out.eta.amax());
            }
            i += 1;
            Flow::Continue
        },
    )
    .unwrap();
    Run {
        slow_error,
        fast_error,
        epsilon: ts.epsilon(),
    }
}

#[test]
fn tikhonov_full_solution_is_order_epsilon_close_to_the_reduced_one() {
    let on: Vec<Run> = (0..5).map(|k| tikhonov_run(k, true)).collect();
    let eps: Vec<f64> = on.iter().map(|r| r.epsilon).collect();
    let slow: Vec<f64> = on.iter().map(|r| r.slow_error).collect();
    let fast: Vec<f64> = on.iter().map(|r| r.fast_error).collect();
    let s_slow = common::log_log_slope(&eps, &slow);
    let s_fast = common::log_log_slope(&eps, &fast);
    println!(
        "ε {eps:?}\nmax|q − q̄| {slow:?} slope {s_slow:.3}\nmax|ξ − ξ̄| (t ≥ 0.5 s) {fast:?} slope {s_fast:.3}"
    );
    assert!(s_slow >= 0.9, "slow slope {s_slow}");
    assert!(s_fast >= 0.9, "fast slope {s_fast}");

    // Negative control: without the stabilizer the boundary layer is not exponentially
    // stable (2% base damping), so the fast variable does not converge to the slow manifold.
    // (The joints still follow q̄ exactly: with exact feedback linearization, q̈ = ū.)
    let off: Vec<Run> = (0..5).map(|k| tikhonov_run(k, false)).collect();
    let fast_off: Vec<f64> = off.iter().map(|r| r.fast_error).collect();
    let s_off = common::log_log_slope(&eps, &fast_off);
    println!("stabilizer off: max|ξ − ξ̄| {fast_off:?} slope {s_off:.3}");
    assert!(
        s_off < 0.3,
        "without the stabilizer the fast error should not shrink with ε"
    );
    assert!(fast_off[4] > 20.0 * fast[4]);
}

/// The time after which |x_b| stays below 5% of its first peak.
fn settling_time(samples: &[(f64, f64)]) -> f64 {
    let mut first_peak = 0.0;
    for w in samples.windows(3) {
        if w[1].1.abs() >= w[0].1.abs() && w[1].1.abs() >= w[2].1.abs() && w[1].1.abs() > 1e-9 {
            first_peak = w[1].1.abs();
            break;
        }
    }
    samples
        .iter()
        .rev()
        .find(|(_, x)| x.abs() > 0.05 * first_peak)
        .map_or(0.0, |(t, _)| *t)
}

fn step_response<M: BaseManipulator<N, P>, const N: usize, const P: usize>(
    plant: &M,
    stabilizer: Stabilizer<N, P>,
    q0: SVector<f64, N>,
    step: f64,
    slow_omega: f64,
    t_end: f64,
) -> (Vec<(f64, f64)>, f64) {
    let target = Reference::hold(q0.add_scalar(step));
    let ctrl = CompositeController::new(plant, Pd::from_poles(slow_omega, 1.0), stabilizer);
    let law = |_t: f64, s: &State<N, P>| ctrl.step(s, &target).map_or(nan_torque(), |o| o.tau);
    let sys = ClosedLoop::unexcited(plant, law);
    let mut samples = Vec::new();
    let end = integrate(
        &sys,
        0.0,
        State::at_rest(q0, SVector::zeros()),
        t_end,
        H,
        |t: f64, s: &State<N, P>| {
            samples.push((t, s.xb.norm()));
            Flow::Continue
        },
    )
    .unwrap();
    (samples, (end.x.q - target.q).amax())
}

#[test]
fn stabilizer_makes_the_base_settle_five_times_faster() {
    let plant = SeedPaper::default().build().unwrap();
    let q0 = Vector2::zeros();
    let ts = TimeScale::of(&plant, &q0).unwrap();
    // The slow loop at 3 rad/s, a fifth of the base frequency (15 rad/s): the two-time-scale
    // premise. Closer (5 rad/s) the stabilizer's joint motion feeds back through the slow
    // loop (gain ≈ 2ζ ω_slow/ω_fast) and the ratio drops to about 5.
    let (off, _) = step_response(&plant, Stabilizer::off(), q0, 1.0, 3.0, 15.0);
    let (on, err) = step_response(
        &plant,
        Stabilizer::paper(FastGain::PolePlacement {
            omega: ts.kappa().sqrt(),
            zeta: 0.7,
        })
        .unwrap(),
        q0,
        1.0,
        3.0,
        15.0,
    );
    let (t_off, t_on) = (settling_time(&off), settling_time(&on));
    println!(
        "5% settling of x_b: {t_off:.3} s without, {t_on:.3} s with the stabilizer, ratio {:.1}",
        t_off / t_on
    );
    assert!(t_off > 5.0 * t_on);
    assert!(err < 1e-6, "tracking error {err}");
}

fn rms(samples: &[(f64, f64)], from: f64) -> f64 {
    let tail: Vec<f64> = samples
        .iter()
        .filter(|(t, _)| *t >= from)
        .map(|(_, x)| x * x)
        .collect();
    (tail.iter().sum::<f64>() / tail.len() as f64).sqrt()
}

/// A chain in a horizontal plane (gravity normal to it, as for an arm on a ship's deck)
/// on the mixed base of translations and rotations, stiff enough that the base modes lie
/// well above the slow loop.
fn horizontal<const N: usize, const P: usize>() -> PlanarArmOnBase<N, P> {
    let m = common::mixed_model::<N, P>();
    let base = PlanarBase {
        stiffness: m.base().stiffness * 4.0,
        own_weight: SVector::zeros(),
        ..*m.base()
    };
    PlanarArmOnBase::new(*m.links(), base, Vector2::zeros()).unwrap()
}

fn multi_dof<const N: usize, const P: usize>() {
    let plant = horizontal::<N, P>();
    let q0 = SVector::<f64, N>::from_fn(|i, _| 0.3 + 0.2 * i as f64);
    let ts = TimeScale::of(&plant, &q0).unwrap();
    let (off, _) = step_response(&plant, Stabilizer::off(), q0, 0.5, 5.0, 4.0);
    let (on, err) = step_response(
        &plant,
        Stabilizer::paper(FastGain::Damping { zeta: 0.7 }).unwrap(),
        q0,
        0.5,
        5.0,
        4.0,
    );
    let (r_off, r_on) = (rms(&off, 2.0), rms(&on, 2.0));
    println!(
        "({N},{P}) lowest base frequency {:.1} rad/s; base rms over 2–4 s: {r_off:.3e} without, {r_on:.3e} with; tracking error {err:.1e}",
        ts.kappa().sqrt()
    );
    assert!(err < 1e-3, "tracking error {err}");
    assert!(r_on < 0.1 * r_off);
}

#[test]
fn composite_control_at_3_2() {
    multi_dof::<3, 2>();
}

#[test]
fn composite_control_at_6_3() {
    multi_dof::<6, 3>();
}
