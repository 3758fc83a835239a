//! URDF import: a small description written here, against the arm built by hand (fixed
//! joints merged, an off-path branch welded, continuous = revolute, friction), its errors
//! naming the link or joint; and the real UR5 and Panda files when `BASEDAMP_URDF_DIR`
//! names their folder.

use basedamp::model::spatial::urdf::{UrdfError, parse_arm, read_arm};
use basedamp::model::spatial::{
    BodyId, JointKind, RigidBody, SpatialArm, SpatialArmOnBase, SpatialBase, SpatialError,
};
use basedamp::model::{BaseManipulator, State};
use nalgebra::{Isometry3, Matrix3, SMatrix, SVector, Translation3, UnitQuaternion, Vector3};

pub(super) const URDF: &str = r#"<?xml version="1.0"?>
<robot name="test_arm">
  <link name="world"/>
  <joint name="mount" type="fixed">
    <parent link="world"/><child link="base"/>
    <origin xyz="0 0 0.1" rpy="0 0 0.5"/>
  </joint>
  <link name="base">
    <inertial>
      <origin xyz="0 0 0.05"/><mass value="2.0"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.02"/>
    </inertial>
  </link>
  <joint name="j1" type="continuous">
    <parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.2"/><axis xyz="0 0 2"/>
    <dynamics damping="0.3" friction="0.1"/>
  </joint>
  <link name="l1">
    <inertial>
      <origin xyz="0.1 0 0" rpy="0.3 0 0"/><mass value="1.5"/>
      <inertia ixx="0.02" ixy="0.001" ixz="0" iyy="0.03" iyz="0" izz="0.04"/>
    </inertial>
  </link>
  <joint name="j2" type="prismatic">
    <parent link="l1"/><child link="l2"/>
    <origin xyz="0.3 0 0" rpy="0 1.2 0"/><axis xyz="1 0 0"/>
    <limit lower="-0.1" upper="0.1" effort="100" velocity="1"/>
  </joint>
  <link name="l2">
    <inertial>
      <mass value="0.8"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/>
    </inertial>
  </link>
  <joint name="tool_fix" type="fixed">
    <parent link="l2"/><child link="tool"/><origin xyz="0 0 0.15"/>
  </joint>
  <link name="tool">
    <inertial><mass value="0.5"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial>
  </link>
  <joint name="finger" type="prismatic">
    <parent link="tool"/><child link="finger_link"/>
    <origin xyz="0 0.05 0"/><axis xyz="0 1 0"/>
  </joint>
  <link name="finger_link">
    <inertial><mass value="0.1"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial>
  </link>
  <joint name="j3" type="revolute">
    <parent link="tool"/><child link="l3"/>
    <origin xyz="0 0 0.1"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="100" velocity="1"/>
  </joint>
  <link name="l3">
    <inertial>
      <mass value="0.4"/>
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.001"/>
    </inertial>
  </link>
  <joint name="tcp_fix" type="fixed">
    <parent link="l3"/><child link="tcp"/><origin xyz="0 0 0.05"/>
  </joint>
  <link name="tcp"/>
</robot>
"#;

fn iso(x: f64, y: f64, z: f64, roll: f64, pitch: f64, yaw: f64) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_euler_angles(roll, pitch, yaw),
    )
}

fn assert_pose(what: &str, a: &Isometry3<f64>, b: &Isometry3<f64>) {
    let d = (a.to_homogeneous() - b.to_homogeneous()).amax();
    assert!(d < 1e-12, "{what}: {a} vs {b}");
}

fn assert_body(what: &str, a: &RigidBody, b: &RigidBody) {
    assert!(
        (a.mass - b.mass).abs() < 1e-12,
        "{what} mass {} vs {}",
        a.mass,
        b.mass
    );
    assert!(
        (a.com - b.com).amax() < 1e-12,
        "{what} com {} vs {}",
        a.com,
        b.com
    );
    assert!(
        (a.inertia - b.inertia).amax() < 1e-12,
        "{what} inertia {} vs {}",
        a.inertia,
        b.inertia
    );
}

/// Point masses `(m_k, c_k)` plus a tensor `extra` about their joint centre of mass, by the
/// textbook sums (independent of `RigidBody::merged`).
fn point_masses(points: &[(f64, Vector3<f64>)], extra: Matrix3<f64>) -> RigidBody {
    let m: f64 = points.iter().map(|p| p.0).sum();
    let c = points.iter().map(|p| p.1 * p.0).sum::<Vector3<f64>>() / m;
    let mut i = extra;
    for (mk, ck) in points {
        let r = ck - c;
        i += (Matrix3::identity() * r.norm_squared() - r * r.transpose()) * *mk;
    }
    RigidBody {
        mass: m,
        com: c,
        inertia: i,
    }
}

#[test]
fn small_urdf_becomes_the_hand_built_arm() {
    let arm: SpatialArm<3> = parse_arm(URDF, "tcp").unwrap();
    // The root: "world" (no inertial) and "base" fixed to it.
    assert_body(
        "root",
        &arm.root,
        &RigidBody {
            mass: 2.0,
            com: Vector3::new(0.0, 0.0, 0.15),
            inertia: Matrix3::from_diagonal(&Vector3::new(0.01, 0.01, 0.02)),
        },
    );
    let l = &arm.links;
    assert_eq!(l[0].joint.kind, JointKind::Revolute);
    assert_pose(
        "j1",
        &l[0].joint.placement,
        &iso(0.0, 0.0, 0.3, 0.0, 0.0, 0.5),
    );
    assert!((l[0].joint.axis - Vector3::new(0.0, 0.0, 2.0)).amax() < 1e-15);
    assert_eq!((l[0].friction.viscous, l[0].friction.coulomb), (0.3, 0.1));
    let rx = nalgebra::Rotation3::from_euler_angles(0.3, 0.0, 0.0).into_inner();
    let i1 = Matrix3::new(0.02, 0.001, 0.0, 0.001, 0.03, 0.0, 0.0, 0.0, 0.04);
    assert_body(
        "l1",
        &l[0].body,
        &RigidBody {
            mass: 1.5,
            com: Vector3::new(0.1, 0.0, 0.0),
            inertia: rx * i1 * rx.transpose(),
        },
    );
    assert_eq!(l[1].joint.kind, JointKind::Prismatic);
    assert_pose(
        "j2",
        &l[1].joint.placement,
        &iso(0.3, 0.0, 0.0, 0.0, 1.2, 0.0),
    );
    // l2, the tool fixed to it and the finger welded at zero.
    assert_body(
        "l2 + tool + finger",
        &l[1].body,
        &point_masses(
            &[
                (0.8, Vector3::zeros()),
                (0.5, Vector3::new(0.0, 0.0, 0.15)),
                (0.1, Vector3::new(0.0, 0.05, 0.15)),
            ],
            Matrix3::identity() * 0.001,
        ),
    );
    assert_eq!(l[2].joint.kind, JointKind::Revolute);
    assert_pose(
        "j3",
        &l[2].joint.placement,
        &iso(0.0, 0.0, 0.25, 0.0, 0.0, 0.0),
    );
    assert_body(
        "l3",
        &l[2].body,
        &RigidBody {
            mass: 0.4,
            com: Vector3::zeros(),
            inertia: Matrix3::from_diagonal(&Vector3::new(0.002, 0.002, 0.001)),
        },
    );
    assert_pose("tip", &arm.tip, &iso(0.0, 0.0, 0.05, 0.0, 0.0, 0.0));
}

fn total_mass<const N: usize>(arm: &SpatialArm<N>) -> f64 {
    arm.root.mass + arm.links.iter().map(|l| l.body.mass).sum::<f64>()
}

#[test]
fn a_branch_is_taken_to_the_chosen_end_link_and_the_rest_welded() {
    let to_tcp: SpatialArm<3> = parse_arm(URDF, "tcp").unwrap();
    let to_finger: SpatialArm<3> = parse_arm(URDF, "finger_link").unwrap();
    assert!((total_mass(&to_tcp) - 5.3).abs() < 1e-12);
    assert!((total_mass(&to_finger) - 5.3).abs() < 1e-12);
    assert_eq!(to_finger.links[2].joint.kind, JointKind::Prismatic);
    // To the tool: two joints; the finger and l3 hang from it, welded.
    let to_tool: SpatialArm<2> = parse_arm(URDF, "tool").unwrap();
    assert!((total_mass(&to_tool) - 5.3).abs() < 1e-12);
}

#[test]
fn errors_name_the_link_or_joint() {
    assert_eq!(
        parse_arm::<3>(URDF, "nowhere").unwrap_err(),
        UrdfError::UnknownLink {
            link: "nowhere".into()
        }
    );
    assert_eq!(
        parse_arm::<2>(URDF, "tcp").unwrap_err(),
        UrdfError::JointCount {
            end_link: "tcp".into(),
            expected: 2,
            found: 3
        }
    );
    let floating = URDF.replace(
        r#"name="j2" type="prismatic""#,
        r#"name="j2" type="floating""#,
    );
    assert_eq!(
        parse_arm::<3>(&floating, "tcp").unwrap_err(),
        UrdfError::UnsupportedJoint {
            joint: "j2".into(),
            kind: "floating"
        }
    );
    let planar = URDF.replace(
        r#"name="j1" type="continuous""#,
        r#"name="j1" type="planar""#,
    );
    assert!(matches!(
        parse_arm::<3>(&planar, "tcp").unwrap_err(),
        UrdfError::UnsupportedJoint { joint, kind: "planar" } if joint == "j1"
    ));
    let massless = URDF.replace(r#"<mass value="0.4"/>"#, r#"<mass value="0"/>"#);
    assert_eq!(
        parse_arm::<3>(&massless, "tcp").unwrap_err(),
        UrdfError::MissingInertia { link: "l3".into() }
    );
    let negative = URDF.replace(r#"<mass value="1.5"/>"#, r#"<mass value="-1.5"/>"#);
    assert!(matches!(
        parse_arm::<3>(&negative, "tcp").unwrap_err(),
        UrdfError::InvalidLink { link, body: BodyId::Link(0), error: SpatialError::Model(_) } if link == "l1"
    ));
    let unphysical = URDF.replace(r#"izz="0.04""#, r#"izz="0.4""#);
    assert!(matches!(
        parse_arm::<3>(&unphysical, "tcp").unwrap_err(),
        UrdfError::InvalidLink { link, body: BodyId::Link(0), error: SpatialError::InertiaNotPhysical { .. } } if link == "l1"
    ));
    let zero_axis = URDF.replace(
        r#"<axis xyz="0 1 0"/>
    <limit lower="-1""#,
        r#"<axis xyz="0 0 0"/>
    <limit lower="-1""#,
    );
    assert!(matches!(
        parse_arm::<3>(&zero_axis, "tcp").unwrap_err(),
        UrdfError::InvalidJoint { joint, error: SpatialError::ZeroAxis { .. } } if joint == "j3"
    ));
    let two_parents = URDF.replace(
        r#"<link name="tcp"/>"#,
        r#"<link name="tcp"/><joint name="extra" type="fixed"><parent link="l1"/><child link="tcp"/></joint>"#,
    );
    assert_eq!(
        parse_arm::<3>(&two_parents, "tcp").unwrap_err(),
        UrdfError::SeveralParents { link: "tcp".into() }
    );
    assert!(matches!(
        parse_arm::<3>("<robot><link", "tcp").unwrap_err(),
        UrdfError::Parse { .. }
    ));
}

/// The issue's deck: x, y, z, then rotations about x, y, z; 500 kg, centre of mass
/// (0.1, −0.2, −0.3) m, inertia diag(100, 150, 200) kg m²; the arm at (0.3, 0.1, 0.05) m,
/// turned 30° about z.
pub(super) fn deck() -> SpatialBase<6> {
    let stiffness = SMatrix::<f64, 6, 6>::from_diagonal(&SVector::from_column_slice(&[
        2e5, 2e5, 5e5, 8e5, 8e5, 3e5,
    ]));
    SpatialBase::six_dof(
        RigidBody {
            mass: 500.0,
            com: Vector3::new(0.1, -0.2, -0.3),
            inertia: Matrix3::from_diagonal(&Vector3::new(100.0, 150.0, 200.0)),
        },
        stiffness,
        stiffness * 1e-3,
        Isometry3::from_parts(
            Translation3::new(0.3, 0.1, 0.05),
            UnitQuaternion::from_euler_angles(0.0, 0.0, 30f64.to_radians()),
        ),
    )
}

fn check_model<const N: usize>(arm: SpatialArm<N>) {
    let m = SpatialArmOnBase::new(arm, deck(), Vector3::new(0.0, 0.0, -9.81)).unwrap();
    for k in 0..20 {
        let f = |i: usize| ((k * 31 + i * 17) % 23) as f64 / 11.5 - 1.0;
        let s = State::<N, 6> {
            q: SVector::from_fn(|i, _| 2.0 * f(i)),
            xb: SVector::from_fn(|i, _| 0.05 * f(i + N)),
            qd: SVector::from_fn(|i, _| f(i + 2 * N)),
            xbd: SVector::from_fn(|i, _| 0.3 * f(i + 3 * N)),
        };
        let tau = SVector::<f64, N>::from_fn(|i, _| 10.0 * f(i + 5));
        let fd = SVector::<f64, 6>::from_fn(|i, _| 100.0 * f(i + 7));
        let aba = m.forward_dynamics(&s, &tau, &fd);
        let crba = m.forward_dynamics_blocks(&s, &tau, &fd);
        let scale = 1.0 + crba.qdd.amax().max(crba.xbdd.amax());
        assert!((aba.qdd - crba.qdd).amax() < 1e-10 * scale);
        assert!((aba.xbdd - crba.xbdd).amax() < 1e-10 * scale);
        let (t, f_back) = m.inverse_dynamics(&s, &aba);
        assert!((t - tau).amax() < 1e-9 * (1.0 + tau.amax()));
        assert!((f_back - fd).amax() < 1e-9 * (1.0 + fd.amax()));
    }
}

#[test]
fn duplicate_names_are_refused_naming_them() {
    let link = URDF.replace(
        r#"<link name="tcp"/>"#,
        r#"<link name="tcp"/><link name="l2"/>"#,
    );
    let e = parse_arm::<3>(&link, "tcp").unwrap_err();
    assert_eq!(e, UrdfError::DuplicateLink { link: "l2".into() });
    assert!(e.to_string().contains("\"l2\""), "{e}");
    // A second joint of a name, even to another child, is refused too.
    let joint = URDF.replace(
        r#"<link name="tcp"/>"#,
        r#"<link name="tcp"/><link name="spare"/>
        <joint name="j2" type="fixed"><parent link="tcp"/><child link="spare"/></joint>"#,
    );
    let e = parse_arm::<3>(&joint, "tcp").unwrap_err();
    assert_eq!(e, UrdfError::DuplicateJoint { joint: "j2".into() });
    assert!(e.to_string().contains("\"j2\""), "{e}");
}

/// The message of `e` and its causes, as the examples print them.
fn causes(e: &dyn std::error::Error) -> String {
    let mut text = e.to_string();
    let mut at = e.source();
    while let Some(c) = at {
        text += &format!(": {c}");
        at = c.source();
    }
    text
}

#[test]
fn invalid_links_are_named_with_their_place_in_the_arm() {
    // The first moving link's own mass: named as itself, the body of arm joint 0, not as
    // the arm's root.
    let negative = URDF.replace(r#"<mass value="1.5"/>"#, r#"<mass value="-1.5"/>"#);
    let e = parse_arm::<3>(&negative, "tcp").unwrap_err();
    assert!(
        matches!(&e, UrdfError::InvalidLink { link, body: BodyId::Link(0), .. } if link == "l1")
    );
    let text = causes(&e);
    assert!(
        text.contains("\"l1\"") && text.contains("arm link 0"),
        "{text}"
    );
    assert!(!text.contains("root"), "{text}");
    // A link fixed to the first moving one (the tool, fixed to l2: arm link 1's body).
    let tool = URDF.replace(r#"<mass value="0.5"/>"#, r#"<mass value="NaN"/>"#);
    let e = parse_arm::<3>(&tool, "tcp").unwrap_err();
    assert!(
        matches!(&e, UrdfError::InvalidLink { link, body: BodyId::Link(1), .. } if link == "tool"),
        "{e:?}"
    );
    // A link of the root body is the root's.
    let base = URDF.replace(r#"<mass value="2.0"/>"#, r#"<mass value="-2"/>"#);
    let e = parse_arm::<3>(&base, "tcp").unwrap_err();
    assert!(
        matches!(&e, UrdfError::InvalidLink { link, body: BodyId::ArmRoot, .. } if link == "base"),
        "{e:?}"
    );
    assert!(causes(&e).contains("\"base\""), "{}", causes(&e));
}

#[test]
fn a_point_mass_on_the_last_axis_names_its_joint() {
    // l3 (and the tcp fixed to it) a point mass on j3's axis: j3 turns nothing.
    let point = URDF.replace(
        r#"<inertia ixx="0.002" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.001"/>"#,
        r#"<inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>"#,
    );
    let e = parse_arm::<3>(&point, "tcp").unwrap_err();
    assert_eq!(
        e,
        UrdfError::NoInertiaAboutAxis {
            joint: "j3".into(),
            link: "l3".into()
        }
    );
    assert!(
        e.to_string().contains("\"j3\"") && e.to_string().contains("\"l3\""),
        "{e}"
    );
    // Off the axis, the same point mass is turned: the arm is accepted.
    let off_axis = point.replace(
        r#"<mass value="0.4"/>"#,
        r#"<origin xyz="0.1 0 0"/><mass value="0.4"/>"#,
    );
    assert!(parse_arm::<3>(&off_axis, "tcp").is_ok());
}

#[test]
fn parse_errors_give_the_line() {
    // Cut in the middle: where the text ends, and what that means.
    let cut = &URDF[..URDF.find(r#"<link name="l2">"#).unwrap()];
    let e = parse_arm::<3>(cut, "tcp").unwrap_err();
    let lines = cut.lines().count();
    assert!(
        matches!(&e, UrdfError::Parse { line: Some(l), message, .. } if *l == lines && message.contains("truncated")),
        "{e:?}"
    );
    assert!(!e.to_string().contains("No elements"), "{e}");
    assert!(e.to_string().contains(&format!("line {lines}")), "{e}");
    // Bad XML on a known line (an attribute value without quotes: the parser stops on it).
    let at = URDF.find(r#"<link name="l2">"#).unwrap();
    let line = URDF[..at].lines().count();
    let broken = URDF.replace(r#"<link name="l2">"#, r#"<link name=l2>"#);
    let e = parse_arm::<3>(&broken, "tcp").unwrap_err();
    assert!(
        matches!(&e, UrdfError::Parse { line: Some(l), column: Some(_), .. } if *l == line),
        "{e:?} (line {line})"
    );
    assert!(matches!(
        parse_arm::<3>("  \n", "tcp").unwrap_err(),
        UrdfError::Parse { line: None, message, .. } if message.contains("empty")
    ));
}

#[test]
fn file_errors_name_the_file() {
    let dir = std::env::temp_dir().join(format!("basedamp-urdf-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let missing = dir.join("missing.urdf");
    assert_eq!(
        read_arm::<3>(&missing, "tcp").unwrap_err(),
        UrdfError::FileNotFound {
            path: missing.clone()
        }
    );
    // A folder is not a file: an I/O error, not "not found".
    let e = read_arm::<3>(&dir, "tcp").unwrap_err();
    assert!(
        matches!(&e, UrdfError::Io { path, .. } if *path == dir),
        "{e:?}"
    );
    // The good file reads; errors in a file name it, then say what is wrong and where.
    let good = dir.join("good.urdf");
    std::fs::write(&good, URDF).unwrap();
    assert!(read_arm::<3>(&good, "tcp").is_ok());
    let e = read_arm::<3>(&good, "nowhere").unwrap_err();
    assert_eq!(e.path(), Some(good.as_path()));
    assert_eq!(
        e.inner(),
        &UrdfError::UnknownLink {
            link: "nowhere".into()
        }
    );
    let cut = dir.join("cut.urdf");
    std::fs::write(&cut, &URDF[..URDF.len() / 2]).unwrap();
    let e = read_arm::<3>(&cut, "tcp").unwrap_err();
    assert!(
        matches!(e.inner(), UrdfError::Parse { line: Some(_), .. }),
        "{e:?}"
    );
    let text = causes(&e);
    assert!(text.contains("cut.urdf") && text.contains("line"), "{text}");
    // Not UTF-8: the line of the first bad byte.
    let latin1 = dir.join("latin1.urdf");
    let mut bytes = URDF.as_bytes().to_vec();
    let at = URDF.find("world").unwrap();
    bytes[at] = 0xe9;
    std::fs::write(&latin1, &bytes).unwrap();
    let e = read_arm::<3>(&latin1, "tcp").unwrap_err();
    let line = URDF[..at].lines().count();
    assert!(
        matches!(e.inner(), UrdfError::Parse { line: Some(l), .. } if *l == line),
        "{e:?}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn real_urdf_files_when_the_folder_is_given() {
    let Ok(dir) = std::env::var("BASEDAMP_URDF_DIR") else {
        println!("BASEDAMP_URDF_DIR not set: the UR5 and Panda files are not tested");
        return;
    };
    let dir = std::path::Path::new(&dir);
    let ur5: SpatialArm<6> = read_arm(dir.join("ur5_robot.urdf"), "ee_link").unwrap();
    assert!((ur5.root.mass - 4.0).abs() < 1e-12);
    let masses: Vec<f64> = ur5.links.iter().map(|l| l.body.mass).collect();
    assert_eq!(masses, vec![3.7, 8.393, 2.275, 1.219, 1.219, 0.1879]);
    let axes: Vec<Vector3<f64>> = ur5.links.iter().map(|l| l.joint.axis).collect();
    let (y, z) = (Vector3::y(), Vector3::z());
    assert_eq!(axes, vec![z, y, y, y, z, y]);
    check_model(ur5);

    // The Panda is a tree (two fingers): to the hand, both fingers are welded; to a finger,
    // the chain has 8 joints and the other finger is welded.
    let panda = dir.join("panda.urdf");
    let to_hand: SpatialArm<7> = read_arm(&panda, "panda_hand").unwrap();
    let to_finger: SpatialArm<8> = read_arm(&panda, "panda_leftfinger").unwrap();
    assert!((total_mass(&to_hand) - total_mass(&to_finger)).abs() < 1e-12);
    assert_eq!(to_finger.links[7].joint.kind, JointKind::Prismatic);
    assert_eq!(
        read_arm::<7>(&panda, "panda_leftfinger")
            .unwrap_err()
            .inner(),
        &UrdfError::JointCount {
            end_link: "panda_leftfinger".into(),
            expected: 7,
            found: 8
        }
    );
    check_model(to_hand);
    check_model(to_finger);
}
