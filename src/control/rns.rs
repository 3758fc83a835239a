//! Reaction-null-space control of a redundant arm on a translating base (Nenchev, Yoshida,
//! Vichitkulsawat and Uchiyama, IEEE Trans. Robotics and Automation 15(6), 1999): the tip
//! tracks its path in the world frame, and the joint motion the tip task leaves free acts
//! on the base.
//!
//! Through the linearizing torque of eq. (9) the joints obey `q̈ = u`, and the base row of
//! eq. (4) gives the base's acceleration that `u` causes, `ẍ_b = −M_bb⁻¹(b + M_rbᵀ u)`
//! (`b` the base-row bias; no excitation assumed). The world-frame tip acceleration is
//! `p̈ = J u + J_b ẍ_b + d` (`J = ∂p/∂q`, `J_b = ∂p/∂x_b`, `d` the velocity-product term),
//! so the tip sees the joints through the generalized (coupled) Jacobian
//! `J* = J − J_b M_bb⁻¹ M_rbᵀ`. The command is
//!
//! ```text
//! u = J*⁺ (p̈_d + K_d (ṗ_d − ṗ) + K_p (p_d − p) − d + J_b M_bb⁻¹ b) + u_n,   u_n ∈ null(J*),
//! ```
//!
//! with `J*⁺` the variable-damping DLS inverse. On a planar 3-link arm with a 1-DOF base the
//! null space is one direction `n(q)`; moving along it shifts the arm's centre of mass along
//! the base and pushes on it. The arm's push on the base is `ḣ`, the rate of the arm's
//! momentum along the base `h = M_rbᵀ q̇`, and with `u_n` chosen so that `ḣ` takes a
//! commanded value `w` the base and the arm's mass shift obey exactly
//!
//! ```text
//! M_bb η̈ + C_b η̇ + K_b η = −(w − ḣ_d),    σ̈ = w − ḣ_d,    σ = ∫ (h − h_d) dt,
//! ```
//!
//! (`η = x_b − x̄_b` the base's offset from its forced, quasi-static response to the
//! reference, eq. 22; `h_d`, `ḣ_d` the reference's momentum and push). A law that only adds
//! damping, `w − ḣ_d = −k η̇`, integrates the spring's impulse into `σ`: the arm's momentum
//! runs away until the self-motion reaches the end of its range (where the coupling
//! `M_rbᵀ n` vanishes). This law also brings `σ` and its rate back:
//! `w − ḣ_d = −(k₁ η + k₂ η̇ + k₃ σ + k₄ σ̇)`, the gains placing the four poles of that
//! linear system at a damped base pair `(ω_b, ζ_b)` and a return pair `(ω_r, ζ_r)`
//! ([`NullSpaceDamping::gains`]). The null-space command is the least-norm
//! `u_n = P m (mᵀ P m + ε²)⁻¹ (w − ḣ₀)` (`P = I − J*⁺J*`, `m = M_rb`, `ḣ₀` the push of the
//! task part alone, `ε` a floor on the coupling); any remaining null directions (`N > 3`)
//! hold the reference posture. Without base damping ([`NullSpaceLaw::Posture`]) the whole
//! null space holds the reference posture (the usual redundancy resolution).

use super::world::{DampedLeastSquares, tip_jacobian};
use super::{Command, Controller, DampingReport, Diagnostics, JointAcceleration, Measurement};
use crate::control::ControlError;
use crate::error::{ParameterError, check};
use crate::inverse::FeedbackLinearization;
use crate::model::DynamicsError;
use crate::model::{BaseManipulator, State, TipKinematics};
use crate::perturbation::SlowFast;
use crate::reference::Reference;
use nalgebra::{Matrix2, SMatrix, SVector, Vector2};

/// The base-damping law in the null space (module docs): the poles of the base and of the
/// arm's mass shift `σ`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NullSpaceDamping {
    /// The base pair's damping ratio `ζ_b`.
    pub base_zeta: f64,
    /// The base pair's natural frequency `ω_b` (rad/s); `None` keeps the base's own,
    /// `√(K_b/M_bb)`.
    pub base_omega: Option<f64>,
    /// The return pair's natural frequency `ω_r` (rad/s): how fast `σ` comes back.
    pub return_omega: f64,
    /// The return pair's damping ratio `ζ_r`.
    pub return_zeta: f64,
}

impl Default for NullSpaceDamping {
    fn default() -> Self {
        Self {
            base_zeta: 0.4,
            base_omega: None,
            return_omega: 3.0,
            return_zeta: 1.0,
        }
    }
}

impl NullSpaceDamping {
    /// Check the fields (errors name the field).
    pub(crate) fn validate(&self) -> Result<(), ParameterError> {
        check::positive("NullSpaceDamping::base_zeta", self.base_zeta)?;
        if let Some(w) = self.base_omega {
            check::positive("NullSpaceDamping::base_omega (rad/s)", w)?;
        }
        check::positive("NullSpaceDamping::return_omega (rad/s)", self.return_omega)?;
        check::positive("NullSpaceDamping::return_zeta", self.return_zeta)?;
        Ok(())
    }

    /// The gains `[k₁, k₂, k₃, k₄]` on `(η, η̇, σ, σ̇)` for a base of mass `m_bb`, damping
    /// `c_b` and stiffness `k_b`: the characteristic polynomial
    /// `(s² + c s + κ)(s² + k₄ s + k₃) − s²(k₁ + k₂ s)/M_bb` (`c = C_b/M_bb`,
    /// `κ = K_b/M_bb`) matched to the product of the two desired pairs.
    pub fn gains(&self, m_bb: f64, c_b: f64, k_b: f64) -> [f64; 4] {
        let (c, kappa, mu) = (c_b / m_bb, k_b / m_bb, 1.0 / m_bb);
        let wb = self.base_omega.unwrap_or(kappa.sqrt());
        let (zb, wr, zr) = (self.base_zeta, self.return_omega, self.return_zeta);
        let d3 = 2.0 * zb * wb + 2.0 * zr * wr;
        let d2 = wb * wb + wr * wr + 4.0 * zb * zr * wb * wr;
        let d1 = 2.0 * zb * wb * wr * wr + 2.0 * zr * wr * wb * wb;
        let d0 = wb * wb * wr * wr;
        let k3 = d0 / kappa;
        let k4 = (d1 - c * k3) / kappa;
        let k1 = (k3 + c * k4 + kappa - d2) / mu;
        let k2 = (k4 + c - d3) / mu;
        [k1, k2, k3, k4]
    }
}

/// What the null space does.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum NullSpaceLaw {
    /// Hold the reference posture: `u_n = P(−K_v(q̇ − q̇_d) − K_p(q − q_d))` at the
    /// options' posture bandwidth (critically damped). No base damping.
    Posture,
    /// Damp the base and bring the arm's mass shift back (module docs).
    Damping(NullSpaceDamping),
}

/// The options of [`ReactionNullSpace`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RnsOptions {
    /// Bandwidth of the world-frame tip PD (rad/s), critically damped.
    pub task_omega: f64,
    /// Bandwidth of the null-space posture PD (rad/s), critically damped.
    pub posture_omega: f64,
    /// The DLS inverse of the generalized Jacobian.
    pub dls: DampedLeastSquares,
    /// What the null space does.
    pub null_space: NullSpaceLaw,
    /// The floor `ε` on the null direction's coupling `|M_rbᵀ n|` (kg m for a translating
    /// base on revolute joints): below it the base-damping command fades out, since the
    /// self-motion there can no longer push on the base.
    pub coupling_floor: f64,
}

impl Default for RnsOptions {
    fn default() -> Self {
        Self {
            task_omega: 30.0,
            posture_omega: 5.0,
            dls: DampedLeastSquares::default(),
            null_space: NullSpaceLaw::Damping(NullSpaceDamping::default()),
            coupling_floor: 0.01,
        }
    }
}

impl RnsOptions {
    /// The same options with the null space holding the posture (no base damping).
    pub fn without_base_damping(self) -> Self {
        Self {
            null_space: NullSpaceLaw::Posture,
            ..self
        }
    }

    /// Check every option (errors name the field).
    pub(crate) fn validate(&self) -> Result<(), ParameterError> {
        check::positive("RnsOptions::task_omega (rad/s)", self.task_omega)?;
        check::positive("RnsOptions::posture_omega (rad/s)", self.posture_omega)?;
        self.dls.validate()?;
        if let NullSpaceLaw::Damping(d) = &self.null_space {
            d.validate()?;
        }
        check::positive("RnsOptions::coupling_floor", self.coupling_floor)?;
        Ok(())
    }
}

/// Reaction-null-space control (module docs) of a redundant arm (`N ≥ 3` joints, a 2-D tip
/// task) on a 1-DOF translating base. Its step allocates nothing.
#[derive(Debug, Clone)]
pub struct ReactionNullSpace<M, const N: usize> {
    /// The controller's model of the plant.
    model: M,
    options: RnsOptions,
    /// `[k₁, k₂, k₃, k₄]` (zero without base damping).
    gains: [f64; 4],
    /// `σ = ∫(h − h_d) dt` and the time of the last sample.
    sigma: f64,
    last_t: Option<f64>,
    /// The least share of the base-damping push the coupling floor let through in the run,
    /// `|M_rbᵀ P M_rb| / (|M_rbᵀ P M_rb| + ε²)` (1 before any sample).
    least_coupling: f64,
}

/// The central difference over the state's own motion of the tip velocity at fixed rates:
/// the velocity-product part `d` of the tip acceleration (exact to `O(δ²)`).
fn tip_velocity_product<M, const N: usize>(model: &M, s: &State<N, 1>) -> Vector2<f64>
where
    M: TipKinematics<N, 1>,
{
    const DELTA: f64 = 1e-4;
    let shifted = |h: f64| State {
        q: s.q + s.qd * h,
        xb: s.xb + s.xbd * h,
        ..*s
    };
    (model.tip(&shifted(DELTA)).velocity - model.tip(&shifted(-DELTA)).velocity) / (2.0 * DELTA)
}

impl<M, const N: usize> ReactionNullSpace<M, N>
where
    M: BaseManipulator<N, 1> + TipKinematics<N, 1>,
{
    /// A controller on `model` with `options`. Errors name a bad option, an arm that is not
    /// redundant for a planar tip (`N < 3`), or a base that is not a translation (the law's
    /// base model needs `M_bb` constant).
    pub fn new(model: M, options: RnsOptions) -> Result<Self, ParameterError> {
        options.validate()?;
        if N < 3 {
            return Err(ParameterError {
                name: "ReactionNullSpace joints N",
                value: N as f64,
                expected: "at least 3 (a planar tip task leaves no null space otherwise)",
            });
        }
        if !model.base_translational() {
            return Err(ParameterError {
                name: "ReactionNullSpace base",
                value: f64::NAN,
                expected: "a translating base (BaseManipulator::base_translational)",
            });
        }
        let m_bb = model.mass_blocks(&SVector::zeros(), &SVector::zeros()).m_bb[(0, 0)];
        let gains = match &options.null_space {
            NullSpaceLaw::Posture => [0.0; 4],
            NullSpaceLaw::Damping(d) => d.gains(
                m_bb,
                model.base_damping()[(0, 0)],
                model.base_stiffness()[(0, 0)],
            ),
        };
        check::all_finite("ReactionNullSpace gains", &gains)?;
        Ok(Self {
            model,
            options,
            gains,
            sigma: 0.0,
            last_t: None,
            least_coupling: 1.0,
        })
    }

    /// The least damping ratio of the base-and-return poles when the coupling floor lets
    /// through the share `rho` of the push: the roots of
    /// `(s² + c s + κ)(s² + k₄ s + k₃) − ρ s²(k₁ + k₂ s)/M_bb` (module docs; `ρ = 1` gives
    /// the design's poles).
    pub fn achieved_damping(&self, rho: f64) -> f64 {
        let m = self
            .model
            .mass_blocks(&SVector::zeros(), &SVector::zeros())
            .m_bb[(0, 0)];
        let (c, kappa, mu) = (
            self.model.base_damping()[(0, 0)] / m,
            self.model.base_stiffness()[(0, 0)] / m,
            rho / m,
        );
        let [k1, k2, k3, k4] = self.gains;
        // Monic quartic s⁴ + a₃s³ + a₂s² + a₁s + a₀, its companion matrix's eigenvalues.
        let a3 = c + k4 - mu * k2;
        let a2 = kappa + c * k4 + k3 - mu * k1;
        let a1 = c * k3 + kappa * k4;
        let a0 = kappa * k3;
        let companion = nalgebra::DMatrix::from_row_slice(
            4,
            4,
            &[
                0.0, 0.0, 0.0, -a0, 1.0, 0.0, 0.0, -a1, 0.0, 1.0, 0.0, -a2, 0.0, 0.0, 1.0, -a3,
            ],
        );
        crate::linalg::eigenvalues(&companion)
            .iter()
            .map(|l| {
                if l.norm() > 0.0 {
                    -l.re / l.norm()
                } else {
                    0.0
                }
            })
            .fold(f64::INFINITY, f64::min)
    }

    /// The options.
    pub fn options(&self) -> &RnsOptions {
        &self.options
    }

    /// The model the controller acts on (a study simulates the plant through the same
    /// view).
    pub(crate) fn model(&self) -> &M {
        &self.model
    }

    /// The null-space gains `[k₁, k₂, k₃, k₄]` on `(η, η̇, σ, σ̇)`.
    pub fn gains(&self) -> [f64; 4] {
        self.gains
    }

    /// The generalized Jacobian `J* = J − J_b M_bb⁻¹ M_rbᵀ` at `state` (module docs).
    pub fn generalized_jacobian(&self, state: &State<N, 1>) -> SMatrix<f64, 2, N> {
        let m = self.model.mass_blocks(&state.q, &state.xb);
        self.coupled(state, m.m_rb, m.m_bb[(0, 0)])
    }

    fn coupled(
        &self,
        state: &State<N, 1>,
        m_rb: SMatrix<f64, N, 1>,
        m_bb: f64,
    ) -> SMatrix<f64, 2, N> {
        let j = tip_jacobian(&self.model, &state.q, &state.xb);
        j - self.base_column(state) * (m_rb.transpose() / m_bb)
    }

    /// `J_b`: the tip velocity for a unit base rate.
    fn base_column(&self, state: &State<N, 1>) -> Vector2<f64> {
        let unit = State {
            q: state.q,
            xb: state.xb,
            qd: SVector::zeros(),
            xbd: SVector::repeat(1.0),
        };
        self.model.tip(&unit).velocity
    }
}

/// What the reaction-null-space controller reports: its joint-acceleration command split
/// into the tip task's part and the null-space part, and the base's slow manifold and offset.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RnsOutput<const N: usize> {
    /// The tip task's joint acceleration (rad/s²).
    pub u_task: SVector<f64, N>,
    /// The null-space joint acceleration (rad/s²): the base damping and the posture task.
    pub u_null: SVector<f64, N>,
    /// The slow manifold `x̄_b` (m or rad).
    pub slow_manifold: f64,
    /// The base's offset from it, `η = x_b − x̄_b`.
    pub eta: f64,
}

impl<const N: usize> Diagnostics for RnsOutput<N> {
    const COLUMNS: &'static [(&'static str, usize, &'static str)] =
        &[("u_task", N, "rad/s^2"), ("u_null", N, "rad/s^2")];

    fn values(&self) -> impl Iterator<Item = f64> + '_ {
        self.u_task.iter().chain(self.u_null.iter()).copied()
    }
}

impl<const N: usize> JointAcceleration<N> for RnsOutput<N> {
    /// The task and null-space parts together.
    fn joint_acceleration(&self) -> SVector<f64, N> {
        self.u_task + self.u_null
    }
}

impl<M, const N: usize> Controller<N, 1> for ReactionNullSpace<M, N>
where
    M: BaseManipulator<N, 1> + TipKinematics<N, 1>,
{
    type Diagnostics = RnsOutput<N>;

    fn control(
        &mut self,
        t: f64,
        measurement: &Measurement<N, 1>,
        reference: &Reference<N>,
    ) -> Result<Command<N, RnsOutput<N>>, ControlError> {
        let state = measurement.state()?;
        reference.check()?;
        let model = &self.model;
        let terms = model.terms(&state);
        let m_bb = terms.mass.m_bb[(0, 0)];
        let m_rb = terms.mass.m_rb;
        let b = terms.base.total()[0];
        // The desired tip: where the reference puts it on a base at rest at zero.
        let ref_state = State {
            q: reference.q,
            xb: SVector::zeros(),
            qd: reference.qd,
            xbd: SVector::zeros(),
        };
        let desired = model.tip(&ref_state);
        let j_d = tip_jacobian(model, &reference.q, &SVector::zeros());
        let acc_d = j_d * reference.qdd + tip_velocity_product(model, &ref_state);
        let tip = model.tip(&state);
        let jb = self.base_column(&state);
        let j_star = self.coupled(&state, m_rb, m_bb);
        let (kp, kd) = (
            self.options.task_omega * self.options.task_omega,
            2.0 * self.options.task_omega,
        );
        let a_task =
            acc_d + (desired.velocity - tip.velocity) * kd + (desired.position - tip.position) * kp
                - tip_velocity_product(model, &state)
                + jb * (b / m_bb);
        let u_task = self.options.dls.solve(&j_star, &a_task)?;
        // P = I − J*⁺J*, with the same damped inverse.
        let jjt = j_star * j_star.transpose();
        let inv = (jjt + Matrix2::identity() * self.options.dls.damping_squared(&jjt))
            .try_inverse()
            .ok_or(DynamicsError::Singular {
                what: "damped generalized Jacobian J*J*ᵀ + λ²I",
            })?;
        let proj = SMatrix::<f64, N, N>::identity() - j_star.transpose() * inv * j_star;
        let (wp, wv) = (
            self.options.posture_omega * self.options.posture_omega,
            2.0 * self.options.posture_omega,
        );
        let posture =
            -(state.qd - reference.qd) * wv - (state.q - reference.q) * wp + reference.qdd;
        // The reference's slow manifold (eq. 22) and its rate along the reference.
        let manifold = SlowFast::manifold(model, &reference.q, &reference.qd, &reference.qdd);
        let eta = state.xb - manifold;
        let u_null = match self.options.null_space {
            NullSpaceLaw::Posture => proj * posture,
            NullSpaceLaw::Damping(_) => {
                const DELTA: f64 = 1e-4;
                let ahead = SlowFast::manifold(
                    model,
                    &(reference.q + reference.qd * DELTA + reference.qdd * (0.5 * DELTA * DELTA)),
                    &(reference.qd + reference.qdd * DELTA),
                    &reference.qdd,
                );
                let eta_dot = state.xbd[0] - (ahead[0] - manifold[0]) / DELTA;
                // The reference's momentum along the base and its push.
                let ref_terms = model.terms(&ref_state);
                let h_d = (ref_terms.mass.m_rb.transpose() * reference.qd)[0];
                let hdot_d = (ref_terms.mass.m_rb.transpose() * reference.qdd)[0]
                    + ref_terms.base.coupling[0];
                let h = (m_rb.transpose() * state.qd)[0];
                if let Some(t0) = self.last_t {
                    self.sigma += (h - h_d) * (t - t0).max(0.0);
                }
                let [k1, k2, k3, k4] = self.gains;
                let w = hdot_d - (k1 * eta[0] + k2 * eta_dot + k3 * self.sigma + k4 * (h - h_d));
                let push_task = (m_rb.transpose() * u_task)[0] + terms.base.coupling[0];
                let pm = proj * m_rb;
                let coupling = (m_rb.transpose() * pm)[0];
                let floor = self.options.coupling_floor;
                let scale = 1.0 / (coupling + floor * floor);
                self.least_coupling = self.least_coupling.min(coupling * scale);
                // The posture holds the null directions that do not push on the base.
                let push_free =
                    proj * posture - pm * ((m_rb.transpose() * proj * posture)[0] * scale);
                pm * ((w - push_task) * scale) + push_free
            }
        };
        self.last_t = Some(t);
        let u = u_task + u_null;
        let fl = FeedbackLinearization::from_terms(&terms)?;
        let tau = fl.torque(&u);
        DynamicsError::check_finite("reaction-null-space torque", tau.iter())?;
        Ok(Command {
            tau,
            diagnostics: RnsOutput {
                u_task,
                u_null,
                slow_manifold: manifold[0],
                eta: eta[0],
            },
        })
    }

    fn reset(&mut self) {
        self.sigma = 0.0;
        self.last_t = None;
        self.least_coupling = 1.0;
    }

    /// The base pair's damping asked, and the least achieved where the coupling floor cut
    /// the push most during the run (`None` when the null space only holds the posture).
    fn damping_report(&self) -> Option<DampingReport> {
        let NullSpaceLaw::Damping(d) = &self.options.null_space else {
            return None;
        };
        Some(DampingReport {
            requested: Some(d.base_zeta),
            achieved: self.achieved_damping(self.least_coupling),
            share: 1.0,
        })
    }
}
