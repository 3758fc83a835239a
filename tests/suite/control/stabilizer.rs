//! The boundary-layer stabilizer: its settings are validated, its LQR design refuses a
//! posture without authority, and its posture-aware regularization meets the requested
//! damping wherever the fast subsystem is well conditioned while bounding the command near
//! singular postures.

use crate::common;

use basedamp::control::{FastGain, LqrWeights, Stabilizer};
use basedamp::linalg::RiccatiError;
use basedamp::model::{BaseManipulator, SeedPaper};
use basedamp::perturbation::SlowFast;
use common::mixed_model;
use nalgebra::{DMatrix, SMatrix, SVector, Vector1, Vector2};

fn at_rest<M: BaseManipulator<N, P>, const N: usize, const P: usize>(
    m: &M,
    q: &SVector<f64, N>,
) -> SlowFast<N, P> {
    SlowFast::new(m, q, &SVector::zeros(), &SVector::zeros()).unwrap()
}

fn sigma_min<const N: usize, const P: usize>(sf: &SlowFast<N, P>) -> f64 {
    let h = DMatrix::from_column_slice(P, N, sf.h_a.as_slice());
    let mut s: Vec<f64> = h.singular_values().iter().copied().collect();
    s.sort_by(f64::total_cmp);
    s[0]
}

#[test]
fn lqr_at_the_hanging_posture_is_an_error() {
    let plant = SeedPaper::default().build().unwrap();
    // Hanging straight down the joints move horizontally and cannot push the vertical base:
    // H̄^a is rounding noise (the unchecked design returned a gain of −5.3e18).
    let sf = at_rest(&plant, &SeedPaper::hanging());
    let e = Stabilizer::lqr(&sf, &LqrWeights::damping(&sf, 0.3)).unwrap_err();
    assert!(
        matches!(e, RiccatiError::NotStabilizable { re, margin, .. } if re.abs() < 1e-9 && margin < 1e-12),
        "{e:?}"
    );
    // 0.05 rad away the authority is small but real: a finite, stabilizing design.
    let q = SeedPaper::hanging() + Vector2::new(0.05, 0.0);
    let sf = at_rest(&plant, &q);
    let st = Stabilizer::lqr(&sf, &LqrWeights::damping(&sf, 0.3)).unwrap();
    let z = st.achieved_damping_ratios(&sf);
    assert!(z.iter().all(|z| (z - 0.3).abs() < 1e-6), "{z:?}");
    // Weights with a NaN are named.
    let sf = at_rest(&plant, &Vector2::new(0.3, 0.5));
    let e = Stabilizer::lqr(&sf, &LqrWeights::damping(&sf, f64::NAN)).unwrap_err();
    assert!(
        matches!(e, RiccatiError::NotFinite { what: "Q", .. }),
        "{e:?}"
    );
}

#[test]
fn invalid_settings_are_named() {
    let name = |r: Result<Stabilizer<2, 1>, basedamp::error::ParameterError>| r.unwrap_err().name;
    let paper = |gain| Stabilizer::<2, 1>::paper(gain);
    assert_eq!(
        name(paper(FastGain::Damping { zeta: f64::NAN })),
        "FastGain::Damping::zeta"
    );
    assert_eq!(
        name(paper(FastGain::Damping { zeta: -0.1 })),
        "FastGain::Damping::zeta"
    );
    assert_eq!(
        name(paper(FastGain::PolePlacement {
            omega: f64::NAN,
            zeta: 0.7
        })),
        "FastGain::PolePlacement::omega"
    );
    assert_eq!(
        name(paper(FastGain::PolePlacement {
            omega: 20.0,
            zeta: f64::INFINITY
        })),
        "FastGain::PolePlacement::zeta"
    );
    let st = Stabilizer::<2, 1>::damping(0.3).unwrap();
    assert_eq!(name(st.with_max_command(-1.0)), "Stabilizer::max_command");
    assert_eq!(
        name(st.with_max_command(f64::NAN)),
        "Stabilizer::max_command"
    );
    assert_eq!(
        name(st.with_regularization(f64::NAN)),
        "Stabilizer::regularization"
    );
    assert_eq!(
        name(st.with_regularization(-0.1)),
        "Stabilizer::regularization"
    );
    assert_eq!(
        name(st.with_motion_budget(0.0)),
        "Stabilizer::motion_budget (rad)"
    );
    assert_eq!(
        name(st.with_authority_floor(1.5)),
        "Stabilizer::authority_floor"
    );
    assert_eq!(
        name(st.with_authority_floor(f64::NAN)),
        "Stabilizer::authority_floor"
    );
    let mut kp = SMatrix::<f64, 2, 1>::zeros();
    kp[1] = f64::INFINITY;
    let fixed = FastGain::Fixed {
        kp,
        kd: SMatrix::zeros(),
    };
    assert_eq!(name(Stabilizer::with_gain(fixed)), "FastGain::Fixed::kp");
    assert_eq!(name(paper(fixed)), "FastGain::Fixed::kp");
    // Every constructor checks; valid settings pass, with the bounds +∞ allowed.
    assert!(Stabilizer::<2, 1>::damping(f64::NAN).is_err());
    assert!(Stabilizer::<2, 1>::pole_placement(0.0, 0.7).is_err());
    assert!(Stabilizer::<2, 1>::damping(0.7).is_ok());
    let st = paper(FastGain::PolePlacement {
        omega: 20.0,
        zeta: 0.7,
    })
    .and_then(|s| s.with_max_command(50.0))
    .and_then(|s| s.with_regularization(0.0))
    .and_then(|s| s.with_motion_budget(f64::INFINITY))
    .and_then(|s| s.with_authority_floor(1.0))
    .unwrap();
    assert_eq!(
        (st.regularization(), st.motion_budget()),
        (0.0, f64::INFINITY)
    );
}

#[test]
fn requested_damping_is_met_at_ordinary_postures() {
    let plant = SeedPaper::default().build().unwrap();
    let st = Stabilizer::<2, 1>::paper(FastGain::Damping { zeta: 0.7 }).unwrap();
    // The step's two postures, and others well away from the vertical.
    for q in [
        Vector2::new(0.0, 0.0),
        Vector2::new(1.0, 1.0),
        Vector2::new(0.3, 0.5),
        Vector2::new(-0.8, 1.5),
        Vector2::new(2.5, -1.0),
    ] {
        let sf = at_rest(&plant, &q);
        // Ordinary means σ_min(H̄^a) above the threshold 2 ρ · authority scale.
        assert!(
            sigma_min(&sf) >= 2.0 * st.regularization() * sf.authority_scale(),
            "{q}"
        );
        assert_eq!(st.damping_factor(&sf), 0.0);
        let z = st.achieved_damping_ratios(&sf);
        assert!(z.iter().all(|z| (z - 0.7).abs() < 1e-6), "{q}: {z:?}");
        // The closed form: η̈ + 2ζω η̇ + ω² η = 0 with ω = √K^cl, poles −ζω ± iω√(1 − ζ²).
        let w = sf.k_cl[0].sqrt();
        for l in st.fast_poles(&sf) {
            assert!((l.re + 0.7 * w).abs() < 1e-9 * w, "{q}: {l}");
            assert!(
                (l.im.abs() - w * (1.0f64 - 0.49).sqrt()).abs() < 1e-9 * w,
                "{q}: {l}"
            );
        }
        // A constant damping factor λ_max would have cost damping there.
        let constant = st.regularization() * sf.authority_scale();
        let s = sigma_min(&sf);
        assert!(0.7 * s * s / (s * s + constant * constant) < 0.7 - 1e-3);
    }
    // Pole placement too: |λ| = ω, ζ as asked.
    let st = Stabilizer::<2, 1>::paper(FastGain::PolePlacement {
        omega: 30.0,
        zeta: 0.7,
    })
    .unwrap();
    let sf = at_rest(&plant, &Vector2::new(0.3, 0.5));
    for l in st.fast_poles(&sf) {
        assert!(
            (l.norm() - 30.0).abs() < 1e-6 * 30.0 && (-l.re / l.norm() - 0.7).abs() < 1e-6,
            "{l}"
        );
    }
}

#[test]
fn requested_damping_is_met_with_several_base_dof() {
    // (6, 3): P = 3 goes through the LDLᵀ test of σ_min ≥ 2λ_max or the Jacobi eigenvalues.
    let m = mixed_model::<6, 3>();
    let st = Stabilizer::<6, 3>::paper(FastGain::Damping { zeta: 0.7 }).unwrap();
    // At q = 0.4 the arm is close to losing authority (σ below λ_max): full damping factor,
    // which needs σ_min from the eigenvalues (the LDLᵀ test only says it is below 2λ_max).
    let sf = at_rest(&m, &SVector::<f64, 6>::repeat(0.4));
    let lambda_max = st.regularization() * sf.authority_scale();
    assert!(sigma_min(&sf) < lambda_max);
    assert!((st.damping_factor(&sf) - lambda_max).abs() < 1e-15 * lambda_max);
    let z = st.achieved_damping_ratios(&sf);
    assert!(z.iter().all(|z| *z > 0.05 && *z < 0.7 - 1e-3), "{z:?}");
    // Well-conditioned postures get exactly what was asked.
    let mut exact = 0;
    for k in 0..40 {
        let q = SVector::<f64, 6>::from_fn(|i, _| (1.3 * (k * 6 + i) as f64).sin() * 1.5);
        let sf = at_rest(&m, &q);
        let s = sigma_min(&sf);
        let lambda_max = st.regularization() * sf.authority_scale();
        let lambda = st.damping_factor(&sf);
        let expected = if s <= lambda_max {
            lambda_max
        } else if s < 2.0 * lambda_max {
            (s * (2.0 * lambda_max - s)).sqrt()
        } else {
            0.0
        };
        assert!(
            (lambda - expected).abs() <= 1e-9 * lambda_max,
            "{q}: {lambda} vs {expected}"
        );
        if s >= 2.0 * lambda_max * (1.0 + 1e-9) {
            exact += 1;
            let z = st.achieved_damping_ratios(&sf);
            assert!(z.iter().all(|z| (z - 0.7).abs() < 1e-6), "{q}: {z:?}");
        }
    }
    assert!(exact >= 5, "only {exact} well-conditioned postures");
    // N < P: no authority in some direction, so the full damping factor.
    let m = mixed_model::<1, 2>();
    let sf = at_rest(&m, &SVector::<f64, 1>::new(0.4));
    let st = Stabilizer::<1, 2>::paper(FastGain::Damping { zeta: 0.7 }).unwrap();
    assert!((st.damping_factor(&sf) - st.regularization() * sf.authority_scale()).abs() < 1e-15);
}

#[test]
fn command_stays_bounded_and_continuous_near_the_singular_posture() {
    let plant = SeedPaper::default().build().unwrap();
    let st = Stabilizer::<2, 1>::paper(FastGain::Damping { zeta: 0.7 }).unwrap();
    let eta = Vector1::new(0.01);
    let eta_d = Vector1::new(0.2);
    let mut last: Option<(f64, f64)> = None;
    let mut seen_transition = false;
    // Sweep q1 through the hanging posture, across the whole transition of the damping factor.
    for k in -3000..=3000 {
        let q = Vector2::new(-std::f64::consts::FRAC_PI_2 + k as f64 * 2e-4, 0.0);
        let sf = at_rest(&plant, &q);
        let lambda_max = st.regularization() * sf.authority_scale();
        let v = (sf.k_cl.map(f64::sqrt) * eta_d * 1.4).amax();
        let u = st.command(&sf, &eta, &eta_d);
        assert!(u.iter().all(|x| x.is_finite()));
        assert!(
            u.norm() <= v / (2.0 * lambda_max) * (1.0 + 1e-12),
            "{q}: {u}"
        );
        let lambda = st.damping_factor(&sf);
        let s = sigma_min(&sf);
        if s > lambda_max && s < 2.0 * lambda_max {
            seen_transition = true;
            // On the transition the gain σ/(σ² + λ²) is exactly 1/(2λ_max).
            assert!((u.norm() - v / (2.0 * lambda_max)).abs() < 1e-9 * u.norm());
        }
        if let Some((l0, u0)) = last {
            // Continuous: the 2e-4 rad steps move λ and |u| by small amounts only.
            assert!(
                (lambda - l0).abs() < 0.05 * lambda_max,
                "{q}: λ {l0} → {lambda}"
            );
            assert!((u.norm() - u0).abs() < 0.05 * v / (2.0 * lambda_max), "{q}");
        }
        last = Some((lambda, u.norm()));
    }
    assert!(seen_transition);
    // At the singular posture itself: the full damping factor and (almost) no command.
    let sf = at_rest(&plant, &SeedPaper::hanging());
    assert_eq!(
        st.damping_factor(&sf),
        st.regularization() * sf.authority_scale()
    );
    assert!(st.command(&sf, &eta, &eta_d).norm() < 1e-9);
}
