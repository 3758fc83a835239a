//! URDF import: a URDF's serial chain, chosen by its end link, becomes a [`SpatialArm`].
//!
//! Parsing is [`urdf_rs`]'s; this module only maps the robot description onto the chain.
//! The base DOF, springs and dampers are not in a URDF: give them from Rust in a
//! [`SpatialBase`](super::SpatialBase).
//!
//! - The arm is the path of joints from the URDF's root link to `end_link`; its revolute,
//!   `continuous` (= revolute) and prismatic joints are the arm's `N` joints.
//! - Fixed joints merge the child link's inertia into the parent body; links before the
//!   first moving joint form [`SpatialArm::root`], which rides on the base body.
//! - Links off the path (a gripper's fingers, say) are welded to the path link they hang
//!   from at their joints' zero positions: their mass is carried, their DOF are not modelled.
//! - `<dynamics damping friction>` become the joint's viscous and Coulomb friction
//!   (sharpness [`JointFriction::NONE`]'s).
//! - `<limit lower upper velocity effort>` become the arm's [`JointLimits`]
//!   ([`arm_limits`], [`parse_arm_with_limits`]): a `continuous` joint, a range with
//!   `lower ≥ upper` (an omitted `<limit>` reads as zeros) and a non-positive speed or effort
//!   mean no limit (`±∞`); NaN is refused.
//!
//! Errors ([`UrdfError`]) name the link or joint and its place in the arm; from
//! [`read_arm`] they also name the file ([`UrdfError::InFile`]), and a parse error carries
//! the line where the XML parser reports one.

use super::chain::{check_body, check_pose};
use super::{BodyId, Joint, JointFriction, RigidBody, SpatialArm, SpatialError, SpatialLink};
use crate::model::{JointLimits, ModelError};
use nalgebra::{Isometry3, Matrix3, Translation3, UnitQuaternion, Vector3};
use std::collections::{HashMap, HashSet};
use std::fmt;
use std::path::{Path, PathBuf};
use urdf_rs::{JointType, Robot};

/// Why a URDF could not be imported; names the link or joint.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum UrdfError {
    /// The document could not be parsed: not well-formed XML, not UTF-8, or not a URDF
    /// (a missing attribute, a number that does not parse).
    Parse {
        /// The 1-based line, where the XML parser reports one (its lines are the
        /// document's; the URDF layer's messages carry none).
        line: Option<usize>,
        /// The 1-based column, with `line`.
        column: Option<usize>,
        /// The parser's message.
        message: String,
    },
    /// The file given to [`read_arm`] does not exist.
    FileNotFound {
        /// The path asked for.
        path: PathBuf,
    },
    /// The file given to [`read_arm`] exists but could not be read (a folder, no
    /// permission).
    Io {
        /// The path asked for.
        path: PathBuf,
        /// The kind of I/O error.
        kind: std::io::ErrorKind,
        /// The system's message.
        message: String,
    },
    /// An error in the file given to [`read_arm`]: the path, and what is wrong in it
    /// ([`source`](std::error::Error::source) returns `error`).
    InFile {
        /// The file.
        path: PathBuf,
        /// What is wrong in it.
        error: Box<UrdfError>,
    },
    /// Two `<link>` elements have the same name.
    DuplicateLink {
        /// The name.
        link: String,
    },
    /// Two `<joint>` elements have the same name.
    DuplicateJoint {
        /// The name.
        joint: String,
    },
    /// No link of that name.
    UnknownLink {
        /// The name asked for.
        link: String,
    },
    /// A link is the child of more than one joint: the description is not a tree.
    SeveralParents {
        /// The link.
        link: String,
    },
    /// Walking up from the end link never reached a root.
    Cycle {
        /// A link on the cycle.
        link: String,
    },
    /// A joint of a type the chain cannot have (floating, planar, spherical).
    UnsupportedJoint {
        /// The joint.
        joint: String,
        /// Its type as the URDF names it.
        kind: &'static str,
    },
    /// A moving joint drives a body without mass (no `<inertial>`, or mass zero, in its link
    /// and the links fixed to it).
    MissingInertia {
        /// The joint's child link.
        link: String,
    },
    /// The path to the end link has a different number of moving joints from `N`.
    JointCount {
        /// The end link.
        end_link: String,
        /// `N`.
        expected: usize,
        /// Moving joints on the path.
        found: usize,
    },
    /// A link's inertial data are invalid, or the body it belongs to is.
    InvalidLink {
        /// The link.
        link: String,
        /// Its role: the arm body it is part of (the root, before the first moving joint,
        /// or the body of arm joint `i`).
        body: BodyId,
        /// What is wrong.
        error: SpatialError,
    },
    /// A revolute joint turns no inertia: everything beyond it (its child link and the
    /// links after) is point masses on its axis, so the arm's mass matrix is singular.
    NoInertiaAboutAxis {
        /// The joint.
        joint: String,
        /// Its child link.
        link: String,
    },
    /// A joint's origin or axis is invalid.
    InvalidJoint {
        /// The joint.
        joint: String,
        /// What is wrong.
        error: SpatialError,
    },
}

impl fmt::Display for UrdfError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Parse {
                line: Some(line),
                column,
                message,
            } => {
                write!(f, "URDF not readable at line {line}")?;
                if let Some(column) = column {
                    write!(f, ", column {column}")?;
                }
                write!(f, ": {message}")
            }
            Self::Parse { message, .. } => write!(f, "URDF not readable: {message}"),
            Self::FileNotFound { path } => {
                write!(f, "URDF file {} not found", path.display())
            }
            Self::Io { path, message, .. } => {
                write!(f, "URDF file {} not readable: {message}", path.display())
            }
            Self::InFile { path, .. } => write!(f, "in URDF file {}", path.display()),
            Self::DuplicateLink { link } => {
                write!(f, "URDF has two links named {link:?}")
            }
            Self::DuplicateJoint { joint } => {
                write!(f, "URDF has two joints named {joint:?}")
            }
            Self::UnknownLink { link } => write!(f, "URDF has no link named {link:?}"),
            Self::SeveralParents { link } => {
                write!(f, "URDF link {link:?} is the child of several joints")
            }
            Self::Cycle { link } => write!(f, "URDF joints form a cycle through link {link:?}"),
            Self::UnsupportedJoint { joint, kind } => {
                write!(f, "URDF joint {joint:?} has unsupported type {kind}")
            }
            Self::MissingInertia { link } => {
                write!(f, "URDF link {link:?} is moved by a joint but has no mass")
            }
            Self::JointCount {
                end_link,
                expected,
                found,
            } => write!(
                f,
                "the URDF path to {end_link:?} has {found} moving joints, the arm has {expected}"
            ),
            Self::InvalidLink { link, body, .. } => {
                write!(f, "URDF link {link:?} (part of {body}) is invalid")
            }
            Self::NoInertiaAboutAxis { joint, link } => write!(
                f,
                "URDF joint {joint:?} turns no inertia: its child link {link:?} and the links \
                 beyond are point masses on its axis"
            ),
            Self::InvalidJoint { joint, .. } => write!(f, "URDF joint {joint:?} is invalid"),
        }
    }
}

impl std::error::Error for UrdfError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Self::InvalidLink { error, .. } | Self::InvalidJoint { error, .. } => Some(error),
            Self::InFile { error, .. } => Some(&**error),
            _ => None,
        }
    }
}

impl UrdfError {
    /// The error without the file it was found in: for [`UrdfError::InFile`] the error in
    /// the file, for any other the error itself.
    pub fn inner(&self) -> &UrdfError {
        match self {
            Self::InFile { error, .. } => error.inner(),
            e => e,
        }
    }

    /// The file the error is about, if it came from [`read_arm`].
    pub fn path(&self) -> Option<&Path> {
        match self {
            Self::InFile { path, .. } | Self::FileNotFound { path } | Self::Io { path, .. } => {
                Some(path)
            }
            _ => None,
        }
    }

    /// A parse error from the parser's message, with the line and column where it gives
    /// them (RustyXML's "Line: l, Column: c"); `text` is the document, for the
    /// end-of-input case, whose message names no place.
    fn parse(error: &urdf_rs::UrdfError, text: &str) -> Self {
        let message = error.to_string();
        // The XML layer reads the document as given, so its positions are the file's.
        let number = |key: &str| -> Option<usize> {
            let rest = &message[message.find(key)? + key.len()..];
            let end = rest
                .find(|c: char| !c.is_ascii_digit())
                .unwrap_or(rest.len());
            rest[..end].parse().ok()
        };
        if message.starts_with("Parse error;") {
            let reason = message
                .split_once("Reason: ")
                .map_or(message.as_str(), |(_, r)| r);
            return Self::Parse {
                line: number("Line: "),
                column: number("Column: "),
                message: reason.to_string(),
            };
        }
        if message == "No elements found" {
            // The parser found no complete root element: an empty or cut-off document.
            let (line, message) = if text.trim().is_empty() {
                (None, "the document is empty".to_string())
            } else {
                (
                    Some(text.lines().count().max(1)),
                    "the document ends before its root element is closed (truncated?)".to_string(),
                )
            };
            return Self::Parse {
                line,
                column: None,
                message,
            };
        }
        Self::Parse {
            line: None,
            column: None,
            message,
        }
    }
}

/// Read a URDF file and take the arm from its root to `end_link` (as [`parse_arm`]).
///
/// Errors: [`UrdfError::FileNotFound`] or [`UrdfError::Io`] naming the path when the file
/// cannot be read; any error in its content as [`UrdfError::InFile`], the path with the
/// error ([`UrdfError::inner`] strips the path).
pub fn read_arm<const N: usize>(
    path: impl AsRef<Path>,
    end_link: &str,
) -> Result<SpatialArm<N>, UrdfError> {
    let path = path.as_ref();
    let bytes = std::fs::read(path).map_err(|e| match e.kind() {
        std::io::ErrorKind::NotFound => UrdfError::FileNotFound {
            path: path.to_path_buf(),
        },
        kind => UrdfError::Io {
            path: path.to_path_buf(),
            kind,
            message: e.to_string(),
        },
    })?;
    let in_file = |error| UrdfError::InFile {
        path: path.to_path_buf(),
        error: Box::new(error),
    };
    let text = std::str::from_utf8(&bytes).map_err(|e| {
        let before = &bytes[..e.valid_up_to()];
        let line_start = before
            .iter()
            .rposition(|&b| b == b'\n')
            .map_or(0, |p| p + 1);
        in_file(UrdfError::Parse {
            line: Some(before.iter().filter(|&&b| b == b'\n').count() + 1),
            column: Some(e.valid_up_to() - line_start + 1),
            message: format!("not UTF-8 at byte {}", e.valid_up_to()),
        })
    })?;
    parse_arm(text, end_link).map_err(in_file)
}

/// Parse a URDF document and take the arm from its root to `end_link`.
///
/// An arm of no joints does not compile:
///
/// ```compile_fail
/// # use basedamp::model::spatial::urdf::parse_arm;
/// let arm = parse_arm::<0>("<robot name=\"r\"><link name=\"a\"/></robot>", "a");
/// ```
pub fn parse_arm<const N: usize>(xml: &str, end_link: &str) -> Result<SpatialArm<N>, UrdfError> {
    let robot = urdf_rs::read_from_string(xml).map_err(|e| UrdfError::parse(&e, xml))?;
    arm_from_robot(&robot, end_link)
}

fn pose(p: &urdf_rs::Pose) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(p.xyz[0], p.xyz[1], p.xyz[2]),
        UnitQuaternion::from_euler_angles(p.rpy[0], p.rpy[1], p.rpy[2]),
    )
}

fn kind_name(t: &JointType) -> &'static str {
    match t {
        JointType::Revolute => "revolute",
        JointType::Continuous => "continuous",
        JointType::Prismatic => "prismatic",
        JointType::Fixed => "fixed",
        JointType::Floating => "floating",
        JointType::Planar => "planar",
        JointType::Spherical => "spherical",
    }
}

struct Tree<'a> {
    robot: &'a Robot,
    link: HashMap<&'a str, usize>,
    parent_joint: HashMap<&'a str, usize>,
    children: HashMap<&'a str, Vec<usize>>,
}

impl Tree<'_> {
    /// A link's own inertia in its frame, checked; `role` is the arm body it is part of.
    fn own_body(&self, l: usize, role: BodyId) -> Result<RigidBody, UrdfError> {
        let link = &self.robot.links[l];
        let inertial = &link.inertial;
        let i = &inertial.inertia;
        let tensor = Matrix3::new(
            i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz,
        );
        let frame = pose(&inertial.origin);
        let rot = frame.rotation.to_rotation_matrix().into_inner();
        let body = RigidBody {
            mass: inertial.mass.value,
            com: frame.translation.vector,
            inertia: rot * tensor * rot.transpose(),
        };
        let named = |error| UrdfError::InvalidLink {
            link: link.name.clone(),
            body: role,
            error,
        };
        check_pose("inertial origin", 0, &frame).map_err(|e| named(e.into()))?;
        // Checked under its role's name; a link may be empty (no `<inertial>`).
        check_body(role, &body, true).map_err(named)?;
        Ok(body)
    }

    /// Link `l` with everything hanging from it off the path, welded at zero, in `l`'s frame.
    fn cluster(&self, l: usize, on_path: &[bool], role: BodyId) -> Result<RigidBody, UrdfError> {
        let mut body = self.own_body(l, role)?;
        let name = self.robot.links[l].name.as_str();
        for &j in self.children.get(name).map_or(&[][..], |v| v.as_slice()) {
            let joint = &self.robot.joints[j];
            let child = self.link[joint.child.link.as_str()];
            if on_path[child] {
                continue;
            }
            if matches!(
                joint.joint_type,
                JointType::Floating | JointType::Planar | JointType::Spherical
            ) {
                return Err(UrdfError::UnsupportedJoint {
                    joint: joint.name.clone(),
                    kind: kind_name(&joint.joint_type),
                });
            }
            let origin = self.origin(j)?;
            body = body.merged(&self.cluster(child, on_path, role)?, &origin);
        }
        Ok(body)
    }

    fn origin(&self, j: usize) -> Result<Isometry3<f64>, UrdfError> {
        let joint = &self.robot.joints[j];
        let origin = pose(&joint.origin);
        check_pose("joint origin", 0, &origin).map_err(|e| UrdfError::InvalidJoint {
            joint: joint.name.clone(),
            error: e.into(),
        })?;
        Ok(origin)
    }
}

/// Take the arm from the root of `robot` to `end_link` (see the module documentation).
/// `N = 0` does not compile (as for [`SpatialArmOnBase`](super::SpatialArmOnBase)).
pub fn arm_from_robot<const N: usize>(
    robot: &Robot,
    end_link: &str,
) -> Result<SpatialArm<N>, UrdfError> {
    Ok(arm_and_joints(robot, end_link)?.0)
}

/// Parse a URDF document: the arm from its root to `end_link` (as [`parse_arm`]) and its
/// joints' limits (as [`arm_limits`]).
pub fn parse_arm_with_limits<const N: usize>(
    xml: &str,
    end_link: &str,
) -> Result<(SpatialArm<N>, [JointLimits; N]), UrdfError> {
    let robot = urdf_rs::read_from_string(xml).map_err(|e| UrdfError::parse(&e, xml))?;
    let (arm, joints) = arm_and_joints(&robot, end_link)?;
    Ok((arm, limits_of(&robot, &joints)?))
}

/// The limits of the arm's `N` moving joints from the root of `robot` to `end_link`, in
/// the arm's order (see the module documentation). Errors as [`arm_from_robot`]'s, and
/// [`UrdfError::InvalidJoint`] naming a joint whose limit is NaN.
pub fn arm_limits<const N: usize>(
    robot: &Robot,
    end_link: &str,
) -> Result<[JointLimits; N], UrdfError> {
    let (_, joints) = arm_and_joints::<N>(robot, end_link)?;
    limits_of(robot, &joints)
}

fn limits_of<const N: usize>(
    robot: &Robot,
    joints: &[usize; N],
) -> Result<[JointLimits; N], UrdfError> {
    let mut out = [JointLimits::NONE; N];
    for (i, &j) in joints.iter().enumerate() {
        let joint = &robot.joints[j];
        let l = &joint.limit;
        for (what, v) in [
            ("joint limit lower", l.lower),
            ("joint limit upper", l.upper),
            ("joint limit velocity", l.velocity),
            ("joint limit effort", l.effort),
        ] {
            if v.is_nan() {
                return Err(UrdfError::InvalidJoint {
                    joint: joint.name.clone(),
                    error: ModelError::NotFinite {
                        what,
                        index: i,
                        value: v,
                    }
                    .into(),
                });
            }
        }
        let ranged = joint.joint_type != JointType::Continuous && l.lower < l.upper;
        let positive_or_none = |v: f64| if v > 0.0 { v } else { f64::INFINITY };
        out[i] = JointLimits {
            lower: if ranged { l.lower } else { f64::NEG_INFINITY },
            upper: if ranged { l.upper } else { f64::INFINITY },
            velocity: positive_or_none(l.velocity),
            effort: positive_or_none(l.effort),
        };
    }
    Ok(out)
}

/// The arm and the indices in `robot.joints` of its moving joints, in order.
fn arm_and_joints<const N: usize>(
    robot: &Robot,
    end_link: &str,
) -> Result<(SpatialArm<N>, [usize; N]), UrdfError> {
    const { assert!(N > 0, "a URDF arm needs at least one moving joint (N > 0)") }
    let mut tree = Tree {
        robot,
        link: HashMap::new(),
        parent_joint: HashMap::new(),
        children: HashMap::new(),
    };
    // A second element of a name would silently replace the first: refuse it.
    for (i, l) in robot.links.iter().enumerate() {
        if tree.link.insert(l.name.as_str(), i).is_some() {
            return Err(UrdfError::DuplicateLink {
                link: l.name.clone(),
            });
        }
    }
    let mut joint_names = HashSet::new();
    for joint in &robot.joints {
        if !joint_names.insert(joint.name.as_str()) {
            return Err(UrdfError::DuplicateJoint {
                joint: joint.name.clone(),
            });
        }
    }
    for (j, joint) in robot.joints.iter().enumerate() {
        for name in [&joint.parent.link, &joint.child.link] {
            if !tree.link.contains_key(name.as_str()) {
                return Err(UrdfError::UnknownLink { link: name.clone() });
            }
        }
        if tree
            .parent_joint
            .insert(joint.child.link.as_str(), j)
            .is_some()
        {
            return Err(UrdfError::SeveralParents {
                link: joint.child.link.clone(),
            });
        }
        tree.children
            .entry(joint.parent.link.as_str())
            .or_default()
            .push(j);
    }
    let end = *tree.link.get(end_link).ok_or(UrdfError::UnknownLink {
        link: end_link.to_string(),
    })?;

    // The path: joints from the root down to the end link.
    let mut path = Vec::new();
    let mut at = end_link;
    while let Some(&j) = tree.parent_joint.get(at) {
        if path.len() > robot.joints.len() {
            return Err(UrdfError::Cycle {
                link: at.to_string(),
            });
        }
        path.push(j);
        at = robot.joints[j].parent.link.as_str();
    }
    path.reverse();
    let root = tree.link[at];
    let mut on_path = vec![false; robot.links.len()];
    on_path[root] = true;
    on_path[end] = true;
    for &j in &path {
        on_path[tree.link[robot.joints[j].child.link.as_str()]] = true;
    }

    // Walk the path: fixed joints merge into the current body and shift the next placement.
    let mut links: Vec<SpatialLink> = Vec::with_capacity(N);
    let mut root_body = tree.cluster(root, &on_path, BodyId::ArmRoot)?;
    let mut current = root_body;
    let mut current_link = robot.links[root].name.clone();
    let mut offset = Isometry3::identity();
    let mut moving_joints = Vec::with_capacity(N);
    let finish = |links: &mut Vec<SpatialLink>,
                  root_body: &mut RigidBody,
                  body: RigidBody,
                  link: &str|
     -> Result<(), UrdfError> {
        let count = links.len();
        match links.last_mut() {
            None => {
                // The root may be empty, but its merged parts must stay finite.
                check_body(BodyId::ArmRoot, &body, true).map_err(|error| {
                    UrdfError::InvalidLink {
                        link: link.to_string(),
                        body: BodyId::ArmRoot,
                        error,
                    }
                })?;
                *root_body = body;
            }
            Some(last) => {
                if body.mass <= 0.0 {
                    return Err(UrdfError::MissingInertia {
                        link: link.to_string(),
                    });
                }
                check_body(BodyId::Link(count - 1), &body, false).map_err(|error| {
                    UrdfError::InvalidLink {
                        link: link.to_string(),
                        body: BodyId::Link(count - 1),
                        error,
                    }
                })?;
                last.body = body;
            }
        }
        Ok(())
    };
    for &j in &path {
        let joint = &robot.joints[j];
        let child = tree.link[joint.child.link.as_str()];
        let origin = tree.origin(j)?;
        let axis = Vector3::new(joint.axis.xyz[0], joint.axis.xyz[1], joint.axis.xyz[2]);
        let placement = offset * origin;
        let moving = match joint.joint_type {
            JointType::Fixed => None,
            JointType::Revolute | JointType::Continuous => Some(Joint::revolute(placement, axis)),
            JointType::Prismatic => Some(Joint::prismatic(placement, axis)),
            _ => {
                return Err(UrdfError::UnsupportedJoint {
                    joint: joint.name.clone(),
                    kind: kind_name(&joint.joint_type),
                });
            }
        };
        match moving {
            None => {
                offset = placement;
                let role = links
                    .len()
                    .checked_sub(1)
                    .map_or(BodyId::ArmRoot, BodyId::Link);
                current = current.merged(&tree.cluster(child, &on_path, role)?, &offset);
            }
            Some(new_joint) => {
                let index = links.len();
                super::chain::check_joint(super::JointId::Arm(index), &new_joint).map_err(
                    |error| UrdfError::InvalidJoint {
                        joint: joint.name.clone(),
                        error,
                    },
                )?;
                finish(&mut links, &mut root_body, current, &current_link)?;
                let dynamics = joint.dynamics.clone().unwrap_or_default();
                links.push(SpatialLink {
                    joint: new_joint,
                    body: RigidBody::NONE,
                    friction: JointFriction {
                        viscous: dynamics.damping,
                        coulomb: dynamics.friction,
                        ..JointFriction::NONE
                    },
                });
                current = tree.cluster(child, &on_path, BodyId::Link(index))?;
                current_link = joint.child.link.clone();
                moving_joints.push(j);
                offset = Isometry3::identity();
            }
        }
    }
    if links.len() != N {
        return Err(UrdfError::JointCount {
            end_link: end_link.to_string(),
            expected: N,
            found: links.len(),
        });
    }
    finish(&mut links, &mut root_body, current, &current_link)?;
    no_dead_revolute(robot, &links, &moving_joints)?;
    let found = links.len();
    let links: [SpatialLink; N] = links.try_into().map_err(|_| UrdfError::JointCount {
        end_link: end_link.to_string(),
        expected: N,
        found,
    })?;
    let joints: [usize; N] = std::array::from_fn(|i| moving_joints[i]);
    Ok((
        SpatialArm {
            links,
            root: root_body,
            tip: offset,
        },
        joints,
    ))
}

/// Refuse a revolute joint that turns no inertia (the mass matrix would be singular, and
/// [`SpatialArmOnBase::new`](super::SpatialArmOnBase::new) could not say which joint): at
/// the zero posture, the moment of inertia about its axis of everything beyond it.
fn no_dead_revolute(
    robot: &Robot,
    links: &[SpatialLink],
    moving_joints: &[usize],
) -> Result<(), UrdfError> {
    // Beyond joint i, in its frame: link i's body and, placed by joint i + 1, the rest.
    let mut beyond = vec![RigidBody::NONE; links.len()];
    let mut moment = vec![f64::INFINITY; links.len()];
    for i in (0..links.len()).rev() {
        beyond[i] = match beyond.get(i + 1) {
            Some(next) => links[i].body.merged(next, &links[i + 1].joint.placement),
            None => links[i].body,
        };
        let joint = &links[i].joint;
        if joint.kind == super::JointKind::Revolute {
            let a = joint.axis / joint.axis.norm();
            let (m, c) = (beyond[i].mass, beyond[i].com);
            let about_origin = beyond[i].inertia
                + (Matrix3::identity() * c.norm_squared() - c * c.transpose()) * m;
            moment[i] = (a.transpose() * about_origin * a)[0];
        }
    }
    let scale = moment
        .iter()
        .filter(|m| m.is_finite())
        .fold(0.0, |a: f64, &b| a.max(b));
    // The mass matrix's own test (a pivot at rounding level of its largest entry).
    for (i, &m) in moment.iter().enumerate() {
        if m.is_finite() && m <= 1e-12 * scale {
            let joint = &robot.joints[moving_joints[i]];
            return Err(UrdfError::NoInertiaAboutAxis {
                joint: joint.name.clone(),
                link: joint.child.link.clone(),
            });
        }
    }
    Ok(())
}
