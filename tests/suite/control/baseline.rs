//! The controller benchmark's literal baselines (`benches/support`) compute the same
//! controller as the fast step: at random states with the base moving (so that the fast
//! control `u_f` is far from zero), the stack and heap literal steps of eqs. (5)–(9) give
//! `CompositeController::step`'s torque to rounding.

use crate::support;

use basedamp::control::{CompositeController, FastGain, Pd, Stabilizer, TrackingController};
use basedamp::model::{BaseManipulator, SeedPaper, State};
use basedamp::reference::Reference;
use nalgebra::SVector;

/// A small deterministic generator (xorshift64*), uniform on `[lo, hi)`.
struct Rng(u64);

impl Rng {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let u = (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64;
        lo + (hi - lo) * u
    }

    fn vector<const D: usize>(&mut self, lo: f64, hi: f64) -> SVector<f64, D> {
        SVector::from_fn(|_, _| self.uniform(lo, hi))
    }
}

/// Random state with a moving base: `|x_b|` up to 5 cm, `|ẋ_b|` up to 1 m/s (or rad, rad/s
/// on a rotating base coordinate).
fn random_state<const N: usize, const P: usize>(rng: &mut Rng) -> State<N, P> {
    State {
        q: rng.vector(-3.0, 3.0),
        xb: rng.vector(-0.05, 0.05),
        qd: rng.vector(-3.0, 3.0),
        xbd: rng.vector(-1.0, 1.0),
    }
}

fn random_reference<const N: usize>(rng: &mut Rng) -> Reference<N> {
    Reference {
        q: rng.vector(-2.0, 2.0),
        qd: rng.vector(-1.0, 1.0),
        qdd: rng.vector(-1.0, 1.0),
    }
}

/// Relative difference `‖a − b‖ / ‖b‖`.
fn rel<const D: usize>(a: &SVector<f64, D>, b: &SVector<f64, D>) -> f64 {
    (a - b).norm() / b.norm()
}

/// A literal step at a state and reference.
type Literal<'a, const N: usize, const P: usize> =
    &'a dyn Fn(&State<N, P>, &Reference<N>) -> SVector<f64, N>;

/// Each literal step against the fast step at `cases` random moving-base states; returns
/// the worst relative torque difference of each literal and the smallest `‖u_f‖/‖ū‖` seen
/// (to show that the fast part was exercised).
fn compare<M, T, const N: usize, const P: usize>(
    model: &M,
    tracking: &T,
    stabilizer: Stabilizer<N, P>,
    literals: &[Literal<N, P>],
    seed: u64,
) -> (Vec<f64>, f64)
where
    M: BaseManipulator<N, P>,
    T: TrackingController<N>,
{
    let ctrl = CompositeController::new(model, tracking, stabilizer);
    let mut rng = Rng(seed);
    let mut worst = vec![0.0f64; literals.len()];
    let mut fast_share = f64::INFINITY;
    for _ in 0..300 {
        let s = random_state::<N, P>(&mut rng);
        let r = random_reference::<N>(&mut rng);
        let out = ctrl.step(&s, &r).unwrap();
        fast_share = fast_share.min(out.u_f.norm() / out.u_bar.norm());
        for (w, literal) in worst.iter_mut().zip(literals) {
            *w = w.max(rel(&literal(&s, &r), &out.tau));
        }
    }
    (worst, fast_share)
}

#[test]
fn literal_steps_equal_the_fast_step_on_table1_with_a_moving_base() {
    let plant = SeedPaper::default().build().unwrap();
    let closed = SeedPaper::default().closed_form().unwrap();
    let pd = Pd::from_poles(5.0, 1.0);
    let fuzzy = support::fuzzy_pair();
    for (name, st) in [
        (
            "damping",
            Stabilizer::paper(FastGain::Damping { zeta: 0.7 }).unwrap(),
        ),
        (
            "pole placement",
            Stabilizer::paper(FastGain::PolePlacement {
                omega: 40.0,
                zeta: 0.7,
            })
            .unwrap(),
        ),
    ] {
        let (w, share) = compare(
            &plant,
            &pd,
            st,
            &[
                &|s, r| support::literal_step_3x3(&plant, &pd, &st, s, r),
                &|s, r| support::literal_step(&plant, &pd, &st, s, r),
                &|s, r| support::literal_step_heap(&plant, &pd, &st, s, r),
            ],
            17,
        );
        println!("PD, {name}: worst relative τ difference {w:?}, min ‖u_f‖/‖ū‖ {share:.2e}");
        assert!(w.iter().all(|&d| d < 1e-12), "{name}: {w:?}");
        assert!(
            share > 1e-3,
            "{name}: the fast part was not exercised ({share})"
        );
        let (w, _) = compare(
            &closed,
            &fuzzy,
            st,
            &[
                &|s, r| support::literal_step_3x3(&closed, &fuzzy, &st, s, r),
                &|s, r| support::literal_step(&closed, &fuzzy, &st, s, r),
            ],
            29,
        );
        println!("fuzzy on Appendix A, {name}: worst relative τ difference {w:?}");
        assert!(w.iter().all(|&d| d < 1e-12), "{name}: {w:?}");
    }
}

#[test]
fn blockwise_literal_step_equals_the_fast_step_on_chains() {
    fn check<const N: usize, const P: usize>() {
        let model = support::chain::<N, P>();
        let pd = Pd::from_poles(5.0, 1.0);
        let st = Stabilizer::paper(FastGain::Damping { zeta: 0.7 }).unwrap();
        let (w, share) = compare(
            &model,
            &pd,
            st,
            &[
                &|s, r| support::literal_step(&model, &pd, &st, s, r),
                &|s, r| support::literal_step_heap(&model, &pd, &st, s, r),
            ],
            5 + N as u64,
        );
        println!("N = {N}, P = {P}: worst relative τ difference {w:?}, min ‖u_f‖/‖ū‖ {share:.2e}");
        assert!(w.iter().all(|&d| d < 1e-12), "N = {N}, P = {P}: {w:?}");
        assert!(
            share > 1e-4,
            "N = {N}, P = {P}: fast part not exercised ({share})"
        );
    }
    check::<1, 1>();
    check::<4, 1>();
    check::<6, 2>();
    check::<6, 3>();
}
