//! The controller families a tuner can vary, and the search range of each gain.

use super::TuneError;
use crate::analysis::fast_subsystem_modes;
use crate::model::BaseManipulator;
use crate::study::ControllerFamily;
use nalgebra::SVector;

/// One gain and its search range `[low, high]`, searched on its logarithm (gains act by
/// ratios: a damping ratio of 0.05 against 0.1 matters as much as 0.5 against 1).
#[derive(Debug, Clone, PartialEq)]
pub struct Gain {
    /// The gain's name, with its unit.
    pub name: &'static str,
    /// The range's low end (positive).
    pub low: f64,
    /// The range's high end (above `low`).
    pub high: f64,
}

impl Gain {
    /// A gain searched over `[low, high]`. Errors ([`TuneError::GainRange`]): an end that is
    /// not finite, a low end that is not positive, an empty range (`high ≤ low`).
    pub fn new(name: &'static str, low: f64, high: f64) -> Result<Self, TuneError> {
        let fail = |reason| TuneError::GainRange {
            gain: name.into(),
            low,
            high,
            reason,
        };
        if !(low.is_finite() && high.is_finite()) {
            return Err(fail("both ends must be finite"));
        }
        if low <= 0.0 {
            return Err(fail(
                "the low end must be positive (the search is on the logarithm)",
            ));
        }
        if high <= low {
            return Err(fail("the range is empty: the high end must exceed the low"));
        }
        Ok(Self { name, low, high })
    }

    /// The range's ends as logarithms.
    pub(crate) fn log_range(&self) -> (f64, f64) {
        (self.low.ln(), self.high.ln())
    }
}

/// The tunable families.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TunableKind {
    /// The composite controller's stabilizer by pole placement: ζ and ω
    /// ([`ControllerFamily::PolePlacement`]).
    Stabilizer,
    /// The stabilizer added on to the tracking command: ζ ([`ControllerFamily::AddOn`]).
    AddOn,
    /// The full-state discrete LQR: its base and base-rate weights
    /// ([`ControllerFamily::Lqr`]).
    Lqr,
}

/// A controller family and the ranges of the gains a tuner varies.
#[derive(Debug, Clone, PartialEq)]
pub struct Tunable {
    kind: TunableKind,
    gains: Vec<Gain>,
}

impl Tunable {
    /// The stabilizer placing the base modes at `omega` (rad/s) with ratio `zeta`.
    pub fn stabilizer(zeta: Gain, omega: Gain) -> Self {
        Self {
            kind: TunableKind::Stabilizer,
            gains: vec![zeta, omega],
        }
    }

    /// The add-on stabilizer of damping ratio `zeta`.
    pub fn add_on(zeta: Gain) -> Self {
        Self {
            kind: TunableKind::AddOn,
            gains: vec![zeta],
        }
    }

    /// The full-state LQR with weights `base` on the base's offset and `base_rate` on its
    /// rate (the joint weights are the tracking PD's, so that every family tracks alike).
    pub fn lqr(base: Gain, base_rate: Gain) -> Self {
        Self {
            kind: TunableKind::Lqr,
            gains: vec![base, base_rate],
        }
    }

    /// Each family over its default ranges for a plant whose base modes lie between
    /// `lowest` and `highest` (rad/s, with the joints held): ζ in [0.02, 1.5], ω over
    /// `[lowest/2, 2·highest]`, the LQR base weight in [10², 10⁸] and its rate weight in
    /// [10⁻¹, 10⁵] (wide enough to hold the weights `compare` sweeps). Errors: the
    /// frequencies are not positive and ordered.
    pub fn defaults(lowest: f64, highest: f64) -> Result<Vec<Self>, TuneError> {
        Ok(vec![
            Self::stabilizer(
                Gain::new("zeta", 0.02, 1.5)?,
                Gain::new("omega (rad/s)", 0.5 * lowest, 2.0 * highest)?,
            ),
            Self::add_on(Gain::new("zeta", 0.02, 1.5)?),
            Self::lqr(
                Gain::new("lqr_base", 1e2, 1e8)?,
                Gain::new("lqr_base_rate", 1e-1, 1e5)?,
            ),
        ])
    }

    /// [`defaults`](Self::defaults) for the base modes of `model` at posture `q` (the
    /// frequencies with the joints held). Errors: the model cannot be evaluated there.
    pub fn for_plant<M, const N: usize, const P: usize>(
        model: &M,
        q: &SVector<f64, N>,
    ) -> Result<Vec<Self>, TuneError>
    where
        M: BaseManipulator<N, P>,
    {
        let modes = fast_subsystem_modes(model, q)?;
        let (lowest, highest) = modes.iter().fold((f64::INFINITY, 0.0f64), |(a, b), m| {
            (a.min(m.natural_frequency), b.max(m.natural_frequency))
        });
        Self::defaults(lowest, highest)
    }

    /// The family.
    pub fn kind(&self) -> TunableKind {
        self.kind
    }

    /// The family's name: `stabilizer`, `addon` or `lqr` (as the TOML file's families).
    pub fn name(&self) -> &'static str {
        match self.kind {
            TunableKind::Stabilizer => "stabilizer",
            TunableKind::AddOn => "addon",
            TunableKind::Lqr => "lqr",
        }
    }

    /// The gains and their ranges.
    pub fn gains(&self) -> &[Gain] {
        &self.gains
    }

    /// The controller at gains `g` (in [`gains`](Self::gains)' order and units).
    pub fn family(&self, g: &[f64]) -> ControllerFamily {
        match self.kind {
            TunableKind::Stabilizer => ControllerFamily::PolePlacement {
                zeta: g[0],
                omega: g[1],
            },
            TunableKind::AddOn => ControllerFamily::AddOn {
                zeta: g[0],
                relative_rate: true,
            },
            TunableKind::Lqr => ControllerFamily::Lqr {
                base: g[0],
                base_rate: g[1],
            },
        }
    }

    /// The gains `g` as `name = value` pairs.
    pub fn describe(&self, g: &[f64]) -> String {
        self.gains
            .iter()
            .zip(g)
            .map(|(k, v)| format!("{} = {v:.4e}", k.name))
            .collect::<Vec<_>>()
            .join(", ")
    }
}
