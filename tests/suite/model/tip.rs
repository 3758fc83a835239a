//! The one tip interface of planar and spatial arms: the geometric Jacobian against central
//! finite differences of the forward kinematics (position and orientation), the spatial
//! one-pass form against the unit-rate default, the base twist against finite differences
//! in the base coordinates, a planar arm's tip frame against the same chain built as a
//! spatial one, and the spatial one-pass pose and Jacobians and exact velocity product
//! against the plain forms and central differences of the twist.

use super::spatial::{planar_pair, random_model};
use basedamp::control::tip_jacobian;
use basedamp::model::{State, TipFrame, TipFrameKinematics, twist};
use nalgebra::{SMatrix, SVector, Vector3};

/// A model seen only through `tip_frame`: the trait's default Jacobians.
struct Defaults<'a, M>(&'a M);

impl<M: TipFrameKinematics<N, P>, const N: usize, const P: usize> TipFrameKinematics<N, P>
    for Defaults<'_, M>
{
    fn tip_frame(&self, state: &State<N, P>) -> TipFrame {
        self.0.tip_frame(state)
    }
}

/// The rotation vector taking frame `a` to frame `b` (world axes).
fn rotation_between(a: &TipFrame, b: &TipFrame) -> Vector3<f64> {
    (b.pose.rotation * a.pose.rotation.inverse()).scaled_axis()
}

/// The twist per unit rate of coordinate `c` by central differences of the pose.
fn fd_column(frame: impl Fn(f64) -> TipFrame, h: f64) -> SVector<f64, 6> {
    let (minus, plus) = (frame(-h), frame(h));
    let v = (plus.pose.translation.vector - minus.pose.translation.vector) / (2.0 * h);
    let w = rotation_between(&minus, &plus) / (2.0 * h);
    SVector::<f64, 6>::new(v.x, v.y, v.z, w.x, w.y, w.z)
}

fn check_against_differences<M, const N: usize, const P: usize>(m: &M, seed: u64)
where
    M: TipFrameKinematics<N, P>,
{
    const H: f64 = 1e-6;
    let q = SVector::<f64, N>::from_fn(|i, _| 0.7 * ((seed + i as u64) as f64).sin());
    let xb = SVector::<f64, P>::from_fn(|j, _| 0.2 * ((seed * 3 + j as u64) as f64).cos());
    let j = m.geometric_jacobian(&q, &xb);
    let scale = 1.0 + j.amax();
    for c in 0..N {
        let fd = fd_column(
            |d| {
                let mut qc = q;
                qc[c] += d;
                m.tip_frame(&State::at_rest(qc, xb))
            },
            H,
        );
        let err = (j.column(c) - fd).amax();
        assert!(
            err < 1e-7 * scale,
            "joint {c}: {} vs {fd} ({err:e})",
            j.column(c)
        );
    }
    let default = Defaults(m).geometric_jacobian(&q, &xb);
    assert!((j - default).amax() < 1e-12 * scale, "{j} vs {default}");
    // The base twist: linear in ẋ_b, each column the finite difference in that coordinate.
    let xbd = SVector::<f64, P>::from_fn(|k, _| 0.3 + 0.1 * k as f64);
    let mut fd_twist = SVector::<f64, 6>::zeros();
    for k in 0..P {
        let col = fd_column(
            |d| {
                let mut x = xb;
                x[k] += d;
                m.tip_frame(&State::at_rest(q, x))
            },
            H,
        );
        fd_twist += col * xbd[k];
    }
    let bt = m.base_twist(&q, &xb, &xbd);
    assert!(
        (bt - fd_twist).amax() < 1e-7 * (1.0 + fd_twist.amax()),
        "base twist {bt} vs {fd_twist}"
    );
    assert!((bt - Defaults(m).base_twist(&q, &xb, &xbd)).amax() < 1e-12 * (1.0 + bt.amax()));
}

#[test]
fn spatial_geometric_jacobian_equals_finite_differences_of_the_pose() {
    for seed in 1..6 {
        check_against_differences(&random_model::<6, 6>(seed, true, false), seed);
        check_against_differences(&random_model::<3, 2>(seed + 10, true, false), seed);
    }
}

#[test]
fn planar_tip_frame_equals_the_spatial_chain_and_the_planar_jacobian() {
    for seed in 1..6 {
        let (planar, spatial) = planar_pair::<3, 2>(seed, true, false);
        check_against_differences(&planar, seed);
        let q = SVector::<f64, 3>::new(0.3, -0.8, 1.1);
        let xb = SVector::<f64, 2>::new(0.05, 0.2);
        let s = State {
            q,
            xb,
            qd: SVector::from([0.4, -0.2, 0.9]),
            xbd: SVector::from([0.1, -0.3]),
        };
        let (a, b) = (planar.tip_frame(&s), spatial.tip_frame(&s));
        assert!(
            (a.pose.translation.vector - b.pose.translation.vector).amax() < 1e-12,
            "{a:?} vs {b:?}"
        );
        assert!(rotation_between(&a, &b).norm() < 1e-12);
        assert!((a.velocity - b.velocity).amax() < 1e-12);
        assert!((a.angular_velocity - b.angular_velocity).amax() < 1e-12);
        let (jp, js) = (
            planar.geometric_jacobian(&q, &xb),
            spatial.geometric_jacobian(&q, &xb),
        );
        assert!((jp - js).amax() < 1e-12, "{jp} vs {js}");
        // The planar arm's 2-D tip Jacobian is the first two rows; it moves nothing out of
        // the plane and turns only about z.
        let j2: SMatrix<f64, 2, 3> = tip_jacobian(&planar, &q, &xb);
        assert!((jp.fixed_rows::<2>(0) - j2).amax() < 1e-12);
        assert!(jp.fixed_rows::<3>(2).amax() < 1e-15);
        assert!((jp.row(5) - SMatrix::<f64, 1, 3>::repeat(1.0)).amax() < 1e-15);
    }
}

/// The twist's rate along the motion, the rates held, by central differences (`O(δ²)`).
fn twist_rate<M: TipFrameKinematics<N, P>, const N: usize, const P: usize>(
    m: &M,
    s: &State<N, P>,
    h: f64,
) -> SVector<f64, 6> {
    let at = |d: f64| {
        twist(&m.tip_frame(&State {
            q: s.q + s.qd * d,
            xb: s.xb + s.xbd * d,
            ..*s
        }))
    };
    (at(h) - at(-h)) / (2.0 * h)
}

#[test]
fn spatial_one_pass_jacobians_and_velocity_product_equal_the_plain_forms() {
    for seed in 1..6 {
        let m = random_model::<6, 6>(seed, true, false);
        let f = |i: usize, a: f64| a * ((seed * 7 + i as u64) as f64).sin();
        let s = State {
            q: SVector::from_fn(|i, _| f(i, 1.1)),
            xb: SVector::from_fn(|i, _| f(i + 6, 0.3)),
            qd: SVector::from_fn(|i, _| f(i + 12, 1.5)),
            xbd: SVector::from_fn(|i, _| f(i + 18, 0.8)),
        };
        let (fast, plain) = (
            m.tip_jacobians(&s.q, &s.xb),
            Defaults(&m).tip_jacobians(&s.q, &s.xb),
        );
        let scale = 1.0 + fast.arm.amax().max(fast.base.amax());
        assert!((fast.arm - plain.arm).amax() < 1e-12 * scale);
        assert!((fast.base - plain.base).amax() < 1e-12 * scale);
        assert!(
            (fast.pose.translation.vector - plain.pose.translation.vector).amax() < 1e-12
                && fast.pose.rotation.angle_to(&plain.pose.rotation) < 1e-12
        );
        // The twist is J q̇ + J_b ẋ_b.
        let t = twist(&m.tip_frame(&s));
        assert!((fast.arm * s.qd + fast.base * s.xbd - t).amax() < 1e-12 * (1.0 + t.amax()));
        // The exact velocity product against central differences at two steps: the
        // difference falls as δ² (so it is the differences' error, not the product's).
        let exact = m.tip_bias(&s);
        let (e1, e2) = (
            (twist_rate(&m, &s, 1e-3) - exact).amax(),
            (twist_rate(&m, &s, 5e-4) - exact).amax(),
        );
        let size = 1.0 + exact.amax();
        assert!(e1 < 1e-5 * size && e1 / e2 > 3.5, "{exact}: {e1:e}, {e2:e}");
        // The default forward difference agrees to its first order in 10⁻⁴ s.
        let fd = Defaults(&m).tip_bias(&s);
        assert!((fd - exact).amax() < 1e-2 * size, "{fd} vs {exact}");
    }
}
