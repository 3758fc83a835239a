//! The controller families a tuner can vary, and the search range of each gain.

use super::TuneError;
use crate::analysis::fast_subsystem_modes;
use crate::model::BaseManipulator;
use crate::reference::ShaperKind;
use crate::study::{ControllerFamily, PlantFamily, StepStudy};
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
    /// An input shaper of one type (the discrete choice: each type is tuned on its own):
    /// the frequency and damping ratio of the mode it is designed for
    /// ([`ControllerFamily::Shaped`]).
    Shaper(ShaperType),
    /// World-frame tip tracking: the stabilizer's ζ and the correction budget
    /// ([`ControllerFamily::WorldTip`]).
    WorldTip,
    /// Reaction-null-space control: the base pair's ζ and the return frequency
    /// ([`ControllerFamily::NullSpace`]).
    NullSpace,
}

/// The shaper types a tuner chooses among.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ShaperType {
    /// Zero vibration.
    Zv,
    /// Zero vibration and derivative.
    Zvd,
    /// Extra insensitive, with the usual vibration tolerance [`EI_TOLERANCE`].
    Ei,
}

/// The EI shaper's vibration tolerance the tuner uses (the usual 5%).
pub const EI_TOLERANCE: f64 = 0.05;

impl ShaperType {
    /// The shaper it designs.
    pub fn kind(self) -> ShaperKind {
        match self {
            Self::Zv => ShaperKind::Zv,
            Self::Zvd => ShaperKind::Zvd,
            Self::Ei => ShaperKind::Ei {
                tolerance: EI_TOLERANCE,
            },
        }
    }
}

impl TunableKind {
    /// Every family, in the order [`Tunable::defaults`] gives them.
    pub const ALL: [Self; 8] = [
        Self::Stabilizer,
        Self::AddOn,
        Self::Lqr,
        Self::Shaper(ShaperType::Zv),
        Self::Shaper(ShaperType::Zvd),
        Self::Shaper(ShaperType::Ei),
        Self::WorldTip,
        Self::NullSpace,
    ];

    /// The family's name, as the TOML file's `[tune] families` spell it: `stabilizer`,
    /// `addon`, `lqr`, `shaper_zv`, `shaper_zvd`, `shaper_ei`, `world`, `rns`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Stabilizer => "stabilizer",
            Self::AddOn => "addon",
            Self::Lqr => "lqr",
            Self::Shaper(ShaperType::Zv) => "shaper_zv",
            Self::Shaper(ShaperType::Zvd) => "shaper_zvd",
            Self::Shaper(ShaperType::Ei) => "shaper_ei",
            Self::WorldTip => "world",
            Self::NullSpace => "rns",
        }
    }

    /// The family of this [`name`](Self::name).
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.name() == name)
    }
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

    /// An input shaper of type `shaper` designed for the mode of frequency `omega` (rad/s)
    /// and damping ratio `zeta` (whose range must lie below 1).
    pub fn shaper(shaper: ShaperType, omega: Gain, zeta: Gain) -> Self {
        Self {
            kind: TunableKind::Shaper(shaper),
            gains: vec![omega, zeta],
        }
    }

    /// World-frame tip tracking with its stabilizer at `zeta` and its correction bounded by
    /// `correction_budget` (rad).
    pub fn world_tip(zeta: Gain, correction_budget: Gain) -> Self {
        Self {
            kind: TunableKind::WorldTip,
            gains: vec![zeta, correction_budget],
        }
    }

    /// Reaction-null-space control with the base pair at `base_zeta` and the return pair
    /// at `return_omega` (rad/s).
    pub fn null_space(base_zeta: Gain, return_omega: Gain) -> Self {
        Self {
            kind: TunableKind::NullSpace,
            gains: vec![base_zeta, return_omega],
        }
    }

    /// Each family ([`TunableKind::ALL`]) over its default ranges for a plant whose base
    /// modes lie between `lowest` and `highest` (rad/s, with the joints held): ζ in
    /// [0.02, 1.5], ω over `[lowest/2, 2·highest]`, the LQR base weight in [10², 10⁸] and
    /// its rate weight in [10⁻¹, 10⁵] (wide enough to hold the weights `compare` sweeps);
    /// each shaper type designed for ω over the same band and ζ in [0.005, 0.5]; the world-frame
    /// correction budget in [0.01, 1] rad; the null space's return frequency in [0.3, 30]
    /// rad/s. Errors: the frequencies are not positive and ordered.
    pub fn defaults(lowest: f64, highest: f64) -> Result<Vec<Self>, TuneError> {
        let zeta = || Gain::new("zeta", 0.02, 1.5);
        let omega = |name| Gain::new(name, 0.5 * lowest, 2.0 * highest);
        let shaper = |t| -> Result<Self, TuneError> {
            Ok(Self::shaper(
                t,
                omega("design omega (rad/s)")?,
                Gain::new("design zeta", 0.005, 0.5)?,
            ))
        };
        Ok(vec![
            Self::stabilizer(zeta()?, omega("omega (rad/s)")?),
            Self::add_on(zeta()?),
            Self::lqr(
                Gain::new("lqr_base", 1e2, 1e8)?,
                Gain::new("lqr_base_rate", 1e-1, 1e5)?,
            ),
            shaper(ShaperType::Zv)?,
            shaper(ShaperType::Zvd)?,
            shaper(ShaperType::Ei)?,
            Self::world_tip(zeta()?, Gain::new("correction_budget (rad)", 0.01, 1.0)?),
            Self::null_space(zeta()?, Gain::new("return_omega (rad/s)", 0.3, 30.0)?),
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

    /// The family's name ([`TunableKind::name`]).
    pub fn name(&self) -> &'static str {
        self.kind.name()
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
            TunableKind::Shaper(t) => ControllerFamily::Shaped {
                kind: t.kind(),
                omega: g[0],
                zeta: g[1],
            },
            TunableKind::WorldTip => ControllerFamily::WorldTip {
                zeta: g[0],
                correction_budget: g[1],
            },
            TunableKind::NullSpace => ControllerFamily::NullSpace {
                base_zeta: g[0],
                return_omega: g[1],
            },
        }
    }

    /// Whether the family can act on `study`'s plant ([`StepStudy::check_family`] at the
    /// centre of the ranges): the world-frame and null-space families need a planar tip,
    /// the null space a redundant arm on a translating base.
    pub fn check_on<F: PlantFamily<N, P>, const N: usize, const P: usize>(
        &self,
        study: &StepStudy<F, N, P>,
    ) -> Result<(), TuneError>
    where
        F::Plant: Sync,
    {
        let centre: Vec<f64> = self.gains.iter().map(|g| (g.low * g.high).sqrt()).collect();
        Ok(study.check_family(&self.family(&centre))?)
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
