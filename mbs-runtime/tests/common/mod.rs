//! Hand-written `Multibody` models shared by the runtime's integration tests: an open
//! pendulum, a double pendulum, a spring–mass, the pendulum in absolute coordinates with a
//! point closure at the pivot, and a slider-crank. Each one's Jacobians are checked against
//! finite differences by `check_model_derivatives` (tests/runtime_models.rs).
#![allow(dead_code)]

use mbs_runtime::{
    Dimensions, Evaluation, ModelError, ModelNames, Multibody, ResidualJacobians, check_len,
};
use nalgebra::{DMatrix, DVector};

pub const G: f64 = 9.81;

fn unknown(name: &str) -> ModelError {
    ModelError::UnknownParameter { name: name.into() }
}

macro_rules! names {
    ($ty:ty, coords: [$($c:expr),*], inputs: [$($i:expr),*], outputs: [$($o:expr),*], params: [$($p:expr),*]) => {
        impl ModelNames for $ty {
            fn coordinate_name(&self, i: usize) -> &str { [$($c),*][i] }
            fn input_name(&self, i: usize) -> &str { [$($i),*][i] }
            fn output_name(&self, i: usize) -> &str { [$($o),*][i] }
            fn parameter_count(&self) -> usize { [$($p),*].len() }
            fn parameter_name(&self, i: usize) -> &str { [$($p),*][i] }
        }
    };
}

fn check_eval(dims: Dimensions, y: &[f64], yd: &[f64], u: &[f64]) -> Result<(), ModelError> {
    check_len("y", y, dims.open_coordinates)?;
    check_len("yd", yd, dims.open_coordinates)?;
    check_len("u", u, dims.inputs)
}

/// A rigid pendulum on a revolute joint: CoG at distance `l` from the pivot, angle `phi` from
/// the downward vertical. Input: torque at the joint (N m). Outputs: CoG acceleration (x, z).
#[derive(Clone, Debug)]
pub struct Pendulum {
    pub mass: f64,
    pub length: f64,
    pub inertia: f64,
    pub damping: f64,
}

names!(Pendulum, coords: ["phi"], inputs: ["torque"], outputs: ["a_x", "a_z"],
       params: ["mass", "length", "inertia", "damping"]);

impl Multibody for Pendulum {
    fn dimensions(&self) -> Dimensions {
        Dimensions {
            open_coordinates: 1,
            minimal_coordinates: 1,
            constraints: 0,
            inputs: 1,
            outputs: 2,
        }
    }
    fn is_minimal(&self, _i: usize) -> bool {
        true
    }
    fn reference_coordinates(&self, y: &mut [f64]) -> Result<(), ModelError> {
        check_len("y", y, 1)?;
        y[0] = 0.0;
        Ok(())
    }
    fn parameter(&self, name: &str) -> Option<f64> {
        match name {
            "mass" => Some(self.mass),
            "length" => Some(self.length),
            "inertia" => Some(self.inertia),
            "damping" => Some(self.damping),
            _ => None,
        }
    }
    fn set_parameter(&mut self, name: &str, value: f64) -> Result<(), ModelError> {
        match name {
            "mass" => self.mass = value,
            "length" => self.length = value,
            "inertia" => self.inertia = value,
            "damping" => self.damping = value,
            _ => return Err(unknown(name)),
        }
        Ok(())
    }
    fn evaluate(
        &self,
        y: &[f64],
        yd: &[f64],
        u: &[f64],
        _t: f64,
        out: &mut Evaluation,
    ) -> Result<(), ModelError> {
        check_eval(self.dimensions(), y, yd, u)?;
        let (m, l) = (self.mass, self.length);
        out.mass_matrix[(0, 0)] = self.inertia + m * l * l;
        out.k[0] = self.damping * yd[0];
        out.q[0] = -m * G * l * y[0].sin() + u[0];
        Ok(())
    }
    fn closing_conditions(&self, y: &[f64], c: &mut [f64]) -> Result<(), ModelError> {
        check_len("y", y, 1)?;
        check_len("c", c, 0)
    }
    fn closing_jacobian(&self, y: &[f64], _cj: &mut DMatrix<f64>) -> Result<(), ModelError> {
        check_len("y", y, 1)
    }
    fn outputs(
        &self,
        y: &[f64],
        yd: &[f64],
        ydd: &[f64],
        out: &mut [f64],
    ) -> Result<(), ModelError> {
        check_len("out", out, 2)?;
        let (s, c, l) = (y[0].sin(), y[0].cos(), self.length);
        out[0] = l * (ydd[0] * c - yd[0] * yd[0] * s);
        out[1] = l * (ydd[0] * s + yd[0] * yd[0] * c);
        Ok(())
    }
    fn potential_energy(&self, y: &[f64]) -> Result<f64, ModelError> {
        check_len("y", y, 1)?;
        Ok(-self.mass * G * self.length * y[0].cos())
    }
    fn residual_jacobians(
        &self,
        y: &[f64],
        yd: &[f64],
        _ydd: &[f64],
        u: &[f64],
        _t: f64,
        out: &mut ResidualJacobians,
    ) -> Result<(), ModelError> {
        check_eval(self.dimensions(), y, yd, u)?;
        out.d_coordinates[(0, 0)] = self.mass * G * self.length * y[0].cos();
        out.d_velocities[(0, 0)] = self.damping;
        out.d_inputs[(0, 0)] = -1.0;
        Ok(())
    }
}

/// Planar double pendulum of point masses, absolute angles from the downward vertical.
/// Input: torque on the first angle. Outputs: position (x, z) of the second mass.
#[derive(Clone, Debug)]
pub struct DoublePendulum {
    pub m1: f64,
    pub m2: f64,
    pub l1: f64,
    pub l2: f64,
}

names!(DoublePendulum, coords: ["theta1", "theta2"], inputs: ["torque1"], outputs: ["x2", "z2"],
       params: ["m1", "m2", "l1", "l2"]);

impl Multibody for DoublePendulum {
    fn dimensions(&self) -> Dimensions {
        Dimensions {
            open_coordinates: 2,
            minimal_coordinates: 2,
            constraints: 0,
            inputs: 1,
            outputs: 2,
        }
    }
    fn is_minimal(&self, _i: usize) -> bool {
        true
    }
    fn reference_coordinates(&self, y: &mut [f64]) -> Result<(), ModelError> {
        check_len("y", y, 2)?;
        y.fill(0.0);
        Ok(())
    }
    fn parameter(&self, name: &str) -> Option<f64> {
        match name {
            "m1" => Some(self.m1),
            "m2" => Some(self.m2),
            "l1" => Some(self.l1),
            "l2" => Some(self.l2),
            _ => None,
        }
    }
    fn set_parameter(&mut self, name: &str, value: f64) -> Result<(), ModelError> {
        match name {
            "m1" => self.m1 = value,
            "m2" => self.m2 = value,
            "l1" => self.l1 = value,
            "l2" => self.l2 = value,
            _ => return Err(unknown(name)),
        }
        Ok(())
    }
    fn evaluate(
        &self,
        y: &[f64],
        yd: &[f64],
        u: &[f64],
        _t: f64,
        out: &mut Evaluation,
    ) -> Result<(), ModelError> {
        check_eval(self.dimensions(), y, yd, u)?;
        let (m1, m2, l1, l2) = (self.m1, self.m2, self.l1, self.l2);
        let (s, c) = (y[0] - y[1]).sin_cos();
        out.mass_matrix[(0, 0)] = (m1 + m2) * l1 * l1;
        out.mass_matrix[(0, 1)] = m2 * l1 * l2 * c;
        out.mass_matrix[(1, 0)] = m2 * l1 * l2 * c;
        out.mass_matrix[(1, 1)] = m2 * l2 * l2;
        out.k[0] = m2 * l1 * l2 * s * yd[1] * yd[1];
        out.k[1] = -m2 * l1 * l2 * s * yd[0] * yd[0];
        out.q[0] = -(m1 + m2) * G * l1 * y[0].sin() + u[0];
        out.q[1] = -m2 * G * l2 * y[1].sin();
        Ok(())
    }
    fn closing_conditions(&self, y: &[f64], c: &mut [f64]) -> Result<(), ModelError> {
        check_len("y", y, 2)?;
        check_len("c", c, 0)
    }
    fn closing_jacobian(&self, y: &[f64], _cj: &mut DMatrix<f64>) -> Result<(), ModelError> {
        check_len("y", y, 2)
    }
    fn outputs(
        &self,
        y: &[f64],
        _yd: &[f64],
        _ydd: &[f64],
        out: &mut [f64],
    ) -> Result<(), ModelError> {
        check_len("out", out, 2)?;
        out[0] = self.l1 * y[0].sin() + self.l2 * y[1].sin();
        out[1] = -self.l1 * y[0].cos() - self.l2 * y[1].cos();
        Ok(())
    }
    fn potential_energy(&self, y: &[f64]) -> Result<f64, ModelError> {
        check_len("y", y, 2)?;
        Ok(-(self.m1 + self.m2) * G * self.l1 * y[0].cos() - self.m2 * G * self.l2 * y[1].cos())
    }
    fn residual_jacobians(
        &self,
        y: &[f64],
        yd: &[f64],
        ydd: &[f64],
        u: &[f64],
        _t: f64,
        out: &mut ResidualJacobians,
    ) -> Result<(), ModelError> {
        check_eval(self.dimensions(), y, yd, u)?;
        let (m1, m2, l1, l2) = (self.m1, self.m2, self.l1, self.l2);
        let (s, c) = (y[0] - y[1]).sin_cos();
        let p = m2 * l1 * l2;
        let a = -p * s * ydd[1] + p * c * yd[1] * yd[1];
        out.d_coordinates[(0, 0)] = a + (m1 + m2) * G * l1 * y[0].cos();
        out.d_coordinates[(0, 1)] = -a;
        let b = -p * s * ydd[0] - p * c * yd[0] * yd[0];
        out.d_coordinates[(1, 0)] = b;
        out.d_coordinates[(1, 1)] = -b + m2 * G * l2 * y[1].cos();
        out.d_velocities.fill(0.0);
        out.d_velocities[(0, 1)] = 2.0 * p * s * yd[1];
        out.d_velocities[(1, 0)] = -2.0 * p * s * yd[0];
        out.d_inputs[(0, 0)] = -1.0;
        out.d_inputs[(1, 0)] = 0.0;
        Ok(())
    }
}

/// A mass on a vertical spring–damper (free length at z = 0), under gravity. Input: vertical
/// force (N). Output: acceleration z̈.
#[derive(Clone, Debug)]
pub struct SpringMass {
    pub mass: f64,
    pub stiffness: f64,
    pub damping: f64,
}

names!(SpringMass, coords: ["z"], inputs: ["force"], outputs: ["a_z"],
       params: ["mass", "stiffness", "damping"]);

impl Multibody for SpringMass {
    fn dimensions(&self) -> Dimensions {
        Dimensions {
            open_coordinates: 1,
            minimal_coordinates: 1,
            constraints: 0,
            inputs: 1,
            outputs: 1,
        }
    }
    fn is_minimal(&self, _i: usize) -> bool {
        true
    }
    fn reference_coordinates(&self, y: &mut [f64]) -> Result<(), ModelError> {
        check_len("y", y, 1)?;
        y[0] = 0.0;
        Ok(())
    }
    fn parameter(&self, name: &str) -> Option<f64> {
        match name {
            "mass" => Some(self.mass),
            "stiffness" => Some(self.stiffness),
            "damping" => Some(self.damping),
            _ => None,
        }
    }
    fn set_parameter(&mut self, name: &str, value: f64) -> Result<(), ModelError> {
        match name {
            "mass" => self.mass = value,
            "stiffness" => self.stiffness = value,
            "damping" => self.damping = value,
            _ => return Err(unknown(name)),
        }
        Ok(())
    }
    fn evaluate(
        &self,
        y: &[f64],
        yd: &[f64],
        u: &[f64],
        _t: f64,
        out: &mut Evaluation,
    ) -> Result<(), ModelError> {
        check_eval(self.dimensions(), y, yd, u)?;
        out.mass_matrix[(0, 0)] = self.mass;
        out.k[0] = self.stiffness * y[0] + self.damping * yd[0];
        out.q[0] = -self.mass * G + u[0];
        Ok(())
    }
    fn closing_conditions(&self, y: &[f64], c: &mut [f64]) -> Result<(), ModelError> {
        check_len("y", y, 1)?;
        check_len("c", c, 0)
    }
    fn closing_jacobian(&self, y: &[f64], _cj: &mut DMatrix<f64>) -> Result<(), ModelError> {
        check_len("y", y, 1)
    }
    fn outputs(
        &self,
        _y: &[f64],
        _yd: &[f64],
        ydd: &[f64],
        out: &mut [f64],
    ) -> Result<(), ModelError> {
        check_len("out", out, 1)?;
        out[0] = ydd[0];
        Ok(())
    }
    fn potential_energy(&self, y: &[f64]) -> Result<f64, ModelError> {
        check_len("y", y, 1)?;
        Ok(self.mass * G * y[0] + 0.5 * self.stiffness * y[0] * y[0])
    }
    fn residual_jacobians(
        &self,
        y: &[f64],
        yd: &[f64],
        _ydd: &[f64],
        u: &[f64],
        _t: f64,
        out: &mut ResidualJacobians,
    ) -> Result<(), ModelError> {
        check_eval(self.dimensions(), y, yd, u)?;
        out.d_coordinates[(0, 0)] = self.stiffness;
        out.d_velocities[(0, 0)] = self.damping;
        out.d_inputs[(0, 0)] = -1.0;
        Ok(())
    }
}

/// The pendulum of [`Pendulum`] as a free body in the plane, `y^b = [x, z, phi]` (CoG and
/// angle), with the point closure `pivot = origin`: `c = [x − l sin φ, z + l cos φ]`. Only
/// `phi` is minimal. Inputs: torque on the rod (N m), horizontal force at the CoG (N).
/// Outputs: CoG acceleration (x, z).
#[derive(Clone, Debug)]
pub struct AbsolutePendulum {
    pub mass: f64,
    pub length: f64,
    pub inertia: f64,
    pub damping: f64,
}

names!(AbsolutePendulum, coords: ["x", "z", "phi"], inputs: ["torque", "force_x"],
       outputs: ["a_x", "a_z"], params: ["mass", "length", "inertia", "damping"]);

impl Multibody for AbsolutePendulum {
    fn dimensions(&self) -> Dimensions {
        Dimensions {
            open_coordinates: 3,
            minimal_coordinates: 1,
            constraints: 2,
            inputs: 2,
            outputs: 2,
        }
    }
    fn is_minimal(&self, i: usize) -> bool {
        i == 2
    }
    fn reference_coordinates(&self, y: &mut [f64]) -> Result<(), ModelError> {
        check_len("y", y, 3)?;
        y.copy_from_slice(&[0.0, -self.length, 0.0]);
        Ok(())
    }
    fn parameter(&self, name: &str) -> Option<f64> {
        match name {
            "mass" => Some(self.mass),
            "length" => Some(self.length),
            "inertia" => Some(self.inertia),
            "damping" => Some(self.damping),
            _ => None,
        }
    }
    fn set_parameter(&mut self, name: &str, value: f64) -> Result<(), ModelError> {
        match name {
            "mass" => self.mass = value,
            "length" => self.length = value,
            "inertia" => self.inertia = value,
            "damping" => self.damping = value,
            _ => return Err(unknown(name)),
        }
        Ok(())
    }
    fn evaluate(
        &self,
        y: &[f64],
        yd: &[f64],
        u: &[f64],
        _t: f64,
        out: &mut Evaluation,
    ) -> Result<(), ModelError> {
        check_eval(self.dimensions(), y, yd, u)?;
        out.mass_matrix.fill(0.0);
        out.mass_matrix[(0, 0)] = self.mass;
        out.mass_matrix[(1, 1)] = self.mass;
        out.mass_matrix[(2, 2)] = self.inertia;
        out.k.copy_from_slice(&[0.0, 0.0, self.damping * yd[2]]);
        out.q.copy_from_slice(&[u[1], -self.mass * G, u[0]]);
        self.closing_conditions(y, out.c.as_mut_slice())?;
        self.closing_jacobian(y, &mut out.closing_jacobian)?;
        let (s, c, l, w) = (y[2].sin(), y[2].cos(), self.length, yd[2]);
        out.gamma[0] = l * s * w * w;
        out.gamma[1] = -l * c * w * w;
        Ok(())
    }
    fn closing_conditions(&self, y: &[f64], c: &mut [f64]) -> Result<(), ModelError> {
        check_len("y", y, 3)?;
        check_len("c", c, 2)?;
        c[0] = y[0] - self.length * y[2].sin();
        c[1] = y[1] + self.length * y[2].cos();
        Ok(())
    }
    fn closing_jacobian(&self, y: &[f64], cj: &mut DMatrix<f64>) -> Result<(), ModelError> {
        check_len("y", y, 3)?;
        let (s, c, l) = (y[2].sin(), y[2].cos(), self.length);
        cj.copy_from_slice(&[1.0, 0.0, 0.0, 1.0, -l * c, -l * s]);
        Ok(())
    }
    fn outputs(
        &self,
        _y: &[f64],
        _yd: &[f64],
        ydd: &[f64],
        out: &mut [f64],
    ) -> Result<(), ModelError> {
        check_len("out", out, 2)?;
        out[0] = ydd[0];
        out[1] = ydd[1];
        Ok(())
    }
    fn potential_energy(&self, y: &[f64]) -> Result<f64, ModelError> {
        check_len("y", y, 3)?;
        Ok(self.mass * G * y[1])
    }
    fn residual_jacobians(
        &self,
        y: &[f64],
        yd: &[f64],
        _ydd: &[f64],
        u: &[f64],
        _t: f64,
        out: &mut ResidualJacobians,
    ) -> Result<(), ModelError> {
        check_eval(self.dimensions(), y, yd, u)?;
        out.d_coordinates.fill(0.0);
        out.d_velocities.fill(0.0);
        out.d_velocities[(2, 2)] = self.damping;
        out.d_inputs.fill(0.0);
        out.d_inputs[(2, 0)] = -1.0;
        out.d_inputs[(0, 1)] = -1.0;
        Ok(())
    }
}

/// A slider-crank: crank angle `theta` (minimal), coupler angle `psi` and slider position `s`
/// dependent, `c = [r cos θ + L cos ψ − s, r sin θ − L sin ψ]`. Crank and coupler carry
/// rotational inertias, the slider a mass on a spring to `s0`. No gravity. Input: crank torque.
/// Output: slider acceleration.
#[derive(Clone, Debug)]
pub struct SliderCrank {
    pub crank: f64,
    pub rod: f64,
    pub crank_inertia: f64,
    pub rod_inertia: f64,
    pub slider_mass: f64,
    pub stiffness: f64,
    pub spring_origin: f64,
}

impl SliderCrank {
    pub fn standard() -> Self {
        SliderCrank {
            crank: 0.1,
            rod: 0.3,
            crank_inertia: 0.01,
            rod_inertia: 0.005,
            slider_mass: 0.5,
            stiffness: 200.0,
            spring_origin: 0.38,
        }
    }
}

names!(SliderCrank, coords: ["theta", "psi", "s"], inputs: ["torque"], outputs: ["a_s"],
       params: ["crank", "rod", "stiffness"]);

impl Multibody for SliderCrank {
    fn dimensions(&self) -> Dimensions {
        Dimensions {
            open_coordinates: 3,
            minimal_coordinates: 1,
            constraints: 2,
            inputs: 1,
            outputs: 1,
        }
    }
    fn is_minimal(&self, i: usize) -> bool {
        i == 0
    }
    fn reference_coordinates(&self, y: &mut [f64]) -> Result<(), ModelError> {
        check_len("y", y, 3)?;
        y.copy_from_slice(&[0.0, 0.0, self.crank + self.rod]);
        Ok(())
    }
    fn parameter(&self, name: &str) -> Option<f64> {
        match name {
            "crank" => Some(self.crank),
            "rod" => Some(self.rod),
            "stiffness" => Some(self.stiffness),
            _ => None,
        }
    }
    fn set_parameter(&mut self, name: &str, value: f64) -> Result<(), ModelError> {
        match name {
            "crank" => self.crank = value,
            "rod" => self.rod = value,
            "stiffness" => self.stiffness = value,
            _ => return Err(unknown(name)),
        }
        Ok(())
    }
    fn evaluate(
        &self,
        y: &[f64],
        yd: &[f64],
        u: &[f64],
        _t: f64,
        out: &mut Evaluation,
    ) -> Result<(), ModelError> {
        check_eval(self.dimensions(), y, yd, u)?;
        out.mass_matrix.fill(0.0);
        out.mass_matrix[(0, 0)] = self.crank_inertia;
        out.mass_matrix[(1, 1)] = self.rod_inertia;
        out.mass_matrix[(2, 2)] = self.slider_mass;
        out.k
            .copy_from_slice(&[0.0, 0.0, self.stiffness * (y[2] - self.spring_origin)]);
        out.q.copy_from_slice(&[u[0], 0.0, 0.0]);
        self.closing_conditions(y, out.c.as_mut_slice())?;
        self.closing_jacobian(y, &mut out.closing_jacobian)?;
        let (r, l) = (self.crank, self.rod);
        let (w, v) = (yd[0], yd[1]);
        out.gamma[0] = -r * y[0].cos() * w * w - l * y[1].cos() * v * v;
        out.gamma[1] = -r * y[0].sin() * w * w + l * y[1].sin() * v * v;
        Ok(())
    }
    fn closing_conditions(&self, y: &[f64], c: &mut [f64]) -> Result<(), ModelError> {
        check_len("y", y, 3)?;
        check_len("c", c, 2)?;
        c[0] = self.crank * y[0].cos() + self.rod * y[1].cos() - y[2];
        c[1] = self.crank * y[0].sin() - self.rod * y[1].sin();
        Ok(())
    }
    fn closing_jacobian(&self, y: &[f64], cj: &mut DMatrix<f64>) -> Result<(), ModelError> {
        check_len("y", y, 3)?;
        let (r, l) = (self.crank, self.rod);
        cj[(0, 0)] = -r * y[0].sin();
        cj[(0, 1)] = -l * y[1].sin();
        cj[(0, 2)] = -1.0;
        cj[(1, 0)] = r * y[0].cos();
        cj[(1, 1)] = -l * y[1].cos();
        cj[(1, 2)] = 0.0;
        Ok(())
    }
    fn outputs(
        &self,
        _y: &[f64],
        _yd: &[f64],
        ydd: &[f64],
        out: &mut [f64],
    ) -> Result<(), ModelError> {
        check_len("out", out, 1)?;
        out[0] = ydd[2];
        Ok(())
    }
    fn potential_energy(&self, y: &[f64]) -> Result<f64, ModelError> {
        check_len("y", y, 3)?;
        Ok(0.5 * self.stiffness * (y[2] - self.spring_origin).powi(2))
    }
    fn residual_jacobians(
        &self,
        y: &[f64],
        yd: &[f64],
        _ydd: &[f64],
        u: &[f64],
        _t: f64,
        out: &mut ResidualJacobians,
    ) -> Result<(), ModelError> {
        check_eval(self.dimensions(), y, yd, u)?;
        out.d_coordinates.fill(0.0);
        out.d_coordinates[(2, 2)] = self.stiffness;
        out.d_velocities.fill(0.0);
        out.d_inputs.fill(0.0);
        out.d_inputs[(0, 0)] = -1.0;
        Ok(())
    }
}

/// The open-loop residual `r = M ÿ + k − q` of a model.
pub fn residual(
    model: &dyn Multibody,
    y: &[f64],
    yd: &[f64],
    ydd: &[f64],
    u: &[f64],
) -> DVector<f64> {
    let mut e = Evaluation::new(model.dimensions());
    model.evaluate(y, yd, u, 0.0, &mut e).unwrap();
    &e.mass_matrix * DVector::from_column_slice(ydd) + &e.k - &e.q
}

/// Check a model's `residual_jacobians`, `closing_jacobian` and `γ` against central
/// differences at one state (relative tolerance `tol`).
pub fn check_model_derivatives(
    model: &dyn Multibody,
    y: &[f64],
    yd: &[f64],
    ydd: &[f64],
    u: &[f64],
    tol: f64,
) {
    let dims = model.dimensions();
    let n = dims.open_coordinates;
    let mut jac = ResidualJacobians::new(dims);
    model
        .residual_jacobians(y, yd, ydd, u, 0.0, &mut jac)
        .unwrap();
    let h = 1e-6;
    let close = |a: f64, b: f64, what: &str| {
        assert!(
            (a - b).abs() <= tol * (1.0 + b.abs()),
            "{what}: exact {a} vs finite difference {b}"
        );
    };
    for j in 0..n {
        let (mut yp, mut ym) = (y.to_vec(), y.to_vec());
        yp[j] += h;
        ym[j] -= h;
        let fd = (residual(model, &yp, yd, ydd, u) - residual(model, &ym, yd, ydd, u)) / (2.0 * h);
        let (mut vp, mut vm) = (yd.to_vec(), yd.to_vec());
        vp[j] += h;
        vm[j] -= h;
        let fdv = (residual(model, y, &vp, ydd, u) - residual(model, y, &vm, ydd, u)) / (2.0 * h);
        for i in 0..n {
            close(jac.d_coordinates[(i, j)], fd[i], "dr/dy");
            close(jac.d_velocities[(i, j)], fdv[i], "dr/dyd");
        }
    }
    for j in 0..dims.inputs {
        let (mut up, mut um) = (u.to_vec(), u.to_vec());
        up[j] += h;
        um[j] -= h;
        let fd = (residual(model, y, yd, ydd, &up) - residual(model, y, yd, ydd, &um)) / (2.0 * h);
        for i in 0..n {
            close(jac.d_inputs[(i, j)], fd[i], "dr/du");
        }
    }
    let m = dims.constraints;
    if m == 0 {
        return;
    }
    let mut cj = DMatrix::zeros(m, n);
    model.closing_jacobian(y, &mut cj).unwrap();
    let cond = |y: &[f64]| {
        let mut c = vec![0.0; m];
        model.closing_conditions(y, &mut c).unwrap();
        DVector::from_vec(c)
    };
    for j in 0..n {
        let (mut yp, mut ym) = (y.to_vec(), y.to_vec());
        yp[j] += h;
        ym[j] -= h;
        let fd = (cond(&yp) - cond(&ym)) / (2.0 * h);
        for i in 0..m {
            close(cj[(i, j)], fd[i], "C");
        }
    }
    // γ = d/dε [C(y + ε ẏ) ẏ] at ε = 0.
    let cy = |eps: f64| {
        let ys: Vec<f64> = y.iter().zip(yd).map(|(a, b)| a + eps * b).collect();
        let mut c = DMatrix::zeros(m, n);
        model.closing_jacobian(&ys, &mut c).unwrap();
        c * DVector::from_column_slice(yd)
    };
    let fd = (cy(h) - cy(-h)) / (2.0 * h);
    let mut e = Evaluation::new(dims);
    model.evaluate(y, yd, u, 0.0, &mut e).unwrap();
    for i in 0..m {
        close(e.gamma[i], fd[i], "gamma");
    }
}

pub fn unit_double_pendulum() -> DoublePendulum {
    DoublePendulum {
        m1: 1.0,
        m2: 1.0,
        l1: 1.0,
        l2: 1.0,
    }
}

pub fn rod_pendulum() -> Pendulum {
    Pendulum {
        mass: 2.0,
        length: 0.8,
        inertia: 0.1,
        damping: 0.0,
    }
}

pub fn absolute_rod_pendulum() -> AbsolutePendulum {
    AbsolutePendulum {
        mass: 2.0,
        length: 0.8,
        inertia: 0.1,
        damping: 0.0,
    }
}
