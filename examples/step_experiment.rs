//! The Table 1 plant under a simple PD joint controller through a 1 rad step, printing the
//! base oscillation it sees. (The full experiment replaces this once the controllers land.)

use basedamp::integrate::{DrivenPlant, Rk4};
use basedamp::model::{BaseManipulator, SeedPaper, State};
use nalgebra::{Vector1, Vector2};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let plant = SeedPaper::default().build()?;
    let rk = Rk4::new(1e-4);
    let mut s = State::at_rest(Vector2::zeros(), Vector1::zeros());
    let target = Vector2::new(1.0, 1.0);
    let (kp, kd) = (20.0, 2.0);
    let mut peak: f64 = 0.0;
    println!(
        "{:>6} {:>10} {:>10} {:>12}",
        "t [s]", "q1 [rad]", "q2 [rad]", "x_b [mm]"
    );
    for k in 0..50_000 {
        let t = k as f64 * 1e-4;
        // Gravity-compensated PD at 1 kHz, held between samples.
        let g = plant.bias(&s).arm.gravity;
        let tau = g + (target - s.q) * kp - s.qd * kd;
        let sys = DrivenPlant::unexcited(&plant, tau);
        for _ in 0..10 {
            rk.step(&sys, t, &mut s, 1e-4);
        }
        peak = peak.max(s.xb[0].abs());
        if k % 2_500 == 0 {
            println!(
                "{:6.2} {:10.4} {:10.4} {:12.4}",
                t,
                s.q[0],
                s.q[1],
                s.xb[0] * 1e3
            );
        }
        if k * 10 >= 50_000 {
            break;
        }
    }
    println!("peak base displacement {:.3} mm", peak * 1e3);
    Ok(())
}
