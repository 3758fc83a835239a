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
//!   (sharpness [`JointFriction::NONE`]'s); joint limits are ignored.

use super::chain::{check_body, check_pose};
use super::{BodyId, Joint, JointFriction, RigidBody, SpatialArm, SpatialError, SpatialLink};
use nalgebra::{Isometry3, Matrix3, Translation3, UnitQuaternion, Vector3};
use std::collections::HashMap;
use std::fmt;
use std::path::Path;
use urdf_rs::{JointType, Robot};

/// Why a URDF could not be imported; names the link or joint.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum UrdfError {
    /// The file could not be read or parsed (the parser's message).
    Parse {
        /// The parser's message.
        message: String,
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
    /// A link's inertial data are invalid.
    InvalidLink {
        /// The link.
        link: String,
        /// What is wrong.
        error: SpatialError,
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
            Self::Parse { message } => write!(f, "URDF not readable: {message}"),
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
            Self::InvalidLink { link, .. } => write!(f, "URDF link {link:?} is invalid"),
            Self::InvalidJoint { joint, .. } => write!(f, "URDF joint {joint:?} is invalid"),
        }
    }
}

impl std::error::Error for UrdfError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Self::InvalidLink { error, .. } | Self::InvalidJoint { error, .. } => Some(error),
            _ => None,
        }
    }
}

/// Read a URDF file and take the arm from its root to `end_link`.
pub fn read_arm<const N: usize>(
    path: impl AsRef<Path>,
    end_link: &str,
) -> Result<SpatialArm<N>, UrdfError> {
    let robot = urdf_rs::read_file(path).map_err(|e| UrdfError::Parse {
        message: e.to_string(),
    })?;
    arm_from_robot(&robot, end_link)
}

/// Parse a URDF document and take the arm from its root to `end_link`.
pub fn parse_arm<const N: usize>(xml: &str, end_link: &str) -> Result<SpatialArm<N>, UrdfError> {
    let robot = urdf_rs::read_from_string(xml).map_err(|e| UrdfError::Parse {
        message: e.to_string(),
    })?;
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
    /// A link's own inertia in its frame, checked.
    fn own_body(&self, l: usize) -> Result<RigidBody, UrdfError> {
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
            error,
        };
        check_pose("inertial origin", 0, &frame).map_err(|e| named(e.into()))?;
        check_body(BodyId::ArmRoot, &body, true).map_err(named)?;
        Ok(body)
    }

    /// Link `l` with everything hanging from it off the path, welded at zero, in `l`'s frame.
    fn cluster(&self, l: usize, on_path: &[bool]) -> Result<RigidBody, UrdfError> {
        let mut body = self.own_body(l)?;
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
            body = body.merged(&self.cluster(child, on_path)?, &origin);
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
pub fn arm_from_robot<const N: usize>(
    robot: &Robot,
    end_link: &str,
) -> Result<SpatialArm<N>, UrdfError> {
    let mut tree = Tree {
        robot,
        link: HashMap::new(),
        parent_joint: HashMap::new(),
        children: HashMap::new(),
    };
    for (i, l) in robot.links.iter().enumerate() {
        tree.link.insert(l.name.as_str(), i);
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
    let mut root_body = tree.cluster(root, &on_path)?;
    let mut current = root_body;
    let mut current_link = robot.links[root].name.clone();
    let mut offset = Isometry3::identity();
    let finish = |links: &mut Vec<SpatialLink>,
                  root_body: &mut RigidBody,
                  body: RigidBody,
                  link: &str|
     -> Result<(), UrdfError> {
        let count = links.len();
        match links.last_mut() {
            None => *root_body = body,
            Some(last) => {
                if body.mass <= 0.0 {
                    return Err(UrdfError::MissingInertia {
                        link: link.to_string(),
                    });
                }
                check_body(BodyId::Link(count - 1), &body, false).map_err(|error| {
                    UrdfError::InvalidLink {
                        link: link.to_string(),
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
                current = current.merged(&tree.cluster(child, &on_path)?, &offset);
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
                current = tree.cluster(child, &on_path)?;
                current_link = joint.child.link.clone();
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
    let found = links.len();
    let links: [SpatialLink; N] = links.try_into().map_err(|_| UrdfError::JointCount {
        end_link: end_link.to_string(),
        expected: N,
        found,
    })?;
    Ok(SpatialArm {
        links,
        root: root_body,
        tip: offset,
    })
}
