//! A vessel's six rigid-body degrees of freedom and the units they are given in.

use std::fmt;

/// A vessel's rigid-body DOF at its centre of motion, in its body axes: x forward, y to
/// port, z up (right-handed). Translations in m; rotations in rad about those axes, so that
/// roll is positive starboard down and pitch positive bow down.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Dof {
    /// Translation along x (m).
    Surge,
    /// Translation along y (m).
    Sway,
    /// Translation along z (m).
    Heave,
    /// Rotation about x (rad).
    Roll,
    /// Rotation about y (rad).
    Pitch,
    /// Rotation about z (rad).
    Yaw,
}

impl Dof {
    /// All six, in the order above.
    pub const ALL: [Dof; 6] = [
        Dof::Surge,
        Dof::Sway,
        Dof::Heave,
        Dof::Roll,
        Dof::Pitch,
        Dof::Yaw,
    ];

    /// Its name in files (lower case).
    pub fn name(self) -> &'static str {
        match self {
            Dof::Surge => "surge",
            Dof::Sway => "sway",
            Dof::Heave => "heave",
            Dof::Roll => "roll",
            Dof::Pitch => "pitch",
            Dof::Yaw => "yaw",
        }
    }

    /// The DOF a file names (any case).
    pub(crate) fn from_name(name: &str) -> Option<Dof> {
        Dof::ALL
            .into_iter()
            .find(|d| d.name().eq_ignore_ascii_case(name.trim()))
    }

    /// Whether it is a rotation (rad) rather than a translation (m).
    pub fn is_rotation(self) -> bool {
        matches!(self, Dof::Roll | Dof::Pitch | Dof::Yaw)
    }

    /// The factor to SI (m or rad) of a unit a file gives for this DOF: m, cm, mm for
    /// translations; rad, deg for rotations.
    pub(super) fn unit_factor(self, unit: &str) -> Option<f64> {
        match (self.is_rotation(), unit) {
            (false, "m") => Some(1.0),
            (false, "cm") => Some(0.01),
            (false, "mm") => Some(1e-3),
            (true, "rad") => Some(1.0),
            (true, "deg") => Some(std::f64::consts::PI / 180.0),
            _ => None,
        }
    }
}

impl fmt::Display for Dof {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}
