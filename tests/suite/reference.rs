//! References and trajectories (`basedamp::reference`).

use basedamp::reference::{ShapedTrajectory, Shaper, ShaperKind, StepPulse, Trajectory};
use nalgebra::SVector;

#[test]
fn a_shaped_step_takes_each_impulses_share_at_its_time_as_the_step_does_at_its_switch() {
    let step = StepPulse::paper(SVector::<f64, 2>::zeros());
    // The step is right-continuous: at its switch it already has its new value.
    assert_eq!(step.at(0.0).q, SVector::from([1.0, 1.0]));
    let s = Shaper::design(ShaperKind::Zvd, 15.0, 0.02).unwrap();
    let shaped = ShapedTrajectory::new(step, s, SVector::zeros());
    let (a, times) = (s.amplitudes(), s.times());
    let mut share = 0.0;
    for (ai, &ti) in a.iter().zip(times) {
        share += ai;
        let q = shaped.at(ti).q;
        assert!((q[0] - share).abs() < 1e-15, "at t = {ti}: {q} vs {share}");
    }
}
