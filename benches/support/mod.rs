//! Shared bench models and the naive baselines the optimized paths are measured against.
#![allow(dead_code)]

use basedamp::control::{Stabilizer, TrackingController};
use basedamp::fuzzy::anfis::{AnfisOptions, Dataset, train};
use basedamp::fuzzy::{FuzzyTracking, MembershipFn, Tsk};
use basedamp::integrate::Flow;
use basedamp::model::MassBlocks;
use basedamp::model::{BaseJoint, BaseManipulator, Link, PlanarArmOnBase, PlanarBase, State};
use basedamp::perturbation::SlowFast;
use basedamp::reference::Reference;
use nalgebra::{DMatrix, Matrix3, SMatrix, SVector, Vector2};

/// A chain of uniform rods on a base alternating translations and rotations.
pub fn chain<const N: usize, const P: usize>() -> PlanarArmOnBase<N, P> {
    let links = [Link::uniform_rod(0.3, 1.0); N];
    let joints: [BaseJoint; P] = std::array::from_fn(|j| {
        if j % 2 == 0 {
            BaseJoint::Translation {
                direction: Vector2::new((j as f64).cos(), (j as f64).sin()),
            }
        } else {
            BaseJoint::Rotation {
                pivot: Vector2::new(0.1, 0.0),
            }
        }
    });
    let base = PlanarBase {
        joints,
        inertia: SMatrix::identity() * 3.0,
        damping: SMatrix::identity(),
        stiffness: SMatrix::identity() * 800.0,
        own_weight: SVector::zeros(),
        mount: Vector2::zeros(),
    };
    PlanarArmOnBase::new(links, base, Vector2::new(0.0, -9.81)).unwrap()
}

/// A generic moving state (for P = 1 the base is at rest: `x_b = ẋ_b = 0`).
pub fn state<const N: usize, const P: usize>() -> State<N, P> {
    State {
        q: SVector::from_fn(|i, _| 0.3 + 0.1 * i as f64),
        xb: SVector::from_fn(|i, _| 0.01 * i as f64),
        qd: SVector::from_fn(|i, _| 0.5 - 0.2 * i as f64),
        xbd: SVector::from_fn(|i, _| 0.1 * i as f64),
    }
}

/// A state with the base moving (`x_b ≠ 0`, `ẋ_b ≠ 0` in every coordinate), where the fast
/// control `u_f` is not zero: the state the controller benchmarks run at.
pub fn moving_state<const N: usize, const P: usize>() -> State<N, P> {
    State {
        xb: SVector::from_fn(|i, _| 0.01 * (i + 1) as f64),
        xbd: SVector::from_fn(|i, _| 0.1 * (i + 1) as f64),
        ..state()
    }
}

/// The 441-sample reference surface `1.5 tanh(2e) + 0.8 tanh(ė)`.
pub fn reference_surface() -> Dataset<2> {
    let (mut xs, mut ys) = (Vec::new(), Vec::new());
    for i in 0..21 {
        for j in 0..21 {
            let (e, ed) = (-1.0 + 0.1 * i as f64, -1.0 + 0.1 * j as f64);
            xs.push([e, ed]);
            ys.push(1.5 * (2.0 * e).tanh() + 0.8 * ed.tanh());
        }
    }
    Dataset::new(xs, ys).unwrap()
}

/// A 25-rule system after 20 ANFIS epochs (slopes no longer integers).
pub fn trained_fis() -> Tsk<2, 5> {
    let initial = Tsk::<2, 5>::grid([[-1.0, 1.0], [-1.0, 1.0]]).unwrap();
    train(
        &initial,
        &reference_surface(),
        None,
        &AnfisOptions {
            epochs: 20,
            ..Default::default()
        },
        |_: &_| Flow::Continue,
    )
    .unwrap()
    .system
}

/// Two trained 25-rule controllers, for the Table 1 arm.
pub fn fuzzy_pair() -> FuzzyTracking<2, 5> {
    let f = trained_fis();
    FuzzyTracking {
        joints: [f.clone(), f],
        feedforward: true,
    }
}

/// The straightforward evaluation: one `powf` per bell, then the rules.
pub fn naive_eval(sys: &Tsk<2, 5>, x: &[f64; 2]) -> f64 {
    let mut mu = [[0.0; 5]; 2];
    for i in 0..2 {
        for m in 0..5 {
            mu[i][m] = match sys.inputs()[i].mfs[m] {
                MembershipFn::Bell { a, b, c } => {
                    1.0 / (1.0 + ((x[i] - c) / a).abs().powf(2.0 * b))
                }
                other => other.eval(x[i]),
            };
        }
    }
    let (mut sw, mut swf) = (0.0, 0.0);
    for rule in sys.rules() {
        let w = sys.firing(rule, &mu);
        sw += w;
        swf += w * sys.consequents()[rule.consequent].eval(x);
    }
    swf / sw
}

/// The fuzzy tracking law evaluated the straightforward way ([`naive_eval`] per joint): the
/// slow part of the fully straightforward controller step.
pub struct NaiveFuzzy<'a>(pub &'a FuzzyTracking<2, 5>);

impl TrackingController<2> for NaiveFuzzy<'_> {
    fn slow_control(
        &self,
        e: &SVector<f64, 2>,
        e_dot: &SVector<f64, 2>,
        reference: &Reference<2>,
    ) -> SVector<f64, 2> {
        SVector::from_fn(|i, _| {
            let u = naive_eval(&self.0.joints[i], &[e[i], e_dot[i]]);
            if self.0.feedforward {
                u + reference.qdd[i]
            } else {
                u
            }
        })
    }
}

/// The blocks `(H11, H12, H21, H22)` of the inverse mass matrix `H = M⁻¹` (eq. 5).
pub struct InverseBlocks<const N: usize, const P: usize> {
    /// `H11` (N×N).
    pub h11: SMatrix<f64, N, N>,
    /// `H12` (N×P).
    pub h12: SMatrix<f64, N, P>,
    /// `H21` (P×N).
    pub h21: SMatrix<f64, P, N>,
    /// `H22` (P×P).
    pub h22: SMatrix<f64, P, P>,
}

/// `M⁻¹`'s blocks for any `N, P` on the stack, by the block-inversion formula (the full
/// `(N+P)×(N+P)` matrix has no const-generic type): with `D = M_bb`, `B = M_rb`,
/// `H11 = (M_r − B D⁻¹ Bᵀ)⁻¹`, `H12 = −H11 B D⁻¹`, `H21 = −D⁻¹ Bᵀ H11`,
/// `H22 = D⁻¹ + D⁻¹ Bᵀ H11 B D⁻¹`.
pub fn blockwise_inverse<const N: usize, const P: usize>(
    m: &MassBlocks<N, P>,
) -> InverseBlocks<N, P> {
    let d_inv = m.m_bb.try_inverse().expect("M_bb invertible");
    let b_d_inv = m.m_rb * d_inv;
    let h11 = (m.m_r - b_d_inv * m.m_rb.transpose())
        .try_inverse()
        .expect("Schur complement invertible");
    let h12 = -(h11 * b_d_inv);
    let h21 = -(d_inv * m.m_rb.transpose() * h11);
    let h22 = d_inv - h21 * b_d_inv;
    InverseBlocks { h11, h12, h21, h22 }
}

/// `M⁻¹`'s blocks for the Table 1 plant (`N = 2, P = 1`), as eq. (5) reads: invert the whole
/// 3×3 mass matrix on the stack and cut it into blocks.
pub fn full_inverse_3x3(m: &MassBlocks<2, 1>) -> InverseBlocks<2, 1> {
    let (r, rb, bb) = (&m.m_r, &m.m_rb, m.m_bb[0]);
    let full = Matrix3::new(
        r[(0, 0)],
        r[(0, 1)],
        rb[0],
        r[(1, 0)],
        r[(1, 1)],
        rb[1],
        rb[0],
        rb[1],
        bb,
    );
    let h = full.try_inverse().expect("mass matrix invertible");
    InverseBlocks {
        h11: h.fixed_view::<2, 2>(0, 0).into_owned(),
        h12: h.fixed_view::<2, 1>(0, 2).into_owned(),
        h21: h.fixed_view::<1, 2>(2, 0).into_owned(),
        h22: h.fixed_view::<1, 1>(2, 2).into_owned(),
    }
}

/// The composite controller computed the way eqs. (5)–(9), (12), (15) and (22) are written,
/// on stack matrices, with `inverse` giving the blocks of `M⁻¹`: the blocks at the slow
/// state (`x_b = ẋ_b = 0`), `H̄22ᵃ = H̄22 − H̄21 H̄11⁻¹ H̄12`, `H̄ᵃ = H̄21 H̄11⁻¹`,
/// `K̄^cl = H̄22ᵃ K_b`, the slow manifold `x̄_b = (K̄^cl)⁻¹(−H̄22ᵃ C̄_br + H̄ᵃ ū)`, the
/// stabilizer's command on a [`SlowFast::from_parts`] of those (so the same authority
/// scale as the fast step), and eq. (9) at the state,
/// `τ = H11⁻¹(u + H11 c_arm + H12 c_base)`. The paper's rate `η̇ = ẋ_b` (no
/// `relative_rate`).
pub fn literal_step_with<M, T, const N: usize, const P: usize>(
    inverse: impl Fn(&MassBlocks<N, P>) -> InverseBlocks<N, P>,
    model: &M,
    tracking: &T,
    stabilizer: &Stabilizer<N, P>,
    s: &State<N, P>,
    r: &Reference<N>,
) -> SVector<f64, N>
where
    M: BaseManipulator<N, P>,
    T: TrackingController<N>,
{
    let u_bar = tracking.slow_control(&(r.q - s.q), &(r.qd - s.qd), r);
    let slow = State {
        xb: SVector::zeros(),
        xbd: SVector::zeros(),
        ..*s
    };
    let slow_mass = model.mass_blocks(&slow.q, &slow.xb);
    let h = inverse(&slow_mass);
    let h11_inv = h.h11.try_inverse().expect("H11 invertible");
    let h22a = h.h22 - h.h21 * h11_inv * h.h12;
    let ha = h.h21 * h11_inv;
    let k_cl = h22a * model.base_stiffness();
    let c_br = model.bias(&slow).base.total();
    let x_bar = k_cl.try_inverse().expect("K^cl invertible") * (-(h22a * c_br) + ha * u_bar);
    let sf = SlowFast::from_parts(k_cl, ha, x_bar, &slow_mass);
    let u_f = stabilizer.command(&sf, &(s.xb - x_bar), &s.xbd);
    let h = inverse(&model.mass_blocks(&s.q, &s.xb));
    let bias = model.bias(s);
    let h11_inv = h.h11.try_inverse().expect("H11 invertible");
    h11_inv * (h.h11 * bias.arm.total() + h.h12 * bias.base.total() + u_bar + u_f)
}

/// [`literal_step_with`] on [`blockwise_inverse`]: the stack baseline for any `N, P`.
pub fn literal_step<M, T, const N: usize, const P: usize>(
    model: &M,
    tracking: &T,
    stabilizer: &Stabilizer<N, P>,
    s: &State<N, P>,
    r: &Reference<N>,
) -> SVector<f64, N>
where
    M: BaseManipulator<N, P>,
    T: TrackingController<N>,
{
    literal_step_with(blockwise_inverse, model, tracking, stabilizer, s, r)
}

/// [`literal_step_with`] on [`full_inverse_3x3`]: the stack baseline for the Table 1 plant.
pub fn literal_step_3x3<M, T>(
    model: &M,
    tracking: &T,
    stabilizer: &Stabilizer<2, 1>,
    s: &State<2, 1>,
    r: &Reference<2>,
) -> SVector<f64, 2>
where
    M: BaseManipulator<2, 1>,
    T: TrackingController<2>,
{
    literal_step_with(full_inverse_3x3, model, tracking, stabilizer, s, r)
}

fn full<const N: usize, const P: usize>(m: &basedamp::model::MassBlocks<N, P>) -> DMatrix<f64> {
    let mut f = DMatrix::zeros(N + P, N + P);
    f.view_mut((0, 0), (N, N)).copy_from(&m.m_r);
    f.view_mut((0, N), (N, P)).copy_from(&m.m_rb);
    f.view_mut((N, 0), (P, N)).copy_from(&m.m_rb.transpose());
    f.view_mut((N, N), (P, P)).copy_from(&m.m_bb);
    f
}

/// `(H11, H12, H21, H22)` by inverting the whole mass matrix (eq. 5).
fn inverse_blocks<const N: usize, const P: usize>(
    m: &basedamp::model::MassBlocks<N, P>,
) -> [DMatrix<f64>; 4] {
    let h = full(m).try_inverse().unwrap();
    [
        h.view((0, 0), (N, N)).clone_owned(),
        h.view((0, N), (N, P)).clone_owned(),
        h.view((N, 0), (P, N)).clone_owned(),
        h.view((N, N), (P, P)).clone_owned(),
    ]
}

fn dvec<const D: usize>(v: &SVector<f64, D>) -> DMatrix<f64> {
    DMatrix::from_column_slice(D, 1, v.as_slice())
}

/// The same controller as [`literal_step_with`] on heap-allocated matrices (`DMatrix`),
/// kept as a second baseline: invert the full `(N+P)×(N+P)` mass matrix (at the state, and at the slow state
/// for the slow manifold), take its blocks, form the Schur complements by inverting `H11`,
/// and apply eq. (9) with `H11⁻¹`.
pub fn literal_step_heap<M, T, const N: usize, const P: usize>(
    model: &M,
    tracking: &T,
    stabilizer: &Stabilizer<N, P>,
    s: &State<N, P>,
    r: &Reference<N>,
) -> SVector<f64, N>
where
    M: BaseManipulator<N, P>,
    T: TrackingController<N>,
{
    let u_bar = tracking.slow_control(&(r.q - s.q), &(r.qd - s.qd), r);
    // Slow manifold and fast subsystem at ε = 0 (eqs. 12, 15, 22).
    let slow = State {
        xb: SVector::zeros(),
        xbd: SVector::zeros(),
        ..*s
    };
    let [h11, h12, h21, h22] = inverse_blocks(&model.mass_blocks(&slow.q, &slow.xb));
    let h11_inv = h11.clone().try_inverse().unwrap();
    let h22a = &h22 - &h21 * &h11_inv * &h12;
    let ha = &h21 * &h11_inv;
    let k_b = DMatrix::from_column_slice(P, P, model.base_stiffness().as_slice());
    let k_cl = &h22a * &k_b;
    let c_br = dvec(&model.bias(&slow).base.total());
    let x_bar = k_cl.clone().try_inverse().unwrap() * (-&h22a * c_br + &ha * dvec(&u_bar));
    // The same controller as the fast step: its authority scale from the slow mass blocks.
    let sf = SlowFast::from_parts(
        SMatrix::from_column_slice(k_cl.as_slice()),
        SMatrix::from_column_slice(ha.as_slice()),
        SVector::from_column_slice(x_bar.as_slice()),
        &model.mass_blocks(&slow.q, &slow.xb),
    );
    let u_f = stabilizer.command(&sf, &(s.xb - sf.slow_manifold), &s.xbd);
    // Eq. (9) at the state.
    let [h11, h12, _, _] = inverse_blocks(&model.mass_blocks(&s.q, &s.xb));
    let bias = model.bias(s);
    let c_arm = dvec(&bias.arm.total());
    let c_base = dvec(&bias.base.total());
    let u = dvec(&(u_bar + u_f));
    let tau = h11.clone().try_inverse().unwrap() * (&h11 * c_arm + &h12 * c_base + u);
    SVector::from_column_slice(tau.as_slice())
}

/// Table 1's plant about the posture (0.4, 0.6), as a study's plant.
#[cfg(feature = "study")]
pub fn table1_plant() -> basedamp::study::PlanarPlant<2, 1> {
    let p = basedamp::model::SeedPaper::default()
        .build()
        .expect("Table 1 is valid");
    basedamp::study::PlanarPlant {
        links: *p.links(),
        base: *p.base(),
        gravity: p.gravity(),
        posture: Vector2::new(0.4, 0.6),
    }
}

/// The step experiment on Table 1's test bed (10 ms lag, a sample's delay, a 0.1 mm base
/// sensor and its filtered difference) under a JONSWAP sea (Hs 0.05 m, Tp 1 s, 200 N per
/// metre, 64 components), `duration` long, metrics from 0.1 s (or half the run), with the undamped, the
/// stabilized (ζ 0.3, relative rate) and the LQR controllers: the study of the tests and
/// the study benchmark.
#[cfg(feature = "study")]
pub fn table1_step_study(
    duration: f64,
) -> basedamp::study::StepStudy<basedamp::study::PlanarPlant<2, 1>, 2, 1> {
    use basedamp::study::{BaseRateSource, ControllerFamily, ControllerSpec, SeaState, StepStudy};
    let mut s = StepStudy::new(table1_plant()).expect("Table 1 is valid");
    s.testbed.timing.duration = duration;
    s.testbed.actuators.lag = SVector::repeat(0.01);
    s.testbed.actuators.delay = 1;
    s.testbed.sensors.base_noise = 1e-4;
    s.testbed.sensors.base_rate = None;
    s.base_rate = BaseRateSource::FilteredDifference(60.0);
    s.settle = (0.5 * duration).min(0.1);
    s.sea = Some(SeaState {
        hs: 0.05,
        tp: 1.0,
        gamma: 3.3,
        force_per_metre: SVector::<f64, 1>::new(200.0),
        components: 64,
        directions: vec![],
    });
    s.controllers.push(ControllerSpec {
        name: "lqr".into(),
        family: ControllerFamily::Lqr {
            base: 1e4,
            base_rate: 1e2,
        },
    });
    s
}
