//! The decomposed parallel fuzzy tracking controller (section 4.1): joint `i`'s system maps
//! `(eᵢ, ėᵢ)` to its slow control `ūᵢ`.

use super::anfis::{AnfisOptions, Dataset, Training, train};
use super::{FuzzyError, Tsk};
use crate::control::TrackingController;
use crate::integrate::Flow;
use crate::reference::Reference;
use nalgebra::SVector;

/// One two-input TSK system per joint, `ūᵢ = q̈_d,ᵢ + FLCᵢ(eᵢ, ėᵢ)` (the acceleration
/// feedforward can be switched off to use the fuzzy output alone, as the paper's FLCs).
#[derive(Debug, Clone, PartialEq)]
pub struct FuzzyTracking<const N: usize, const M: usize> {
    /// The per-joint systems FLC₁ … FLC_N.
    pub joints: [Tsk<2, M>; N],
    /// Whether to add the reference acceleration `q̈_d`.
    pub feedforward: bool,
}

impl<const N: usize, const M: usize> FuzzyTracking<N, M> {
    /// Train one system per joint by ANFIS on patterns of a baseline law
    /// `law(joint, e, ė)` sampled on a `samples × samples` grid over `e ∈ [−e_max, e_max]`,
    /// `ė ∈ [−ė_max, ė_max]` (per joint), starting from the genfis1 grid partition.
    /// Returns the controller and each joint's training record.
    pub fn train_from_law(
        law: impl Fn(usize, f64, f64) -> f64,
        e_max: [f64; N],
        e_dot_max: [f64; N],
        samples: usize,
        options: &AnfisOptions,
    ) -> Result<(Self, Vec<Training<2, M>>), FuzzyError> {
        let mut records = Vec::with_capacity(N);
        for j in 0..N {
            let (mut xs, mut ys) = (Vec::new(), Vec::new());
            for a in 0..samples {
                for b in 0..samples {
                    let s = |k: usize, max: f64| {
                        -max + 2.0 * max * k as f64 / (samples - 1).max(1) as f64
                    };
                    let (e, ed) = (s(a, e_max[j]), s(b, e_dot_max[j]));
                    xs.push([e, ed]);
                    ys.push(law(j, e, ed));
                }
            }
            let data = Dataset::new(xs, ys)?;
            let mut initial =
                Tsk::<2, M>::grid([[-e_max[j], e_max[j]], [-e_dot_max[j], e_dot_max[j]]])?;
            initial.name = format!("FLC{}", j + 1);
            records.push(train(&initial, &data, None, options, |_: &_| {
                Flow::Continue
            })?);
        }
        let joints = std::array::from_fn(|j| records[j].system.clone());
        Ok((
            Self {
                joints,
                feedforward: true,
            },
            records,
        ))
    }

    /// A joint's `ūᵢ` from its fuzzy output `f`, with the reference's `q̈_dᵢ` added when
    /// [`feedforward`](Self::feedforward) is on.
    fn with_feedforward(&self, f: f64, qdd: f64) -> f64 {
        if self.feedforward { f + qdd } else { f }
    }
}

impl<const N: usize, const M: usize> TrackingController<N> for FuzzyTracking<N, M> {
    fn slow_control(
        &self,
        e: &SVector<f64, N>,
        e_dot: &SVector<f64, N>,
        reference: &Reference<N>,
    ) -> SVector<f64, N> {
        SVector::from_fn(|i, _| {
            self.with_feedforward(self.joints[i].eval(&[e[i], e_dot[i]]), reference.qdd[i])
        })
    }

    /// Exact, from each joint system's input gradient ([`Tsk::eval_with_gradient`]):
    /// `dūᵢ/dt = ∂fᵢ/∂e ėᵢ + ∂fᵢ/∂ė ëᵢ` with `ëᵢ = q̈_dᵢ − ūᵢ` (the feedforward `q̈_d` is
    /// constant along the motion).
    fn slow_control_with_rate(
        &self,
        e: &SVector<f64, N>,
        e_dot: &SVector<f64, N>,
        reference: &Reference<N>,
    ) -> (SVector<f64, N>, SVector<f64, N>) {
        let mut u = SVector::zeros();
        let mut rate = SVector::zeros();
        for i in 0..N {
            let (f, [df_de, df_de_dot]) = self.joints[i].eval_with_gradient(&[e[i], e_dot[i]]);
            u[i] = self.with_feedforward(f, reference.qdd[i]);
            rate[i] = df_de * e_dot[i] + df_de_dot * (reference.qdd[i] - u[i]);
        }
        (u, rate)
    }
}
