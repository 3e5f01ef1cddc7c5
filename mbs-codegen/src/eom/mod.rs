//! The derivation of the equations of motion from a checked [`Model`] (Schiehlen's formalism):
//! kinematics of the frame tree, Newton–Euler per body projected with d'Alembert onto `y^b`,
//! coupling and applied forces, closing conditions, outputs, potential energy and the residual
//! Jacobians. Everything lands in one [`Arena`], so the emitted functions share subexpressions.
//!
//! The data flow: [`symbols`] → [`kinematics`] → [`dynamics`] (bodies), [`couplings`], [`loads`]
//! → [`closures`] (with outputs) → [`Equations`].

pub mod closures;
pub mod couplings;
pub mod dynamics;
pub mod kinematics;
pub mod loads;
pub mod symbols;
pub mod vector;

use mbs_spec::Model;

use crate::CodegenError;
use crate::symbolic::{Arena, ExprId, Program};
use kinematics::Kinematics;
pub use symbols::{Role, State, Symbols, parameter_values};

/// The derived equations of one model, as expressions in one arena.
///
/// Sizes: `n = f^b` coordinates, `nc = q` closing conditions, `nu` inputs, `no` output
/// components. Matrices are row-major `Vec<Vec<_>>`.
#[derive(Debug)]
pub struct Equations {
    /// The arena holding every expression below.
    pub arena: Arena,
    /// The symbols and their roles.
    pub symbols: Symbols,
    /// `M^b` (n × n), symmetric: `mass_matrix[i][j]` and `[j][i]` are the same expression.
    pub mass_matrix: Vec<Vec<ExprId>>,
    /// `k^b` (n): inertial (Coriolis, centrifugal, gyroscopic) and coupling forces.
    pub k: Vec<ExprId>,
    /// `q^b` (n): gravity and loads.
    pub q: Vec<ExprId>,
    /// `c` (nc).
    pub c: Vec<ExprId>,
    /// `C = ∂c/∂y^b` (nc × n).
    pub closing_jacobian: Vec<Vec<ExprId>>,
    /// `γ` (nc) with `C ÿ^b + γ = 0`.
    pub gamma: Vec<ExprId>,
    /// Output components (no), in the model's order, each output's components x(, y), z.
    pub outputs: Vec<ExprId>,
    /// Potential energy of gravity and of the springs (J).
    pub potential_energy: ExprId,
    /// `∂(M ÿ + k − q)/∂y^b` (n × n).
    pub d_coordinates: Vec<Vec<ExprId>>,
    /// `∂(M ÿ + k − q)/∂ẏ^b` (n × n).
    pub d_velocities: Vec<Vec<ExprId>>,
    /// `∂(M ÿ + k − q)/∂u` (n × nu).
    pub d_inputs: Vec<Vec<ExprId>>,
    /// The spec elements that contribute to each `M^b` entry of the upper triangle
    /// (`[i][j]`, `i ≤ j`; empty below the diagonal).
    pub mass_matrix_sources: Vec<Vec<Vec<String>>>,
    /// The spec elements that contribute to each `k^b` entry.
    pub k_sources: Vec<Vec<String>>,
    /// The spec elements that contribute to each `q^b` entry.
    pub q_sources: Vec<Vec<String>>,
    /// The closure (and axis) each row of `c` comes from.
    pub c_sources: Vec<String>,
    /// The name of each output component, e.g. `a_cabin_x`.
    pub output_names: Vec<String>,
}

impl Equations {
    /// Derive everything for `model`.
    pub fn derive(model: &Model) -> Result<Self, CodegenError> {
        let mut arena = Arena::new();
        let symbols = Symbols::new(&mut arena, model);
        let kinematics = Kinematics::derive(&mut arena, &symbols, model);
        let n = model.coordinates.len();
        let zero = arena.zero();
        let mut derivation = Derivation {
            arena,
            symbols,
            model,
            kinematics,
            mass_matrix: vec![vec![zero; n]; n],
            mass_sources: vec![vec![Vec::new(); n]; n],
            k: Accumulator::new(n),
            q: Accumulator::new(n),
            energy: Vec::new(),
            c: Vec::new(),
            closing_jacobian: Vec::new(),
            gamma: Vec::new(),
            c_names: Vec::new(),
            outputs: Vec::new(),
            output_names: output_component_names(model),
        };
        derivation.add_bodies();
        derivation.add_couplings()?;
        derivation.add_loads();
        derivation.add_closures()?;
        derivation.add_outputs();
        Ok(derivation.finish())
    }

    /// `f^b`
    pub fn open_dofs(&self) -> usize {
        self.k.len()
    }

    /// The distinct entries of `M^b`: the upper triangle, row by row, as `(i, j)` pairs.
    pub fn mass_matrix_upper(&self) -> Vec<(usize, usize)> {
        let n = self.open_dofs();
        (0..n).flat_map(|i| (i..n).map(move |j| (i, j))).collect()
    }

    /// Evaluate `exprs` numerically at `state` through a CSE [`Program`] (what the emitted
    /// code computes, without compiling it).
    pub fn evaluate(&self, exprs: &[ExprId], state: &State) -> Vec<f64> {
        let program = Program::new(&self.arena, exprs);
        let mut out = vec![0.0; exprs.len()];
        program.eval(&|s| state.value(&self.symbols, s), &mut out);
        out
    }

    /// Evaluate a row-major matrix of expressions at `state`.
    pub fn evaluate_matrix(&self, rows: &[Vec<ExprId>], state: &State) -> Vec<Vec<f64>> {
        let flat: Vec<ExprId> = rows.iter().flatten().copied().collect();
        let values = self.evaluate(&flat, state);
        let mut chunks = values.into_iter();
        rows.iter()
            .map(|row| chunks.by_ref().take(row.len()).collect())
            .collect()
    }
}

/// Per-coordinate sums under construction, with the spec elements that contributed.
#[derive(Debug)]
pub(crate) struct Accumulator {
    terms: Vec<Vec<ExprId>>,
    sources: Vec<Vec<String>>,
}

impl Accumulator {
    fn new(n: usize) -> Self {
        Accumulator {
            terms: vec![Vec::new(); n],
            sources: vec![Vec::new(); n],
        }
    }

    /// Add `term` to entry `i`, crediting `source`; exact zeros are dropped.
    pub(crate) fn add(&mut self, arena: &Arena, i: usize, term: ExprId, source: &str) {
        if arena.is_zero(term) {
            return;
        }
        self.terms[i].push(term);
        if !self.sources[i].iter().any(|s| s == source) {
            self.sources[i].push(source.to_owned());
        }
    }

    fn finish(self, arena: &mut Arena) -> (Vec<ExprId>, Vec<Vec<String>>) {
        let sums = self.terms.iter().map(|t| vector::sum(arena, t)).collect();
        (sums, self.sources)
    }
}

/// The state of a derivation in progress; each stage lives in its own module as an `impl`.
pub(crate) struct Derivation<'m> {
    pub(crate) arena: Arena,
    pub(crate) symbols: Symbols,
    pub(crate) model: &'m Model,
    pub(crate) kinematics: Kinematics,
    pub(crate) mass_matrix: Vec<Vec<ExprId>>,
    pub(crate) mass_sources: Vec<Vec<Vec<String>>>,
    pub(crate) k: Accumulator,
    pub(crate) q: Accumulator,
    pub(crate) energy: Vec<ExprId>,
    pub(crate) c: Vec<ExprId>,
    pub(crate) closing_jacobian: Vec<Vec<ExprId>>,
    pub(crate) gamma: Vec<ExprId>,
    pub(crate) c_names: Vec<String>,
    pub(crate) outputs: Vec<ExprId>,
    pub(crate) output_names: Vec<String>,
}

impl Derivation<'_> {
    fn finish(self) -> Equations {
        let Derivation {
            mut arena,
            symbols,
            model,
            mass_matrix,
            mass_sources,
            k,
            q,
            energy,
            c,
            closing_jacobian,
            gamma,
            c_names,
            outputs,
            output_names,
            ..
        } = self;
        let (k, k_sources) = k.finish(&mut arena);
        let (q, q_sources) = q.finish(&mut arena);
        let potential_energy = vector::sum(&mut arena, &energy);
        let n = model.coordinates.len();

        // Residual r = M ÿ + k − q and its Jacobians.
        let residual: Vec<ExprId> = (0..n)
            .map(|i| {
                let mut terms: Vec<ExprId> = (0..n)
                    .map(|j| {
                        let ydd = arena.var(symbols.accelerations[j]);
                        vector::mul(&mut arena, mass_matrix[i][j], ydd)
                    })
                    .collect();
                terms.push(k[i]);
                let minus_q = if arena.is_zero(q[i]) {
                    q[i]
                } else {
                    arena.neg(q[i])
                };
                terms.push(minus_q);
                vector::sum(&mut arena, &terms)
            })
            .collect();
        let jacobian = |arena: &mut Arena, wrt: &[crate::symbolic::SymbolId]| -> Vec<Vec<ExprId>> {
            (residual.iter())
                .map(|&r| {
                    (wrt.iter())
                        .map(|&s| {
                            if arena.depends_on(r, s) {
                                arena.diff(r, s)
                            } else {
                                arena.zero()
                            }
                        })
                        .collect()
                })
                .collect()
        };
        let d_coordinates = jacobian(&mut arena, &symbols.coordinates);
        let d_velocities = jacobian(&mut arena, &symbols.velocities);
        let d_inputs = jacobian(&mut arena, &symbols.inputs);

        Equations {
            arena,
            symbols,
            mass_matrix,
            k,
            q,
            c,
            closing_jacobian,
            gamma,
            outputs,
            potential_energy,
            d_coordinates,
            d_velocities,
            d_inputs,
            mass_matrix_sources: mass_sources,
            k_sources,
            q_sources,
            c_sources: c_names,
            output_names,
        }
    }
}

/// Names of the scalar output components: `<output>_x`, (`_y`,) `_z`, in order.
pub fn output_component_names(model: &Model) -> Vec<String> {
    const AXES: [&str; 3] = ["x", "y", "z"];
    (model.outputs.iter())
        .flat_map(|o| {
            (model.dimension.components().iter()).map(move |&c| format!("{}_{}", o.name, AXES[c]))
        })
        .collect()
}
