//! Simulation and active damping control of robot manipulators mounted on oscillating bases:
//! arms on ships and offshore platforms, on mobile robots with compliant suspensions, on
//! gantries and flexible structures.
//!
//! basedamp implements, generic over `N` links and `P` base DOF, the pipeline of Tsai et
//! al., *An active damping control of robot manipulators with oscillatory bases by singular
//! perturbation approach*: the Lagrangian dynamics of an arm on a spring–damper base,
//! Schur-complement inverse dynamics and feedback linearization, the two-time-scale
//! (slow/fast) decomposition, the boundary-layer stabilizer and the composite controller,
//! first-order TSK fuzzy tracking controllers trained by ANFIS (with MATLAB `.fis`
//! interchange), an RK4 integrator, and the paper's experiments. Around it stands a virtual
//! test bed — the sampled closed loop for any arm on any base, with base excitation (sea
//! states), actuators, sensors, base-state estimators and a truth plant apart from the
//! controller's model — the controllers an engineer would pick instead (input shaping,
//! full-state LQR, world-frame tip tracking, reaction-null-space control of a redundant arm),
//! and spatial arms on 6-DOF bases with O(N) dynamics and URDF import.
//!
//! # The main workflow
//!
//! A model of the plant, its two-time-scale decomposition, a stabilizer designed on the fast
//! subsystem, the composite controller, and the closed loop on a truth plant with its
//! imperfections:
//!
//! ```
//! use basedamp::control::{CompositeController, Pd, Stabilizer};
//! use basedamp::experiments::metrics::base_rms;
//! use basedamp::model::{SeedPaper, State};
//! use basedamp::perturbation::SlowFast;
//! use basedamp::reference::Reference;
//! use basedamp::sim::{Actuators, CarriedTrigRk4, Excitation, LoopOptions, Testbed, simulate};
//! use nalgebra::{Vector1, Vector2};
//!
//! // 1. The model: the paper's two-link arm on a vertical spring base (Table 1), in the
//! //    closed form of Appendix A; x_b = 0 at the static equilibrium.
//! let model = SeedPaper::default().closed_form()?;
//! let q = Vector2::new(0.4, 0.6);
//!
//! // 2. The decomposition at the target posture (eqs. 21-26): the slow manifold and the
//! //    fast subsystem the stabilizer acts on, and whether the arm can reach the base there.
//! let sf = SlowFast::new(&model, &q, &Vector2::zeros(), &Vector2::zeros())?;
//! assert!(sf.controllability().controllable);
//!
//! // 3. The boundary-layer stabilizer (eq. 28): damping ratio 0.3 on the base mode. The
//! //    resonant force below moves the base by millimetres, which takes more joint motion
//! //    than the default budget of 0.05 rad allows (past it the damping degrades gracefully,
//! //    `Stabilizer::with_motion_budget`): allow 0.2 rad.
//! let stabilizer = Stabilizer::damping(0.3)?.with_motion_budget(0.2)?;
//! assert!((stabilizer.achieved_damping_ratios(&sf)[0] - 0.3).abs() < 1e-6);
//!
//! // 4. The composite controller (eq. 19 through eq. 9): a PD slow part and the
//! //    stabilizer, on the controller's own model.
//! let controller =
//!     |stabilizer| CompositeController::new(&model, Pd::from_poles(8.0, 1.0), stabilizer);
//!
//! // 5. The loop: 1 kHz control, the truth plant (here the same model) stepped at 10 kHz,
//! //    a 2 N base force at the base's resonance (2.4 Hz) and actuators with a 5 ms lag;
//! //    with and without the stabilizer.
//! let testbed = Testbed {
//!     timing: LoopOptions { duration: 4.0, ..LoopOptions::default() },
//!     excitation: Excitation::sinusoid(Vector1::new(2.0), 2.4, 0.0)?,
//!     actuators: Actuators { lag: Vector2::repeat(0.005), ..Actuators::default() },
//!     ..Testbed::default()
//! };
//! let start = State::at_rest(q, Vector1::zeros());
//! let mut run = |stabilizer| {
//!     simulate(&model, &mut CarriedTrigRk4::new(), &mut controller(stabilizer),
//!              &Reference::hold(q), start, &testbed)
//! };
//! let (with, without) = (run(stabilizer)?, run(Stabilizer::off())?);
//! assert_eq!(with.len(), 4001);
//! let (a, b) = (base_rms(&without, 0, (2.0, 4.0)), base_rms(&with, 0, (2.0, 4.0)));
//! assert!(b < 0.3 * a, "base rms {a:.2e} -> {b:.2e} m");
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! The plant alone, as an ODE, under a held torque:
//!
//! ```
//! use basedamp::integrate::{integrate, Flow};
//! use basedamp::model::{BaseManipulator, SeedPaper, State};
//! use basedamp::sim::DrivenPlant;
//! use nalgebra::{Vector1, Vector2};
//!
//! let plant = SeedPaper::default().build()?;
//! let start = State::at_rest(Vector2::new(0.0, 0.5), Vector1::new(0.0));
//! let tau = plant.bias(&start).arm.gravity; // gravity compensation at the start
//! let sys = DrivenPlant::unexcited(&plant, tau);
//! let mut peak: f64 = 0.0;
//! let end = integrate(&sys, 0.0, start, 1.0, 1e-4, |_t, s: &State<2, 1>| {
//!     peak = peak.max(s.xb[0].abs());
//!     Flow::Continue
//! })?;
//! assert!(end.t == 1.0 && peak.is_finite());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # Architecture
//!
//! The modules form a one-way pipeline: each uses only the modules of lower layers (the
//! test `tests/suite/layering.rs` reads `src/` against this table and fails on any use of
//! a module of the same or a higher layer). Each layer reports its own error type, and the errors above
//! chain to the ones below through [`std::error::Error::source`].
//!
//! | layer | module | what it holds |
//! |---|---|---|
//! | 0 | [`error`] | the argument error every layer's options and constructors share |
//! | 1 | [`linalg`] | LDLᵀ, Riccati (CARE, DARE), Lyapunov, matrix exponential, definiteness |
//! | 2 | [`integrate`] | a plain ODE layer: RK4, the driver, observers (no plant inside) |
//! | 3 | [`model`] | eq. (4): `BaseManipulator`; the planar chain, Appendix A, the spatial chain, URDF |
//! | 4 | [`presets`] | plants ready to simulate: the redundant Table 1 arm, the Table 1 plant with a rocking base, a 3-link arm on a heaving and rolling deck |
//! | 5 | [`inverse`] | eqs. (5)–(12): inverse blocks, feedback linearization |
//! | 6 | [`perturbation`] | eqs. (15)–(26): time scales, slow manifold, fast subsystem |
//! | 7 | [`analysis`] | linearization `(A, B)`, base modes, the damping the arm can add (achievability) |
//! | 8 | [`reference`](mod@reference) | desired trajectories: references, the paper's step pulse and sweep, input shaping |
//! | 9 | [`control`] | eqs. (19)–(28): tracking laws, stabilizer, composite, add-on, estimators, peers |
//! | 10 | [`fuzzy`] | TSK systems, ANFIS, `.fis` interchange, the fuzzy tracking controller |
//! | 11 | [`sim`] | the test bed: the plant as an ODE, steppers, excitation (sea states streamed), deck motion (RAOs, MRU), actuators, sensors, the loop |
//! | 12 | [`experiments`] | the paper's experiments, the redundant arm's hold, metrics, CSV and SVG output |
//! | 13 | `study` | studies (feature `study`): scenario spaces, parallel and sharded runs, per-run CSV, summaries, box plots and heat maps |
//! | 14 | `tune` | robust tuning (feature `tune`): each family's gains by Nelder–Mead over a study's scenarios, within budgets; Pareto frontiers |
//! | 15 | `config` | a plant and a study over it in a TOML file (feature `config`), or the vessel case: every key checked with its line, the tuning's settings |
//!
//! A model says what its dynamics are; a stepper says how they are integrated; a controller
//! carries its own model and sees measurements; the loop owns the truth plant.
//!
//! # From the paper to the crate
//!
//! | paper | crate |
//! |---|---|
//! | eq. (1) base `M_b ẍ_b + C_b ẋ_b + K_b x_b = f_d` | the springs and dampers [`model::SpringBase`] (one type for every chain), [`model::PlanarBase`], excitation [`sim::Excitation`] in [`sim::DrivenPlant`] |
//! | eq. (1) with a moving support `f_b = −K_b (x_b − x_s) − C_b (ẋ_b − ẋ_s)`, the rigid limit, the mount load | [`model::SupportMotion`], [`model::Mounting`], [`model::rigid_forward_dynamics`], [`model::MountLoad`], [`sim::SupportStepper`], [`sim::MountLog`] |
//! | eqs. (2)–(3) arm with friction `F_v q̇ + F_d(q̇)` | [`model::Link`], [`model::ArmBias`] |
//! | eq. (4) coupled dynamics, blocks `M_r, M_rb, M_b + M_b/r` | [`model::BaseManipulator::mass_blocks`], [`model::BaseManipulator::bias`], [`model::BaseManipulator::forward_dynamics`] |
//! | Appendix A, two-link arm on a vertical base, Table 1 | [`model::SeedPaper`] (misprints documented there), the corrected closed form [`model::AppendixA`] |
//! | eqs. (5)–(8) inverse mass blocks `H_ij` | [`inverse::InverseBlocks`] (block identities, no full inverse) |
//! | eq. (9) linearizing torque, eq. (10) `q̈ = u` | [`inverse::FeedbackLinearization::torque`] |
//! | eqs. (11)–(12) reduced base dynamics, `H22^a = M_bb⁻¹`, `H^a = −M_bb⁻¹M_rbᵀ` | [`inverse::FeedbackLinearization::base_acceleration`], [`inverse::h22a`], [`inverse::ha`] |
//! | eqs. (15)–(16) `K^cl = κ K̃^cl`, `ε = κ^(−1/2)`, `ξ = x_b/ε²` | [`perturbation::TimeScale`] |
//! | eqs. (21)–(22) slow manifold | [`perturbation::SlowFast`] (`slow_manifold`) |
//! | eqs. (23)–(26) fast subsystem, controllability of `(K̄^cl, H̄^a)` | [`perturbation::SlowFast::fast_system`], [`perturbation::SlowFast::controllability`] |
//! | eq. (20) slow tracking control `ū` (and its rate, for the slow manifold's) | [`control::TrackingController`], [`control::Pd`] |
//! | eq. (28) boundary-layer stabilizer `u_f = −Kζ` | [`control::Stabilizer`], [`control::FastGain`] (damping, pole placement, LQR via [`linalg::lqr`]) |
//! | eq. (19) composite control `u = ū + u_f` | [`control::CompositeController`] |
//! | eq. (27) bell membership function (and gaussian, triangle, trapezoid) | [`fuzzy::MembershipFn`] |
//! | section 4.1 first-order TSK system, 5 labels LN..LP, 25 rules | [`fuzzy::Tsk`] |
//! | section 4.1 ANFIS hybrid learning | [`fuzzy::anfis::train`] |
//! | section 4.1 decomposed parallel FLC₁…FLC_N | [`fuzzy::FuzzyTracking`] |
//! | MATLAB `.fis` interchange | [`fuzzy::fis`], [`fuzzy::Tsk::from_fis`], [`fuzzy::Tsk::to_fis`] |
//! | sections 5–6, Table 1, Figs. 8–12: the experiments | [`experiments::PaperExperiment`], [`reference::StepPulse`], [`reference::JointSweep`], [`sim::run`], [`sim::simulate`], [`experiments::metrics`] |
//! | the "add-on" use: the stabilizer on an existing tracking controller | [`control::AddOnController`] |
//! | base-state estimation | [`control::SteadyStateKalman`], [`control::FilteredDifference`], [`control::Estimated`] |
//! | an arm on a vessel: world-frame motion compensation, deck-motion prediction, the MRU | [`model::TipFrameKinematics`], [`control::MotionCompensation`], [`control::DeckPredictor`], [`sim::Mru`], [`sim::simulate_on_deck`], [`experiments::vessel`] |
//! | peers: input shaping, full-state LQR, world-frame tip tracking | [`reference::Shaper`], [`reference::ShapedTrajectory`], [`control::FullStateLqr`], [`control::WorldTipTracking`] |
//!
//! # Conventions
//!
//! - Generalized coordinates `X = [q; x_b]`, joint angles first, as in eq. (4).
//! - `x_b = 0` lies either at the unstretched spring or at the static equilibrium under the
//!   total weight ([`model::BaseOrigin`]); the paper's plant uses the equilibrium.
//! - Units are SI; angles in radians, counter-clockwise positive.
#![forbid(unsafe_code)]

pub mod analysis;
#[cfg(feature = "config")]
pub mod config;
pub mod control;
pub mod error;
pub mod experiments;
pub mod fuzzy;
pub mod integrate;
pub mod inverse;
pub mod linalg;
pub mod model;
pub mod perturbation;
pub mod presets;
pub mod reference;
pub mod sim;
#[cfg(feature = "study")]
pub mod study;
#[cfg(feature = "tune")]
pub mod tune;

// The README's quick start is a doc-test too.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;
