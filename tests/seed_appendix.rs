//! The printed Appendix A against the plant. The corrected closed form is the library's
//! `model::AppendixA`, held term by term to the general chain and to the dynamics
//! identities in `tests/dynamics.rs`; here, the misprints themselves.

use basedamp::model::{BaseManipulator, SeedPaper, State};
use nalgebra::{Vector1, Vector2};

#[test]
fn printed_coupling_term_is_a_misprint() {
    // The printed C_b/r = −(m₁+m₂) a₁ ẋ_b θ̇₁ sin θ₁ is non-zero here, yet the energy
    // balance of the undamped plant only closes with C_b/r = 0 (tests/energy.rs).
    let p = SeedPaper::default();
    let printed = -(p.m1 + p.m2) * p.a1 * 0.7 * 2.0 * (0.4f64).sin();
    assert!(printed.abs() > 1e-2);
    let plant = p.build().unwrap();
    let s = State {
        q: Vector2::new(0.4, 0.2),
        xb: Vector1::new(0.01),
        qd: Vector2::new(2.0, -1.0),
        xbd: Vector1::new(0.7),
    };
    assert!(plant.bias(&s).arm.coupling.amax() < 1e-12);
}
