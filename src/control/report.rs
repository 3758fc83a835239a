//! What a base-damping controller achieved over a run, against what it was asked
//! (issue 23): every base-damping controller reports it
//! ([`Controller::damping_report`](super::Controller::damping_report)), and a request the
//! plant or the limits do not allow is a typed warning, not a silent clamp.

use super::Stabilizer;
use crate::perturbation::SlowFast;
use std::fmt;

/// The damping a controller achieved on the base modes during a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DampingReport {
    /// The damping ratio asked for (`None` for a law given by gains or weights).
    pub requested: Option<f64>,
    /// The least damping ratio the law's linear part gives the base modes (the fast
    /// subsystem's, the base's own damping left out) at the posture where its authority
    /// was least during the run.
    pub achieved: f64,
    /// The mean share of the linear command the controller's bounds (joint-motion budget,
    /// command bound) let through over the run: 1 when they never acted.
    pub share: f64,
}

/// A request for more damping than the run could give.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum DampingWarning {
    /// The plant does not allow it: at some posture of the run the law achieves less than
    /// asked (the arm's authority on the base is lost or poorly conditioned there, and the
    /// regularization gave way).
    Unachievable {
        /// The damping ratio asked for.
        requested: f64,
        /// The least achieved there.
        achieved: f64,
    },
    /// The base moved more than the bounds allow the command to counter: on average only
    /// `share` of the linear command went out.
    Limited {
        /// The mean share of the command let through.
        share: f64,
    },
}

/// Below this fraction of the request (or of the command) a run warns.
const WARN_BELOW: f64 = 0.95;

impl DampingReport {
    /// The warnings the report carries: an unachievable request, a command the bounds cut.
    pub fn warnings(&self) -> impl Iterator<Item = DampingWarning> + '_ {
        let unachievable = self
            .requested
            .filter(|r| self.achieved < WARN_BELOW * r)
            .map(|requested| DampingWarning::Unachievable {
                requested,
                achieved: self.achieved,
            });
        let limited =
            (self.share < WARN_BELOW).then_some(DampingWarning::Limited { share: self.share });
        unachievable.into_iter().chain(limited)
    }
}

impl fmt::Display for DampingReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.requested {
            Some(r) => write!(
                f,
                "damping ratio {:.4} achieved of {r:.4} asked",
                self.achieved
            )?,
            None => write!(f, "damping ratio {:.4} achieved", self.achieved)?,
        }
        write!(f, ", {:.1}% of the command let through", 100.0 * self.share)
    }
}

impl fmt::Display for DampingWarning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Unachievable {
                requested,
                achieved,
            } => write!(
                f,
                "damping ratio {requested} asked, {achieved:.4} achievable where the arm's \
                 authority on the base was least (see analysis::achievability)"
            ),
            Self::Limited { share } => write!(
                f,
                "the base moved more than the damping's bounds allow: {:.1}% of the command \
                 let through",
                100.0 * share
            ),
        }
    }
}

/// What a stabilizer-based controller keeps of a run for its report: the decomposition
/// where the stabilizer's authority was least, and the command's shares. Allocates nothing.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct DampingMonitor<const N: usize, const P: usize> {
    weakest: Option<(f64, SlowFast<N, P>)>,
    share_sum: f64,
    samples: usize,
}

impl<const N: usize, const P: usize> DampingMonitor<N, P> {
    /// Take one sample's decomposition, the authority kept and the command's share.
    pub fn observe(&mut self, sf: &SlowFast<N, P>, authority: f64, share: f64) {
        if self.weakest.is_none_or(|(a, _)| authority < a) {
            self.weakest = Some((authority, *sf));
        }
        self.share_sum += share;
        self.samples += 1;
    }

    /// Forget the run.
    pub fn reset(&mut self) {
        *self = Self::default();
    }

    /// The report for `stabilizer` (`None` without one or before any sample).
    pub fn report(&self, stabilizer: &Stabilizer<N, P>) -> Option<DampingReport> {
        if matches!(stabilizer.gain(), super::FastGain::Off) {
            return None;
        }
        let (authority, sf) = self.weakest?;
        // The linear law's poles there, with the authority schedule's gain (a common factor
        // of the command scales its damping ratio to first order).
        let achieved = stabilizer
            .achieved_damping_ratios(&sf)
            .first()
            .copied()
            .unwrap_or(0.0)
            * stabilizer.fade(authority);
        Some(DampingReport {
            requested: stabilizer.requested_damping(),
            achieved,
            share: self.share_sum / self.samples.max(1) as f64,
        })
    }
}
