//! The plant's state as a state of the ODE layer.

use crate::integrate::OdeState;
use crate::model::State;

impl<const N: usize, const P: usize> OdeState for State<N, P> {
    fn axpy(&mut self, a: f64, x: &Self) {
        OdeState::axpy(&mut self.q, a, &x.q);
        OdeState::axpy(&mut self.xb, a, &x.xb);
        OdeState::axpy(&mut self.qd, a, &x.qd);
        OdeState::axpy(&mut self.xbd, a, &x.xbd);
    }
    fn is_finite(&self) -> bool {
        self.q.is_finite() && self.xb.is_finite() && self.qd.is_finite() && self.xbd.is_finite()
    }
    fn to_vec(&self) -> Vec<f64> {
        let mut v = self.q.to_vec();
        v.extend(self.xb.iter());
        v.extend(self.qd.iter());
        v.extend(self.xbd.iter());
        v
    }
}
