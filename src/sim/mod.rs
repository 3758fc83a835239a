//! The virtual test bed: the plant as an ODE, its steppers, and the sampled closed loop
//! with base excitation, actuators and sensors, the truth plant apart from the
//! controller's model.
//!
//! ```text
//!  trajectory ─► controller (its own model, estimator) ─► actuators (delay, saturation,
//!      ▲              ▲                                      rate limit, lag)
//!      │          sensors (encoders, base sensor,                 │
//!      │           rate, accelerometer)                           ▼
//!      └───────────── truth plant ◄── stepper (RK4) ◄── excitation f_d(t)
//! ```
//!
//! [`run`] runs the common case in one call, [`simulate`] and [`simulate_with`] any other;
//! [`Testbed`] holds the options, each validated before a run.

mod actuator;
mod carried;
mod deck;
mod error;
mod excitation;
mod mru;
pub(crate) mod noise;
pub mod observe;
mod plant;
mod run;
mod sample;
pub mod seakeeping;
mod sensor;
mod state;
mod stepper;
mod support;
mod synthesis;
mod testbed;

pub use actuator::{Actuators, MAX_DELAY};
pub use carried::{CarriedTrigRk4, REANCHOR};
pub use deck::{DeckLoop, DeckSample, simulate_on_deck};
pub use error::SimulationError;
pub use excitation::{Excitation, ExcitationFn, MAX_COMPONENTS, Sine, Spectrum};
pub use mru::{MAX_MRU_LATENCY, Mru, MruReader};
pub use plant::{ClosedLoop, DrivenPlant, no_excitation};
pub use run::{DefaultStepper, run};
pub use sample::{Sample, Seen};
pub use sensor::Sensors;
pub use stepper::{NonFiniteStep, PlantStepper, Rk4Stepper};
pub use support::{MountLog, SupportStepper};
pub use synthesis::{SineComponent, SineSynthesis};
pub use testbed::{LoopOptions, RunEnd, Testbed, simulate, simulate_with};
