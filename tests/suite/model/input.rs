//! Statics in both x_b conventions, and typed errors (never panics) on bad parameters.

use crate::common;

use basedamp::integrate::{Flow, integrate};
use basedamp::model::ModelError;
use basedamp::model::{
    BaseJoint, BaseManipulator, Link, PlanarArmOnBase, PlanarBase, SeedPaper, State,
};
use basedamp::sim::DrivenPlant;
use nalgebra::{Matrix2, SMatrix, SVector, Vector1, Vector2};

fn settles_at<M: BaseManipulator<2, 1>>(plant: &M, s: State<2, 1>) {
    let acc = plant.forward_dynamics(&s, &SVector::zeros(), &SVector::zeros());
    assert!(acc.qdd.amax() < 1e-12 && acc.xbdd.amax() < 1e-12, "{acc:?}");
    let sys = DrivenPlant::unexcited(plant, SVector::zeros());
    let end = integrate(&sys, 0.0, s, 10.0, 1e-3, |_t, _s: &State<2, 1>| {
        Flow::Continue
    })
    .unwrap();
    assert!((end.x.xb - s.xb).amax() < 1e-12 && (end.x.q - s.q).amax() < 1e-12);
}

#[test]
fn hanging_arm_rests_at_the_named_equilibrium() {
    let p = SeedPaper::default();
    let hanging = SeedPaper::hanging();
    // Static-equilibrium origin (default): at rest at x_b = 0.
    let plant = p.build().unwrap();
    settles_at(&plant, State::at_rest(hanging, Vector1::new(0.0)));
    assert_eq!(plant.static_deflection(&hanging)[0], 0.0);
    // Unstretched-spring origin: the base sags by the total weight over the stiffness.
    let plant = SeedPaper {
        static_equilibrium_origin: false,
        ..p
    }
    .build()
    .unwrap();
    let sag = -(p.mb + p.m1 + p.m2) * p.g / p.kb;
    assert!((plant.static_deflection(&hanging)[0] - sag).abs() < 1e-15);
    settles_at(&plant, State::at_rest(hanging, Vector1::new(sag)));
    // The closed form rests at the same places.
    settles_at(
        &p.closed_form().unwrap(),
        State::at_rest(hanging, Vector1::new(0.0)),
    );
    let closed = SeedPaper {
        static_equilibrium_origin: false,
        ..p
    }
    .closed_form()
    .unwrap();
    settles_at(&closed, State::at_rest(hanging, Vector1::new(sag)));
}

#[test]
fn closed_form_validates_like_the_general_model() {
    let p = SeedPaper::default();
    for bad in [
        SeedPaper { m1: -0.1, ..p },
        SeedPaper { a2: 0.0, ..p },
        SeedPaper { kb: f64::NAN, ..p },
        SeedPaper {
            mb: f64::INFINITY,
            ..p
        },
    ] {
        // Compared as text: the errors carry the value, and NaN is not equal to itself.
        let (a, b) = (bad.closed_form().unwrap_err(), bad.build().unwrap_err());
        assert_eq!(format!("{a:?}"), format!("{b:?}"));
    }
}

fn base1(inertia: f64, stiffness: f64, damping: f64, dir: Vector2<f64>) -> PlanarBase<1> {
    PlanarBase {
        joints: [BaseJoint::Translation { direction: dir }],
        inertia: SMatrix::<f64, 1, 1>::new(inertia),
        damping: SMatrix::<f64, 1, 1>::new(damping),
        stiffness: SMatrix::<f64, 1, 1>::new(stiffness),
        own_weight: SVector::zeros(),
        mount: Vector2::zeros(),
    }
}

fn build(link: Link, base: PlanarBase<1>) -> Result<PlanarArmOnBase<1, 1>, ModelError> {
    PlanarArmOnBase::new([link], base, Vector2::new(0.0, -9.81))
}

#[test]
fn bad_parameters_are_typed_errors() {
    let up = Vector2::new(0.0, 1.0);
    let good_base = base1(1.0, 100.0, 0.1, up);
    let good = Link::point_mass(0.3, 1.0);
    assert!(build(good, good_base).is_ok());
    let cases: Vec<(Result<PlanarArmOnBase<1, 1>, ModelError>, &str)> = vec![
        (build(Link { mass: 0.0, ..good }, good_base), "link mass"),
        (build(Link { mass: -1.0, ..good }, good_base), "link mass"),
        (
            build(
                Link {
                    length: 0.0,
                    ..good
                },
                good_base,
            ),
            "link length",
        ),
        (
            build(
                Link {
                    length: f64::NAN,
                    ..good
                },
                good_base,
            ),
            "link length",
        ),
        (
            build(
                Link {
                    inertia: -0.1,
                    ..good
                },
                good_base,
            ),
            "link inertia",
        ),
        (
            build(
                Link {
                    com: f64::INFINITY,
                    ..good
                },
                good_base,
            ),
            "centre-of-mass",
        ),
        (
            build(good.with_friction(0.1, 0.1, 0.0), good_base),
            "sharpness",
        ),
        (build(good, base1(0.0, 100.0, 0.1, up)), "M_b"),
        (build(good, base1(1.0, -5.0, 0.1, up)), "K_b"),
        (build(good, base1(1.0, 100.0, -0.1, up)), "C_b"),
        (build(good, base1(1.0, f64::NAN, 0.1, up)), "K_b"),
        (
            build(good, base1(1.0, 100.0, 0.1, Vector2::zeros())),
            "zero-length",
        ),
    ];
    for (r, needle) in cases {
        let e = r.expect_err(needle);
        assert!(
            e.to_string().contains(needle),
            "'{e}' should mention '{needle}'"
        );
    }
}

#[test]
fn non_symmetric_and_indefinite_matrices_are_rejected() {
    let m = common::mixed_model::<2, 2>();
    let mut base = *m.base();
    base.stiffness = Matrix2::new(900.0, 10.0, 0.0, 900.0);
    let e = PlanarArmOnBase::new(*m.links(), base, m.gravity()).unwrap_err();
    assert!(
        matches!(
            e,
            ModelError::NotSymmetric {
                what: "base stiffness K_b",
                ..
            }
        ),
        "{e}"
    );
    base.stiffness = Matrix2::new(1.0, 2.0, 2.0, 1.0);
    let e = PlanarArmOnBase::new(*m.links(), base, m.gravity()).unwrap_err();
    match e {
        ModelError::NotPositiveDefinite {
            what,
            min_eigenvalue,
        } => {
            assert_eq!(what, "base stiffness K_b");
            assert!((min_eigenvalue + 1.0).abs() < 1e-12);
        }
        other => panic!("{other}"),
    }
    base.stiffness = Matrix2::identity();
    base.inertia = Matrix2::new(1.0, 0.0, 0.0, -1.0);
    assert!(matches!(
        PlanarArmOnBase::new(*m.links(), base, m.gravity()),
        Err(ModelError::NotPositiveDefinite {
            what: "base inertia M_b",
            ..
        })
    ));
}

#[test]
fn non_finite_state_gives_nan_not_panic() {
    let plant = SeedPaper::default().build().unwrap();
    let s = State::at_rest(Vector2::new(f64::NAN, 0.0), Vector1::new(0.0));
    let acc = plant.forward_dynamics(&s, &SVector::zeros(), &SVector::zeros());
    assert!(acc.qdd.iter().any(|v| v.is_nan()));
    let closed = SeedPaper::default().closed_form().unwrap();
    let acc = closed.forward_dynamics(&s, &SVector::zeros(), &SVector::zeros());
    assert!(acc.qdd.iter().chain(acc.xbdd.iter()).all(|v| v.is_nan()));
}

#[test]
fn friction_opposes_motion_smoothly() {
    let link = Link::point_mass(0.3, 1.0).with_friction(0.5, 0.2, 40.0);
    let plant = build(link, base1(1.0, 100.0, 0.0, Vector2::new(0.0, 1.0))).unwrap();
    for w in [-2.0, -0.01, 0.0, 0.01, 2.0] {
        let s = State {
            qd: Vector1::new(w),
            ..State::zeros()
        };
        let f = plant.bias(&s).arm.friction[0];
        let expected = 0.5 * w + 0.2 * (40.0f64 * w).tanh();
        assert!((f - expected).abs() < 1e-15);
        assert!(f * w >= 0.0);
    }
}
