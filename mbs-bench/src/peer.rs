//! The external peer: the open chains of [`Family`] as phyz-rigid 0.4 models, whose
//! composite-rigid-body algorithm (`crba`) gives the mass matrix and whose recursive
//! Newton–Euler algorithm (`rnea` at zero acceleration) gives the bias forces `k^b − q^b`
//! (Coriolis, centrifugal, gyroscopic and gravity terms) at the same states.
//!
//! The models are built from the same numbers as the specs ([`crate::family`]): joint origins
//! at the parent's rod end, revolute axes y (and then x for the spatial chain, via a massless
//! intermediate body), spatial inertias about the CoG in the link frame. phyz-rigid's
//! revolute joints rotate right-handed about their axis, as the spec's elementary rotations
//! do, so the coordinates are the same numbers in the same order.

use phyz_math::{DVec, Mat3, SpatialInertia, SpatialTransform, Vec3};
use phyz_model::{Joint, Model, ModelBuilder, State};

use crate::family::{Family, link_mass_length, spatial_link_cog, spatial_link_inertia};

/// Gravitational acceleration of every family (m/s²).
pub const GRAVITY: f64 = 9.81;

/// Why a phyz-rigid model cannot be built.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum PeerError {
    /// phyz-rigid has no loop closures.
    #[error("phyz-rigid models kinematic trees only; `{0}` has closed loops")]
    ClosedLoops(&'static str),
}

/// A phyz-rigid model of one open chain with its state buffer.
#[derive(Debug)]
pub struct PeerChain {
    model: Model,
    state: State,
    zero: DVec,
}

fn revolute(axis: Vec3, origin: Vec3) -> Joint {
    let mut joint = Joint::revolute(SpatialTransform::from_translation(origin));
    joint.axis = axis;
    joint
}

impl PeerChain {
    /// The `n`-link member of an open family.
    pub fn new(family: Family, n: usize) -> Result<PeerChain, PeerError> {
        let mut builder = ModelBuilder::new().gravity(Vec3::new(0.0, 0.0, -GRAVITY));
        let mut parent = -1_i32;
        for i in 1..=n {
            let origin = if i == 1 {
                Vec3::zero()
            } else {
                Vec3::new(0.0, 0.0, -link_mass_length(i - 1).1)
            };
            let (m, l) = link_mass_length(i);
            match family {
                Family::PlanarChain => {
                    let inertia = m * l * l / 12.0;
                    builder = builder.add_body(
                        &format!("rod_{i}"),
                        parent,
                        revolute(Vec3::new(0.0, 1.0, 0.0), origin),
                        SpatialInertia::new(
                            m,
                            Vec3::new(0.0, 0.0, -l / 2.0),
                            Mat3::from_diagonal(&Vec3::new(inertia, inertia, inertia)),
                        ),
                    );
                    parent += 1;
                }
                Family::SpatialChain => {
                    let [ixx, iyy, izz, ixy, ixz, iyz] = spatial_link_inertia(i);
                    let [cx, cy, cz] = spatial_link_cog(i);
                    builder = builder
                        .add_body(
                            &format!("gimbal_{i}"),
                            parent,
                            revolute(Vec3::new(0.0, 1.0, 0.0), origin),
                            SpatialInertia::new(0.0, Vec3::zero(), Mat3::zero()),
                        )
                        .add_body(
                            &format!("rod_{i}"),
                            parent + 1,
                            revolute(Vec3::new(1.0, 0.0, 0.0), Vec3::zero()),
                            SpatialInertia::new(
                                m,
                                Vec3::new(cx, cy, cz),
                                Mat3::new(ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz),
                            ),
                        );
                    parent += 2;
                }
                Family::FourBarChain => return Err(PeerError::ClosedLoops(family.name())),
            }
        }
        let model = builder.build();
        let state = model.default_state();
        let zero = DVec::zeros(model.nv);
        Ok(PeerChain { model, state, zero })
    }

    /// Number of coordinates.
    pub fn dofs(&self) -> usize {
        self.model.nv
    }

    /// Set the state (rad, rad/s); lengths must be [`PeerChain::dofs`].
    fn set_state(&mut self, y: &[f64], yd: &[f64]) {
        for i in 0..self.model.nv {
            self.state.q[i] = y[i];
            self.state.v[i] = yd[i];
        }
    }

    /// Mass matrix by CRBA, row-major into `m` (length dofs²).
    pub fn mass_matrix(&mut self, y: &[f64], yd: &[f64], m: &mut [f64]) {
        self.set_state(y, yd);
        let mass = phyz_rigid::crba(&self.model, &self.state);
        let n = self.model.nv;
        for i in 0..n {
            for j in 0..n {
                m[i * n + j] = mass[(i, j)];
            }
        }
    }

    /// Bias forces `k^b − q^b` by RNEA at zero acceleration, into `bias` (length dofs).
    pub fn bias_forces(&mut self, y: &[f64], yd: &[f64], bias: &mut [f64]) {
        self.set_state(y, yd);
        let tau = phyz_rigid::rnea(&self.model, &self.state, &self.zero);
        for (b, i) in bias.iter_mut().zip(0..self.model.nv) {
            *b = tau[i];
        }
    }

    /// Both, as one evaluation would need them (the timed unit of the peer).
    pub fn evaluate(&mut self, y: &[f64], yd: &[f64], m: &mut [f64], bias: &mut [f64]) {
        self.mass_matrix(y, yd, m);
        self.bias_forces(y, yd, bias);
    }
}
