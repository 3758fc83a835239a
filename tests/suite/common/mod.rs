//! Shared test models: planar arms on bases that mix translational and rotational DOF.
#![allow(dead_code)]

pub mod counting;

use basedamp::model::{BaseJoint, BaseManipulator, Link, PlanarArmOnBase, PlanarBase, State};
use nalgebra::{DMatrix, SMatrix, SVector, Vector2};
use proptest::prelude::*;

/// A model with varied links (distributed mass, friction) and a base whose DOF alternate
/// between translations along tilted directions and rotations about offset pivots.
pub fn mixed_model<const N: usize, const P: usize>() -> PlanarArmOnBase<N, P> {
    let links: [Link; N] = std::array::from_fn(|i| {
        let l = 0.3 + 0.07 * i as f64;
        let m = 1.0 + 0.3 * ((i * 7) % 5) as f64;
        Link {
            length: l,
            mass: m,
            com: l * (0.35 + 0.1 * (i % 3) as f64),
            inertia: m * l * l / (10.0 + i as f64),
            viscous: 0.0,
            coulomb: 0.0,
            sharpness: 50.0,
        }
    });
    let joints: [BaseJoint; P] = std::array::from_fn(|j| {
        if j % 2 == 0 {
            let a = 0.3 + 1.1 * j as f64;
            BaseJoint::Translation {
                direction: Vector2::new(a.cos(), a.sin()) * 2.0,
            }
        } else {
            BaseJoint::Rotation {
                pivot: Vector2::new(0.1 * j as f64, -0.2),
            }
        }
    });
    let inertia = spd::<P>(3.0, 0.2);
    let stiffness = spd::<P>(900.0, 40.0);
    let damping = spd::<P>(2.0, 0.1);
    let base = PlanarBase {
        joints,
        inertia,
        damping,
        stiffness,
        own_weight: SVector::from_fn(|j, _| 5.0 + j as f64),
        mount: Vector2::new(0.05, 0.1),
    };
    PlanarArmOnBase::new(links, base, Vector2::new(0.3, -9.81)).expect("valid test model")
}

/// A symmetric positive definite matrix: `d` on the diagonal, decaying off-diagonal `o`.
pub fn spd<const P: usize>(d: f64, o: f64) -> SMatrix<f64, P, P> {
    SMatrix::from_fn(|i, j| {
        if i == j {
            d * (1.0 + 0.1 * i as f64)
        } else {
            o / (1.0 + (i as f64 - j as f64).abs())
        }
    })
}

/// A state from a flat slice of at least 2(N+P) numbers.
pub fn state_from<const N: usize, const P: usize>(v: &[f64]) -> State<N, P> {
    State {
        q: SVector::from_fn(|i, _| v[i]),
        xb: SVector::from_fn(|i, _| 0.1 * v[N + i]),
        qd: SVector::from_fn(|i, _| v[N + P + i]),
        xbd: SVector::from_fn(|i, _| v[2 * N + P + i]),
    }
}

/// The full (N+P)×(N+P) mass matrix, assembled from the blocks.
pub fn full_mass<M: BaseManipulator<N, P>, const N: usize, const P: usize>(
    m: &M,
    s: &State<N, P>,
) -> DMatrix<f64> {
    let b = m.mass_blocks(&s.q, &s.xb);
    let mut full = DMatrix::zeros(N + P, N + P);
    full.view_mut((0, 0), (N, N)).copy_from(&b.m_r);
    full.view_mut((0, N), (N, P)).copy_from(&b.m_rb);
    full.view_mut((N, 0), (P, N)).copy_from(&b.m_rb.transpose());
    full.view_mut((N, N), (P, P)).copy_from(&b.m_bb);
    full
}

/// Generalized coordinates and rates as flat vectors `X = [q; x_b]`, `Ẋ`.
pub fn flat<const N: usize, const P: usize>(s: &State<N, P>) -> (Vec<f64>, Vec<f64>) {
    let x = s.q.iter().chain(s.xb.iter()).copied().collect();
    let v = s.qd.iter().chain(s.xbd.iter()).copied().collect();
    (x, v)
}

/// The state with coordinates `X` and rates `Ẋ` given flat.
pub fn unflat<const N: usize, const P: usize>(x: &[f64], v: &[f64]) -> State<N, P> {
    State {
        q: SVector::from_fn(|i, _| x[i]),
        xb: SVector::from_fn(|i, _| x[N + i]),
        qd: SVector::from_fn(|i, _| v[i]),
        xbd: SVector::from_fn(|i, _| v[N + i]),
    }
}

/// Velocity-product generalized forces (all rows), flat.
pub fn velocity_terms<M: BaseManipulator<N, P>, const N: usize, const P: usize>(
    m: &M,
    s: &State<N, P>,
) -> Vec<f64> {
    let b = m.bias(s);
    (b.arm.coriolis + b.arm.coupling)
        .iter()
        .chain(b.base.coupling.iter())
        .copied()
        .collect()
}

/// Flat random states in [−2, 2] (see [`state_from`]).
pub fn states(n: usize) -> impl Strategy<Value = Vec<f64>> {
    prop::collection::vec(-2.0..2.0f64, n)
}

/// Least-squares slope of `ln y` against `ln x`: a fitted convergence order.
pub fn log_log_slope(xs: &[f64], ys: &[f64]) -> f64 {
    let lx: Vec<f64> = xs.iter().map(|v| v.ln()).collect();
    let ly: Vec<f64> = ys.iter().map(|v| v.ln()).collect();
    let n = lx.len() as f64;
    let (mx, my) = (lx.iter().sum::<f64>() / n, ly.iter().sum::<f64>() / n);
    let num: f64 = lx.iter().zip(&ly).map(|(x, y)| (x - mx) * (y - my)).sum();
    let den: f64 = lx.iter().map(|x| (x - mx) * (x - mx)).sum();
    num / den
}

/// A fuzz campaign's case count: `base` times `BASEDAMP_FUZZ_SCALE` (1 when unset), so that
/// CI can run a longer campaign in a bounded time than the test suite does. The inputs are
/// random on every run (proptest's default seed), so each campaign explores new ones.
pub fn fuzz_cases(base: u32) -> u32 {
    let scale = std::env::var("BASEDAMP_FUZZ_SCALE").map_or(1, |s| {
        s.parse::<u32>()
            .ok()
            .filter(|&k| (1..=1000).contains(&k))
            .unwrap_or_else(|| panic!("BASEDAMP_FUZZ_SCALE={s}: expected 1 to 1000"))
    });
    base * scale
}

/// The eigenvalues of `m`, or `None` where its QR iteration does not converge within 10⁴
/// sweeps: nalgebra's `complex_eigenvalues` iterates without bound, and a rare random draw
/// never converges, so a property test on random matrices must bound it (and reject that
/// draw) rather than hang.
pub fn bounded_eigenvalues(m: DMatrix<f64>) -> Option<Vec<nalgebra::Complex<f64>>> {
    nalgebra::linalg::Schur::try_new(m, f64::EPSILON, 10_000)
        .map(|s| s.complex_eigenvalues().iter().copied().collect())
}

/// Issue 23's plant: a 3-link arm (6 kg) on a 200 kg platform heaving at 1.5 Hz and rolling
/// at 1 Hz (2% damping each), the shoulder 0.1 m above the roll pivot.
pub fn platform() -> PlanarArmOnBase<3, 2> {
    basedamp::presets::DeckArm {
        mass: 200.0,
        roll_inertia: 20.0,
        heave_frequency: 1.5,
        roll_frequency: 1.0,
        damping_ratio: 0.02,
    }
    .build()
    .unwrap()
}
