//! The peers of issue 15, second part: the discrete full-state LQR, the 3-link variant of
//! the Table 1 arm, and reaction-null-space control on it.

#![allow(unsafe_code)] // the counting allocator needs it; the library itself forbids unsafe code

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

/// Counts this thread's allocations (tests run on parallel threads).
struct Counting;

// SAFETY: forwards to the system allocator; only counts.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations_in(f: impl FnOnce()) -> usize {
    let before = ALLOCATIONS.with(|c| c.get());
    f();
    ALLOCATIONS.with(|c| c.get()) - before
}

mod discrete_lqr {
    use basedamp::control::{
        CompositeController, Controller, FullStateGain, FullStateLqr, FullStateWeights, Pd,
        Stabilizer,
    };
    use basedamp::experiments::StepPulse;
    use basedamp::experiments::metrics::{base_peak, normalized_base_rms};
    use basedamp::model::{SeedPaper, State};
    use basedamp::sim::{CarriedTrigRk4, LoopOptions, Sample, Testbed, simulate};
    use nalgebra::{DMatrix, SVector, Vector2};

    fn flat(g: &FullStateGain<2, 1>) -> DMatrix<f64> {
        DMatrix::from_fn(2, 6, |i, j| match j {
            0 | 1 => g.k_q[(i, j)],
            2 | 3 => g.k_qd[(i, j - 2)],
            4 => g.k_eta[(i, 0)],
            _ => g.k_etad[(i, 0)],
        })
    }

    #[test]
    fn its_gain_tends_to_the_continuous_one_and_its_loop_is_schur_stable() {
        let plant = SeedPaper::default().closed_form().unwrap();
        let w = FullStateWeights::new(8.0, 1e7, 1e4).unwrap();
        let q = Vector2::new(0.3, 0.4);
        let kc = flat(&FullStateLqr::new(&plant, w).unwrap().gain_at(&q).unwrap());
        let mut last = f64::INFINITY;
        for t in [1e-2, 1e-3, 1e-4] {
            let c = FullStateLqr::discrete(&plant, w, t).unwrap();
            assert_eq!(c.sample_time(), Some(t));
            let kd = flat(&c.gain_at(&q).unwrap());
            let rel = (&kd - &kc).norm() / kc.norm();
            eprintln!("T = {t:e}: |K_d − K_c|/|K_c| = {rel:.3e}");
            // First order in T: each tenfold shorter sample brings it closer.
            assert!(rel < last * 0.2, "{rel} after {last}");
            last = rel;
            let (phi, gamma) = c.discrete_model(&q, t).unwrap();
            let radius = (phi - gamma * &kd)
                .complex_eigenvalues()
                .iter()
                .map(|l| l.norm())
                .fold(0.0, f64::max);
            assert!(radius < 1.0, "spectral radius {radius}");
        }
        assert!(last < 2e-3, "{last}");
        assert!(FullStateLqr::discrete(&plant, w, 0.0).is_err());
        assert!(FullStateLqr::discrete(&plant, w, f64::NAN).is_err());
    }

    fn run<C: Controller<2, 1>>(mut c: C) -> Vec<Sample<2, 1>> {
        let plant = SeedPaper::default().closed_form().unwrap();
        let testbed = Testbed::ideal(LoopOptions {
            duration: 6.0,
            ..LoopOptions::default()
        });
        let x0 = State::at_rest(Vector2::zeros(), SVector::zeros());
        let step = StepPulse::paper(SVector::<f64, 2>::zeros());
        simulate(&plant, &mut CarriedTrigRk4, &mut c, &step, x0, &testbed).unwrap()
    }

    #[test]
    fn on_the_step_it_damps_like_the_continuous_one() {
        let plant = SeedPaper::default().closed_form().unwrap();
        let off = run(CompositeController::new(
            &plant,
            Pd::from_poles(8.0, 1.0),
            Stabilizer::off(),
        ));
        let peak = base_peak(&off, 0);
        let w = FullStateWeights::new(8.0, 1e8, 1e5).unwrap();
        let cont = normalized_base_rms(&run(FullStateLqr::new(&plant, w).unwrap()), 0, peak);
        let disc = normalized_base_rms(
            &run(FullStateLqr::discrete(&plant, w, 1e-3).unwrap()),
            0,
            peak,
        );
        let none = normalized_base_rms(&off, 0, peak);
        eprintln!("normalized base rms: off {none:.4}, CARE {cont:.4}, DARE {disc:.4}");
        assert!(cont < 0.6 * none);
        assert!((disc - cont).abs() < 0.05 * cont, "{disc} vs {cont}");
    }
}

#[test]
fn controller_steps_allocate_nothing_after_the_first() {
    use basedamp::control::{Controller, FullStateLqr, FullStateWeights, Measurement, Reference};
    use basedamp::model::{SeedPaper, State};
    use nalgebra::{SVector, Vector2};
    let plant = SeedPaper::default().closed_form().unwrap();
    let s = State {
        q: Vector2::new(0.3, 0.4),
        xb: SVector::<f64, 1>::new(0.01),
        qd: Vector2::new(0.5, 0.3),
        xbd: SVector::<f64, 1>::new(0.1),
    };
    let m = Measurement::exact(&s);
    let r = Reference::hold(Vector2::new(0.5, 0.5));
    let w = FullStateWeights::new(8.0, 1e8, 1e5).unwrap();
    let mut dlqr = FullStateLqr::discrete(&plant, w, 1e-3).unwrap();
    dlqr.control(0.0, &m, &r).unwrap();
    let n = allocations_in(|| {
        for k in 1..4 {
            dlqr.control(k as f64 * 1e-3, &m, &r).unwrap();
        }
    });
    assert_eq!(n, 0);
}
