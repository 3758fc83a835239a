//! A controller fed by an estimator acts on the estimate, and says so.

use basedamp::control::{
    CompositeController, ControlError, ControlOutput, Controller, Estimated, KalmanOptions,
    Measurement, Pd, Stabilizer, SteadyStateKalman,
};
use basedamp::model::{SeedPaper, State};
use basedamp::reference::Reference;
use nalgebra::{SVector, Vector1};

/// Keeps the base displacement it is given, around the composite controller.
struct Seen<C> {
    inner: C,
    xb: Vec<f64>,
}

impl<C: Controller<2, 1, Diagnostics = ControlOutput<2, 1>>> Controller<2, 1> for Seen<C> {
    type Diagnostics = ControlOutput<2, 1>;

    fn control(
        &mut self,
        t: f64,
        m: &Measurement<2, 1>,
        r: &Reference<2>,
    ) -> Result<basedamp::control::Command<2, ControlOutput<2, 1>>, ControlError> {
        self.xb.push(m.xb[0]);
        self.inner.control(t, m, r)
    }
}

#[test]
fn the_controller_acts_on_the_estimators_displacement_and_the_log_names_it() {
    let plant = SeedPaper::default().closed_form().unwrap();
    let options = KalmanOptions {
        sample_time: 1e-3,
        measurement_noise: 1e-4,
        process_noise: 0.5,
    };
    let kalman = SteadyStateKalman::new(&plant, &SeedPaper::hanging(), &options).unwrap();
    let inner = CompositeController::new(
        &plant,
        Pd::from_poles(8.0, 1.0),
        Stabilizer::damping(0.3).unwrap(),
    );
    let mut c = Estimated::new(
        Seen {
            inner,
            xb: Vec::new(),
        },
        kalman,
    );
    let at_rest = State::at_rest(SeedPaper::hanging(), Vector1::zeros());
    let reference = Reference::hold(SeedPaper::hanging());
    // Readings that jump by 1 mm, far outside the filter's prediction: it moves part way.
    for (k, reading) in [0.0, 0.0, 1e-3, 1e-3].into_iter().enumerate() {
        let mut m = Measurement::exact(&at_rest);
        m.xb = SVector::from([reading]);
        m.xbd = None;
        c.control(k as f64 * 1e-3, &m, &reference).unwrap();
        let estimate = c
            .base_estimate()
            .expect("an estimated controller reports its estimate");
        let seen = *c.controller().xb.last().unwrap();
        assert_eq!(seen, estimate.xb[0], "sample {k}");
        if reading > 0.0 {
            assert!(
                seen > 0.0 && seen < reading,
                "sample {k}: {seen} against {reading}"
            );
        }
    }
}
