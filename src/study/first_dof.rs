//! A plant seen through its first base DOF alone: the model of a controller that acts on
//! one base DOF (the reaction null space), for a plant of any base.

use crate::model::{
    BaseBias, BaseManipulator, Bias, MassBlocks, ModelError, SpringBase, State, Terms,
    TipKinematics, TipMotion,
};
use nalgebra::{SMatrix, SVector};

/// `model` with every base DOF but the first locked at zero: its mass blocks, bias and
/// spring data are the rows and columns of the first base coordinate at states whose other
/// base coordinates and rates are zero. For a one-DOF base it is the model itself, exactly.
#[derive(Debug, Clone, Copy)]
pub(super) struct FirstBaseDof<M, const P: usize> {
    model: M,
    springs: SpringBase<1>,
}

impl<M, const P: usize> FirstBaseDof<M, P> {
    /// The view of `model` (a plant with `P ≥ 1` base DOF). The first diagonal entries
    /// of a valid plant's springs are a valid spring (positive, non-negative): the error
    /// cannot arise from a plant the crate built.
    pub(super) fn new<const N: usize>(model: M) -> Result<Self, ModelError>
    where
        M: BaseManipulator<N, P>,
    {
        let first = |m: &SMatrix<f64, P, P>| SMatrix::<f64, 1, 1>::new(m[(0, 0)]);
        let springs =
            SpringBase::new(&first(model.base_stiffness()), &first(model.base_damping()))?;
        Ok(Self { model, springs })
    }
}

/// `x` as the first of `P` base coordinates, the others zero.
fn embed<const P: usize>(x: &SVector<f64, 1>) -> SVector<f64, P> {
    SVector::from_fn(|i, _| if i == 0 { x[0] } else { 0.0 })
}

fn embed_state<const N: usize, const P: usize>(s: &State<N, 1>) -> State<N, P> {
    State {
        q: s.q,
        xb: embed(&s.xb),
        qd: s.qd,
        xbd: embed(&s.xbd),
    }
}

/// The first base coordinate's component.
fn first<const P: usize>(v: &SVector<f64, P>) -> SVector<f64, 1> {
    SVector::<f64, 1>::new(v[0])
}

fn base_rows<const P: usize>(b: &BaseBias<P>) -> BaseBias<1> {
    BaseBias {
        coupling: first(&b.coupling),
        damping: first(&b.damping),
        stiffness: first(&b.stiffness),
        gravity: first(&b.gravity),
    }
}

fn mass_rows<const N: usize, const P: usize>(m: &MassBlocks<N, P>) -> MassBlocks<N, 1> {
    MassBlocks {
        m_r: m.m_r,
        m_rb: m.m_rb.fixed_columns::<1>(0).into_owned(),
        m_bb: SMatrix::<f64, 1, 1>::new(m.m_bb[(0, 0)]),
    }
}

impl<M, const N: usize, const P: usize> BaseManipulator<N, 1> for FirstBaseDof<M, P>
where
    M: BaseManipulator<N, P>,
{
    fn mass_blocks(&self, q: &SVector<f64, N>, xb: &SVector<f64, 1>) -> MassBlocks<N, 1> {
        mass_rows(&self.model.mass_blocks(q, &embed(xb)))
    }

    fn bias(&self, state: &State<N, 1>) -> Bias<N, 1> {
        let b = self.model.bias(&embed_state(state));
        Bias {
            arm: b.arm,
            base: base_rows(&b.base),
        }
    }

    fn spring_base(&self) -> &SpringBase<1> {
        &self.springs
    }

    fn potential_energy(&self, q: &SVector<f64, N>, xb: &SVector<f64, 1>) -> f64 {
        self.model.potential_energy(q, &embed(xb))
    }

    fn terms(&self, state: &State<N, 1>) -> Terms<N, 1> {
        let t = self.model.terms(&embed_state(state));
        Terms {
            mass: mass_rows(&t.mass),
            arm: t.arm,
            base: base_rows(&t.base),
        }
    }

    fn base_translational(&self) -> bool {
        self.model.base_translational()
    }
}

impl<M, const N: usize, const P: usize> TipKinematics<N, 1> for FirstBaseDof<M, P>
where
    M: TipKinematics<N, P>,
{
    fn tip(&self, state: &State<N, 1>) -> TipMotion {
        self.model.tip(&embed_state(state))
    }
}
