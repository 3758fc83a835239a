//! The scenario space: a grid over named parameters times Monte Carlo seeds, and shards of
//! its runs.

use super::StudyError;

/// The levels of one axis: numbers, or labels (a controller family, a sea direction).
#[derive(Debug, Clone, PartialEq)]
pub enum Levels {
    /// Numeric levels, in the axis's unit.
    Numbers(Vec<f64>),
    /// Named levels.
    Labels(Vec<String>),
}

impl Levels {
    /// How many levels.
    pub fn len(&self) -> usize {
        match self {
            Self::Numbers(v) => v.len(),
            Self::Labels(v) => v.len(),
        }
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Level `i` as a CSV field (numbers in Rust's shortest round-trip form).
    pub fn text(&self, i: usize) -> String {
        match self {
            Self::Numbers(v) => format!("{}", v[i]),
            Self::Labels(v) => v[i].clone(),
        }
    }
}

/// One named parameter of the grid and its levels.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    /// The parameter's name (a CSV column).
    pub name: String,
    /// Its levels.
    pub levels: Levels,
}

/// Whether `s` can stand in a CSV field and a column name unquoted.
fn plain(s: &str) -> bool {
    !s.is_empty() && !s.contains([',', '"', '\n', '\r']) && s.trim() == s
}

impl Axis {
    /// A numeric axis (errors: no levels, a non-finite level).
    pub fn numbers(name: &str, values: &[f64]) -> Result<Self, StudyError> {
        let axis = Self {
            name: name.into(),
            levels: Levels::Numbers(values.to_vec()),
        };
        axis.validate()?;
        Ok(axis)
    }

    /// A labelled axis (errors: no levels, a repeated or empty label, one with a comma or
    /// a quote).
    pub fn labels(name: &str, labels: &[&str]) -> Result<Self, StudyError> {
        let axis = Self {
            name: name.into(),
            levels: Levels::Labels(labels.iter().map(|s| s.to_string()).collect()),
        };
        axis.validate()?;
        Ok(axis)
    }

    /// Check the name and the levels.
    pub fn validate(&self) -> Result<(), StudyError> {
        let fail = |reason: String| StudyError::Axis {
            axis: self.name.clone(),
            reason,
        };
        if !plain(&self.name) {
            return Err(fail(
                "a name must be non-empty, without commas, quotes or surrounding spaces".into(),
            ));
        }
        if self.levels.is_empty() {
            return Err(fail("it has no levels".into()));
        }
        match &self.levels {
            Levels::Numbers(v) => {
                if let Some(x) = v.iter().find(|x| !x.is_finite()) {
                    return Err(fail(format!("level {x} is not finite")));
                }
            }
            Levels::Labels(v) => {
                if let Some(l) = v.iter().find(|l| !plain(l)) {
                    return Err(fail(format!(
                        "label '{l}' must be non-empty, without commas, quotes or surrounding spaces"
                    )));
                }
                for (i, l) in v.iter().enumerate() {
                    if v[..i].contains(l) {
                        return Err(fail(format!("label '{l}' is repeated")));
                    }
                }
            }
        }
        Ok(())
    }
}

/// A grid over named parameters times Monte Carlo seeds. Run `r` is grid point
/// `r / seeds` (the first axis varying slowest) with seed index `r % seeds`.
#[derive(Debug, Clone, PartialEq)]
pub struct ScenarioSpace {
    axes: Vec<Axis>,
    seeds: usize,
    base_seed: u64,
    points: usize,
    runs: usize,
}

/// The columns every per-run CSV starts with, before the axes.
pub(crate) const RESERVED: [&str; 4] = ["run", "seed", "status", "diverged_at (s)"];

impl ScenarioSpace {
    /// The grid of `axes` times `seeds` Monte Carlo seeds drawn from `base_seed`. Errors: a
    /// malformed axis, two axes of one name (or a reserved column's), no seeds, more runs
    /// than can be counted.
    pub fn new(axes: Vec<Axis>, seeds: usize, base_seed: u64) -> Result<Self, StudyError> {
        let mut points = 1usize;
        for (i, a) in axes.iter().enumerate() {
            a.validate()?;
            if axes[..i].iter().any(|b| b.name == a.name) || RESERVED.contains(&a.name.as_str()) {
                return Err(StudyError::Axis {
                    axis: a.name.clone(),
                    reason: "the name is repeated or reserved".into(),
                });
            }
            points = points
                .checked_mul(a.levels.len())
                .ok_or(StudyError::TooManyRuns)?;
        }
        if seeds == 0 {
            return Err(crate::error::ParameterError {
                name: "ScenarioSpace seeds",
                value: 0.0,
                expected: "at least 1",
            }
            .into());
        }
        let runs = points.checked_mul(seeds).ok_or(StudyError::TooManyRuns)?;
        Ok(Self {
            axes,
            seeds,
            base_seed,
            points,
            runs,
        })
    }

    /// The axes.
    pub fn axes(&self) -> &[Axis] {
        &self.axes
    }

    /// The Monte Carlo seeds per grid point.
    pub fn seeds(&self) -> usize {
        self.seeds
    }

    /// The base seed the runs' seeds are drawn from.
    pub fn base_seed(&self) -> u64 {
        self.base_seed
    }

    /// The grid points.
    pub fn points(&self) -> usize {
        self.points
    }

    /// All runs: grid points times seeds.
    pub fn runs(&self) -> usize {
        self.runs
    }

    /// The axis of this name, by index.
    pub fn axis(&self, name: &str) -> Option<usize> {
        self.axes.iter().position(|a| a.name == name)
    }

    /// Run `run` (`< runs()`).
    pub fn scenario(&self, run: usize) -> Scenario<'_> {
        let seed_index = run % self.seeds;
        Scenario {
            space: self,
            run,
            point: run / self.seeds,
            seed_index,
            seed: splitmix(self.base_seed ^ splitmix(seed_index as u64)),
        }
    }
}

/// SplitMix64's output function: a well-mixed 64-bit hash.
fn splitmix(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// One run of a study: its grid point's levels and its seed.
#[derive(Debug, Clone, Copy)]
pub struct Scenario<'a> {
    space: &'a ScenarioSpace,
    /// The run's index in the study.
    pub run: usize,
    /// The grid point's index.
    pub point: usize,
    /// The Monte Carlo seed's index (the same for every grid point: common random numbers).
    pub seed_index: usize,
    /// The run's seed (a hash of the study's base seed and the seed index).
    pub seed: u64,
}

impl Scenario<'_> {
    /// The level index on axis `axis`.
    pub fn level(&self, axis: usize) -> usize {
        let inner: usize = self.space.axes[axis + 1..]
            .iter()
            .map(|a| a.levels.len())
            .product();
        (self.point / inner) % self.space.axes[axis].levels.len()
    }

    /// The value on the numeric axis `name`, if the space has it.
    pub fn number(&self, name: &str) -> Option<f64> {
        let i = self.space.axis(name)?;
        match &self.space.axes[i].levels {
            Levels::Numbers(v) => Some(v[self.level(i)]),
            Levels::Labels(_) => None,
        }
    }

    /// The label on the labelled axis `name`, if the space has it.
    pub fn label(&self, name: &str) -> Option<&str> {
        let i = self.space.axis(name)?;
        match &self.space.axes[i].levels {
            Levels::Labels(v) => Some(&v[self.level(i)]),
            Levels::Numbers(_) => None,
        }
    }

    /// The levels as CSV fields, in axis order.
    pub fn fields(&self) -> impl Iterator<Item = String> + '_ {
        (0..self.space.axes.len()).map(|i| self.space.axes[i].levels.text(self.level(i)))
    }
}

/// Shard `K` of `N` (1-based on the command line): a contiguous block of the study's runs,
/// so that `N` processes (a Slurm job array, GNU parallel) split a study and
/// [`merge_csv`](super::merge_csv) joins their CSVs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// The shard, `0 ≤ index < count`.
    index: usize,
    count: usize,
}

impl Default for Shard {
    fn default() -> Self {
        Self { index: 0, count: 1 }
    }
}

impl Shard {
    /// Shard `k` of `n`, 1-based (`1 ≤ k ≤ n`).
    pub fn new(k: usize, n: usize) -> Result<Self, StudyError> {
        if k == 0 || k > n {
            return Err(StudyError::Shard {
                given: format!("{k}/{n}"),
            });
        }
        Ok(Self {
            index: k - 1,
            count: n,
        })
    }

    /// `K/N` as typed on a command line.
    pub fn parse(s: &str) -> Result<Self, StudyError> {
        let fail = || StudyError::Shard { given: s.into() };
        let (k, n) = s.split_once('/').ok_or_else(fail)?;
        let k = k.trim().parse().map_err(|_| fail())?;
        let n = n.trim().parse().map_err(|_| fail())?;
        Self::new(k, n).map_err(|_| fail())
    }

    /// `K`, 1-based.
    pub fn number(&self) -> usize {
        self.index + 1
    }

    /// `N`, the shards in all.
    pub fn count(&self) -> usize {
        self.count
    }

    /// The runs of this shard among `runs`: `[⌊runs·k/N⌋, ⌊runs·(k+1)/N⌋)`.
    pub fn range(&self, runs: usize) -> std::ops::Range<usize> {
        let at = |k: usize| ((runs as u128 * k as u128) / self.count as u128) as usize;
        at(self.index)..at(self.index + 1)
    }
}

impl std::fmt::Display for Shard {
    /// `K/N`, 1-based.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index + 1, self.count)
    }
}
