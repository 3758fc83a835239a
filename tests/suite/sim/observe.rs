//! The loop's observers: a record equals the run, a decimated record is the run's every
//! k-th sample, a streamed CSV equals the in-memory one byte for byte, an early stop ends
//! the run where it says, a record too large is refused before anything runs, and a
//! streamed run allocates nothing per sample (its memory does not grow with its length).

use crate::common::counting::allocations_in;
use basedamp::control::{
    CompositeController, ControlOutput, Estimated, FilteredDifference, Pd, Stabilizer,
};
use basedamp::experiments::output::csv;
use basedamp::integrate::Flow;
use basedamp::model::{AppendixA, SeedPaper, State};
use basedamp::reference::StepPulse;
use basedamp::sim::observe::{Columns, CsvLog, Every, Observer, Progress, Record};
use basedamp::sim::{
    CarriedTrigRk4, Excitation, LoopOptions, RunEnd, Sample, Seen, Sensors, SimulationError,
    Testbed, simulate, simulate_with,
};
use nalgebra::{Vector1, Vector2};

fn plant() -> AppendixA {
    SeedPaper::default().closed_form().unwrap()
}

/// The step experiment's controller: PD slow part, the stabilizer at ζ = 0.3.
fn composite(plant: &AppendixA) -> CompositeController<&AppendixA, Pd<2>, 2, 1> {
    CompositeController::new(
        plant,
        Pd::from_poles(8.0, 1.0),
        Stabilizer::damping(0.3).unwrap(),
    )
}

/// The step experiment's loop (composite controller, PD slow part, stabilizer), with a
/// sinusoidal base force so that every column moves.
fn testbed(duration: f64) -> Testbed<2, 1> {
    Testbed {
        timing: LoopOptions {
            duration,
            ..LoopOptions::default()
        },
        excitation: Excitation::sinusoid(Vector1::new(1.0), 2.4, 0.3).unwrap(),
        ..Testbed::default()
    }
}

fn observed<O: Observer<2, 1, ControlOutput<2, 1>> + ?Sized>(
    duration: f64,
    observer: &mut O,
) -> Result<RunEnd<2, 1>, SimulationError> {
    let plant = plant();
    let mut controller = composite(&plant);
    let pulse = StepPulse::paper(Vector2::new(0.0, 0.5));
    simulate_with(
        &plant,
        &mut CarriedTrigRk4::new(),
        &mut controller,
        &pulse,
        State::at_rest(Vector2::new(0.0, 0.5), Vector1::zeros()),
        &testbed(duration),
        observer,
    )
}

fn full(duration: f64) -> Vec<Sample<2, 1, ControlOutput<2, 1>>> {
    let plant = plant();
    let mut controller = composite(&plant);
    simulate(
        &plant,
        &mut CarriedTrigRk4::new(),
        &mut controller,
        &StepPulse::paper(Vector2::new(0.0, 0.5)),
        State::at_rest(Vector2::new(0.0, 0.5), Vector1::zeros()),
        &testbed(duration),
    )
    .unwrap()
}

#[test]
fn a_record_and_its_decimation_are_the_run_and_its_every_kth_sample() {
    let all = full(1.0);
    assert_eq!(all.len(), 1001);
    let mut record = Record::new();
    let end = observed(1.0, &mut record).unwrap();
    assert_eq!(record.samples(), &all[..]);
    assert_eq!((end.samples, end.stopped_early), (1001, false));
    assert_eq!((end.t, end.state), (all[1000].t, all[1000].state));
    let mut every = Every::new(7, Record::new());
    observed(1.0, &mut every).unwrap();
    let kept: Vec<Sample<2, 1, ControlOutput<2, 1>>> = all.iter().step_by(7).copied().collect();
    assert_eq!(every.into_inner().samples(), &kept[..]);
}

#[test]
fn a_streamed_csv_equals_the_recorded_one_byte_for_byte() {
    let mut log = CsvLog::new(Vec::new());
    observed(0.5, &mut log).unwrap();
    let streamed = String::from_utf8(log.finish().unwrap()).unwrap();
    assert_eq!(streamed, csv(&full(0.5), Columns::Truth));
    assert_eq!(streamed.lines().count(), 1 + 501);
}

#[test]
fn an_observer_stops_the_run_at_the_sample_it_names() {
    let all = full(1.0);
    // The first sample whose base displacement leaves ±0.5 mm.
    let first = all.iter().position(|s| s.state.xb[0].abs() > 5e-4).unwrap();
    assert!(first > 10 && first < 1000, "{first}");
    let mut seen = Vec::new();
    let mut bound = |s: &Sample<2, 1, ControlOutput<2, 1>>| {
        seen.push(*s);
        if s.state.xb[0].abs() > 5e-4 {
            Flow::Stop
        } else {
            Flow::Continue
        }
    };
    let end = observed(1.0, &mut bound).unwrap();
    assert_eq!(end.samples, first + 1);
    assert!(end.stopped_early);
    assert_eq!(end.state, all[first].state);
    assert_eq!(seen, all[..=first]);
}

#[test]
fn both_observers_of_a_pair_see_every_sample_and_either_stops_the_run() {
    let mut count = 0usize;
    let mut reports = Vec::new();
    {
        let counter = |_: &Sample<2, 1, ControlOutput<2, 1>>| {
            count += 1;
            if count == 300 {
                Flow::Stop
            } else {
                Flow::Continue
            }
        };
        let progress = Progress::new(100, |seen, total| reports.push((seen, total)));
        let end = observed(1.0, &mut (counter, progress)).unwrap();
        assert_eq!((end.samples, end.stopped_early), (300, true));
    }
    assert_eq!(count, 300);
    assert_eq!(reports, [(100, 1001), (200, 1001), (300, 1001)]);
}

#[test]
fn a_record_too_large_is_refused_before_the_run_with_its_size() {
    let bytes = std::mem::size_of::<Sample<2, 1, ControlOutput<2, 1>>>();
    let mut started = false;
    let watch = |_: &Sample<2, 1, ControlOutput<2, 1>>| {
        started = true;
        Flow::Continue
    };
    // The pair refuses at `start`, before the first sample.
    let mut pair = (Record::with_limit(1000 * bytes), watch);
    match observed(1.0, &mut pair) {
        Err(SimulationError::RecordTooLarge {
            samples,
            bytes: b,
            limit,
        }) => {
            assert_eq!(samples, 1001);
            assert_eq!(b, (1001 * bytes) as f64);
            assert_eq!(limit, (1000 * bytes) as f64);
        }
        other => panic!("{other:?}"),
    }
    drop(pair);
    assert!(!started, "the run started");
    // One sample less fits.
    let mut fits = Record::with_limit(1001 * bytes);
    assert!(observed(1.0, &mut fits).is_ok());
}

#[test]
fn a_streamed_run_allocates_nothing_per_sample() {
    let streamed = |duration: f64| {
        allocations_in(|| {
            let log = Every::new(10, CsvLog::new(std::io::sink()));
            let mut pair = (log, Progress::new(250, |_, _| {}));
            observed(duration, &mut pair).unwrap();
            pair.0.into_inner().finish().unwrap();
        })
    };
    // What a run allocates (the actuators' delay line, the controller's set-up) does not
    // depend on how long it runs.
    let short = streamed(0.5);
    let long = streamed(2.0);
    assert_eq!(short, long, "0.5 s: {short} allocations, 2 s: {long}");
    // The count sees an observer that does allocate per sample.
    let growing = |duration: f64| {
        allocations_in(|| {
            let mut kept: Vec<Box<Sample<2, 1, ControlOutput<2, 1>>>> = Vec::new();
            observed(duration, &mut |s: &Sample<2, 1, ControlOutput<2, 1>>| {
                kept.push(Box::new(*s));
                Flow::Continue
            })
            .unwrap();
        })
    };
    assert!(growing(2.0) > growing(0.5) + 1000);
}

/// The logged measurement is what the controller saw: exact in the ideal loop; quantized
/// joint angles and rates to their resolutions; the estimator's base rate (not the truth's)
/// where an estimator feeds the controller, with its error from the truth in its column.
#[test]
fn the_log_shows_what_the_controller_saw() {
    let plant = plant();
    let pulse = StepPulse::paper(Vector2::new(0.0, 0.5));
    let x0 = State::at_rest(Vector2::new(0.0, 0.5), Vector1::zeros());
    let ideal = full(0.5);
    for s in &ideal {
        assert_eq!(s.seen, Seen::exact(&s.state), "t = {}", s.t);
    }
    let (q_res, qd_res) = (std::f64::consts::TAU / 4096.0, 1e-2);
    let sensors = Sensors {
        encoder_resolution: Some(q_res),
        rate_resolution: Some(qd_res),
        base_rate: None,
        ..Sensors::default()
    };
    let bed = Testbed {
        sensors,
        ..testbed(0.5)
    };
    let mut controller = Estimated::new(composite(&plant), FilteredDifference::new(60.0).unwrap());
    let run = simulate(
        &plant,
        &mut CarriedTrigRk4::new(),
        &mut controller,
        &pulse,
        x0,
        &bed,
    )
    .unwrap();
    let on_grid = |v: f64, res: f64| ((v / res).round() * res - v).abs() < 1e-12;
    let mut rate_differs = 0;
    for s in &run {
        for i in 0..2 {
            assert!(on_grid(s.seen.q[i], q_res) && on_grid(s.seen.qd[i], qd_res));
            assert!((s.seen.q[i] - s.state.q[i]).abs() <= 0.5 * q_res + 1e-15);
            assert!((s.seen.qd[i] - s.state.qd[i]).abs() <= 0.5 * qd_res + 1e-15);
        }
        // The filtered difference passes the displacement and estimates the rate.
        assert_eq!(s.seen.xb, s.state.xb);
        assert!(s.seen.xbd[0].is_finite());
        rate_differs += usize::from(s.seen.xbd[0] != s.state.xbd[0]);
    }
    assert!(
        rate_differs > 400,
        "{rate_differs} of {} samples",
        run.len()
    );
    let text = csv(&run, Columns::TruthAndSeen);
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| h.starts_with(name)).unwrap();
    let row: Vec<f64> = text
        .lines()
        .nth(300)
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    let s = &run[299];
    assert_eq!(row[col("q_m2 (rad)")], s.seen.q[1]);
    assert_eq!(row[col("xd_b_c1 (m/s|rad/s)")], s.seen.xbd[0]);
    assert_eq!(
        row[col("xd_b_err1 (m/s|rad/s)")],
        s.seen.xbd[0] - s.state.xbd[0]
    );
    // The truth columns alone are the default, and unchanged.
    assert!(!csv(&run, Columns::Truth).contains("q_m1"));
}

/// A controller that models fewer base DOF than the truth plant has sees only its own: the
/// others are NaN in the sample and empty in the log, not zeros that would pass for data.
#[test]
fn what_the_controller_does_not_see_is_empty_in_the_log() {
    use basedamp::control::Measurement;
    let m = Measurement::<2, 1> {
        q: Vector2::new(0.1, 0.2),
        qd: Vector2::zeros(),
        xb: Vector1::new(0.01),
        xbd: None,
        xbdd: None,
    };
    let seen = Seen::<2, 2>::of(&m, None);
    assert_eq!(seen.xb[0], 0.01);
    assert!(seen.xb[1].is_nan() && seen.xbd[0].is_nan() && seen.xbd[1].is_nan());
    let mut s = full(0.01)[0];
    s.seen = Seen::<2, 1>::of(&m, None);
    let text = csv(&[s], Columns::TruthAndSeen);
    let last = text.lines().nth(1).unwrap();
    // x_b_c1 given, then xd_b_c1 and xd_b_err1 empty.
    assert!(last.ends_with(",1e-2,,"), "{last}");
}
