//! The derivation of the equations of motion from a checked [`Model`] (Schiehlen's formalism):
//! kinematics of the frame tree, Newton–Euler per body projected with d'Alembert onto `y^b`,
//! coupling and applied forces, closing conditions, outputs, potential energy and the residual
//! Jacobians. Everything lands in one [`Arena`], so the emitted functions share subexpressions.
//!
//! The data flow: [`symbols`] → [`kinematics`] → the bodies and loads, in one of two
//! [`Formulation`]s: projected over full Jacobian columns ([`dynamics`], [`loads`]) or
//! recursively over the frame tree ([`newton_euler`], [`composite_inertia`]) → [`couplings`]
//! → [`closures`] (with outputs) → [`Equations`]. Both formulations are derived for models up
//! to [`COMPARED_COORDINATES`] coordinates and the one with fewer operations is kept; larger
//! models take the recursive one, whose size grows linearly (`k`, `q`) or with the number of
//! entries (`M`) instead of a power higher.

pub mod closures;
pub mod columns;
pub mod composite_inertia;
pub mod couplings;
pub mod dynamics;
pub mod kinematics;
pub mod loads;
pub mod newton_euler;
pub mod prescribed;
pub mod symbols;
pub mod symmetric;
pub mod vector;

use mbs_spec::Model;

use crate::CodegenError;
use crate::symbolic::{Arena, ExprId, Program, SymbolId};
use kinematics::{Kinematics, VelocityForm};
pub use symbols::{Role, State, Symbols, parameter_values};
pub use symmetric::SymmetricEntries;

/// How the bodies' and loads' contributions to `M^b`, `k^b`, `q^b` are derived.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Formulation {
    /// d'Alembert's projection over each body's full Jacobian columns:
    /// `M^b = Σ_b J_bᵀ M_b J_b`, `k^b`, `q^b` likewise ([`dynamics`], [`loads`]); velocities
    /// from the columns. Smallest for shallow trees (its sums fold the most), but `O(N²)`
    /// for `k`, `q` and `O(N³)` for `M` on an `N`-link chain.
    Projection,
    /// Newton–Euler over the frame tree: velocities one step per frame, subtree wrenches
    /// projected onto each joint's columns ([`newton_euler`]), `M^b` by composite inertias
    /// ([`composite_inertia`]): `O(N)` for `k`, `q`, one projection per entry of `M`.
    Recursive,
}

impl Formulation {
    /// Lower-case name, as `mbs stats` prints it.
    pub fn name(self) -> &'static str {
        match self {
            Formulation::Projection => "projection",
            Formulation::Recursive => "recursive",
        }
    }
}

/// The spec elements of each entry of the upper triangle of `M^b` that has any, keyed
/// `(i, j)` with `i ≤ j`.
pub type MassSources = std::collections::BTreeMap<(usize, usize), Vec<String>>;

/// Models with at most this many open-loop coordinates are derived in both
/// [`Formulation`]s and keep the one with fewer operations after CSE; larger ones are
/// derived recursively only (there the projection is both larger and, being `O(N³)` in
/// nodes, slow to derive: the 50-link spatial chain is 71 MB of source that way).
pub const COMPARED_COORDINATES: usize = 20;

/// How the Jacobians of the residual `r = M ÿ + k − q` are emitted (the trait's
/// `residual_jacobians`, which linearization, modes and statics call).
///
/// The default is [`JacobianMode::ByTangents`]: exact, and its code is the size of the
/// residual, so compile time stays proportional to the model (the symbolic matrices are the
/// residual's size times `2 f^b + inputs`: 10 536 of 16 460 lines of a 20-link pendulum on a
/// cart, and 4× its compile time).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum JacobianMode {
    /// As symbolic matrices, one CSE program: fastest to evaluate (one pass), but their size
    /// is the residual's times `2 f^b + inputs`. Name `"symbolic"`.
    Symbolic,
    /// Column by column at run time from the emitted residual tangent (exact forward-mode
    /// derivatives): code the size of the residual, `2 f^b + inputs` tangent evaluations per
    /// call. Name `"tangents"`; the default.
    #[default]
    ByTangents,
    /// Not emitted at all, nor the residual tangent: the smallest code. The trait's
    /// `residual_jacobians` returns `ModelError::NotGenerated`, so linearization, modes and
    /// statics report that they need one of the other modes. Name `"none"`.
    Omitted,
}

impl JacobianMode {
    /// Every mode, in the order of [`JacobianMode::NAMES`].
    pub const ALL: [JacobianMode; 3] = [
        JacobianMode::Symbolic,
        JacobianMode::ByTangents,
        JacobianMode::Omitted,
    ];

    /// The names the attribute, the builder and the CLI take.
    pub const NAMES: [&'static str; 3] = ["symbolic", "tangents", "none"];

    /// The mode's name: `"symbolic"`, `"tangents"` or `"none"`.
    pub fn name(self) -> &'static str {
        match self {
            JacobianMode::Symbolic => "symbolic",
            JacobianMode::ByTangents => "tangents",
            JacobianMode::Omitted => "none",
        }
    }
}

impl std::str::FromStr for JacobianMode {
    type Err = String;

    /// Parse a mode name; the error lists the valid ones.
    fn from_str(name: &str) -> Result<Self, String> {
        (Self::ALL.into_iter())
            .find(|mode| mode.name() == name)
            .ok_or_else(|| {
                format!(
                    "unknown Jacobian mode `{name}`; expected one of \"symbolic\", \"tangents\", \"none\""
                )
            })
    }
}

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
    /// `M^b` (n × n), symmetric, stored by its entries that are not zero
    /// ([`SymmetricEntries`]; `to_rows` for the dense table of a small model).
    pub mass_matrix: SymmetricEntries,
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
    /// `c_t = ∂c/∂t` (nc): the closures' motion with the prescribed coordinates, so that
    /// `C ẏ^b + c_t = 0` (all zero unless [`Equations::closures_depend_on_time`]).
    pub closing_rate: Vec<ExprId>,
    /// Output components (no), in the model's order, each output's components x(, y), z.
    pub outputs: Vec<ExprId>,
    /// Potential energy of gravity and of the springs (J).
    pub potential_energy: ExprId,
    /// The model's size `ℓ` (m), in the parameters: the largest distance of a point or frame
    /// origin from the world origin at the reference configuration (prescribed motions at
    /// `t = 0`); the loop closures scale their Newton tolerance by it.
    pub characteristic_length: ExprId,
    /// The residual `r = M ÿ + k − q` (n).
    pub residual: Vec<ExprId>,
    /// Its tangent `(∂r/∂y^b) δy + (∂r/∂ẏ^b) δẏ + (∂r/∂u) δu` (n), in the tangent symbols
    /// of [`Symbols`]: one forward-mode pass, the size of the residual itself. Empty in
    /// [`JacobianMode::Omitted`].
    pub residual_tangent: Vec<ExprId>,
    /// How the residual Jacobians are emitted; the three matrices below are empty unless
    /// [`JacobianMode::Symbolic`].
    pub jacobian_mode: JacobianMode,
    /// The formulation the bodies and loads were derived in.
    pub formulation: Formulation,
    /// The operation counts (after CSE, of `M^b`, `k^b`, `q^b`, `c`, `C`, `γ`, outputs and
    /// energy together) of each formulation that was derived, in the order tried.
    pub formulation_ops: Vec<(Formulation, u64)>,
    /// `∂(M ÿ + k − q)/∂y^b` (n × n).
    pub d_coordinates: Vec<Vec<ExprId>>,
    /// `∂(M ÿ + k − q)/∂ẏ^b` (n × n).
    pub d_velocities: Vec<Vec<ExprId>>,
    /// `∂(M ÿ + k − q)/∂u` (n × nu).
    pub d_inputs: Vec<Vec<ExprId>>,
    /// The spec elements that contribute to each `M^b` entry of the upper triangle, keyed
    /// `(i, j)` with `i ≤ j`; entries without any are absent (sparse: a diagonal `M^b` of
    /// 10 000 bodies has 10⁴ entries here, not 10⁸). See [`Equations::mass_matrix_sources`].
    pub mass_matrix_sources: MassSources,
    /// The spec elements that contribute to each `k^b` entry.
    pub k_sources: Vec<Vec<String>>,
    /// The spec elements that contribute to each `q^b` entry.
    pub q_sources: Vec<Vec<String>>,
    /// The closure (and axis) each row of `c` comes from.
    pub c_sources: Vec<String>,
    /// The name of each output component, e.g. `a_cabin_x`.
    pub output_names: Vec<String>,
    /// The parameter-only subexpressions hoisted out of everything above except the
    /// characteristic length (a function of the parameters alone), by
    /// [`crate::symbolic::hoist::hoist`]: the definition of each, in the parameter symbols;
    /// the expressions above read them as the symbols of role [`Role::ParameterConstant`].
    /// The emitted code computes them once per parameter set (the prepared parameters).
    pub parameter_constants: Vec<ExprId>,
}

impl Equations {
    /// Derive everything for `model`.
    pub fn derive(model: &Model) -> Result<Self, CodegenError> {
        Self::derive_with(model, None)
    }

    /// Derive everything for `model`, with the residual Jacobians emitted as `mode` says
    /// (`None`: the default, [`JacobianMode::ByTangents`]).
    pub fn derive_with(model: &Model, mode: Option<JacobianMode>) -> Result<Self, CodegenError> {
        Self::derive_in(model, mode, None)
    }

    /// Derive everything for `model` in `formulation`, or (for `None`) in the one with fewer
    /// operations ([`COMPARED_COORDINATES`]); the residual Jacobians as in
    /// [`Equations::derive_with`].
    pub fn derive_in(
        model: &Model,
        mode: Option<JacobianMode>,
        formulation: Option<Formulation>,
    ) -> Result<Self, CodegenError> {
        let candidates: &[Formulation] = match formulation {
            Some(Formulation::Projection) => &[Formulation::Projection],
            Some(Formulation::Recursive) => &[Formulation::Recursive],
            None if model.coordinates.len() <= COMPARED_COORDINATES => {
                &[Formulation::Projection, Formulation::Recursive]
            }
            None => &[Formulation::Recursive],
        };
        // Symbolic residual Jacobians are compared too: they are most of the code then, and a
        // form with a smaller residual can have larger derivatives (spatial_bushings).
        let with_jacobians = mode.unwrap_or_default() == JacobianMode::Symbolic;
        let mut best: Option<(Result<Equations, Derivation<'_>>, u64)> = None;
        let mut tried = Vec::new();
        for &candidate in candidates {
            let mut derivation = Derivation::run(model, candidate)?;
            let (derived, ops) = if candidates.len() == 1 {
                (Err(derivation), 0)
            } else if with_jacobians {
                let ops = derivation.operations();
                let equations = derivation.finish(mode);
                let jacobians = jacobian_operations(&equations);
                (Ok(equations), ops + jacobians)
            } else {
                let ops = derivation.operations();
                (Err(derivation), ops)
            };
            tried.push((candidate, ops));
            // Ties keep the projection (tried first): the emitted code stays as it was.
            if best.as_ref().is_none_or(|(_, b)| ops < *b) {
                best = Some((derived, ops));
            }
        }
        let (derived, _) = best.expect("at least one formulation");
        let mut equations = derived.unwrap_or_else(|derivation| derivation.finish(mode));
        if candidates.len() > 1 {
            equations.formulation_ops = tried;
        }
        Ok(equations)
    }

    /// `f^b`
    pub fn open_dofs(&self) -> usize {
        self.k.len()
    }

    /// The spec elements that contribute to `M^b[i][j]` (either order of `i`, `j`; empty
    /// if none).
    pub fn mass_matrix_sources(&self, i: usize, j: usize) -> &[String] {
        self.mass_matrix_sources
            .get(&(i.min(j), i.max(j)))
            .map_or(&[], Vec::as_slice)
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
        let constants = self.parameter_constant_values(state);
        program.eval(&|s| self.symbol_value(state, &constants, s), &mut out);
        out
    }

    /// The values of the [`Equations::parameter_constants`] at `state`'s parameters.
    pub fn parameter_constant_values(&self, state: &State) -> Vec<f64> {
        (self.parameter_constants.iter())
            .map(|&d| self.arena.eval(d, &|s| state.value(&self.symbols, s)))
            .collect()
    }

    /// The value of `symbol` at `state`, the parameter constants given as `constants`
    /// ([`Equations::parameter_constant_values`]).
    pub fn symbol_value(&self, state: &State, constants: &[f64], symbol: SymbolId) -> f64 {
        match self.symbols.role(symbol) {
            Some(Role::ParameterConstant(i)) => constants.get(i).copied().unwrap_or(f64::NAN),
            _ => state.value(&self.symbols, symbol),
        }
    }

    /// Hoist the parameter-only parts out of every expression the functions emit
    /// ([`Equations::parameter_constants`]).
    fn hoist_parameter_constants(&mut self) {
        let mut roots: Vec<ExprId> = Vec::new();
        self.update_emitted(|e| {
            roots.push(e);
            e
        });
        let symbols = &self.symbols;
        let is_parameter = |s: SymbolId| matches!(symbols.role(s), Some(Role::Parameter(_)));
        let hoisting =
            crate::symbolic::hoist::hoist(&mut self.arena, &roots, &is_parameter, &|i| {
                format!("p.__h[{i}]")
            });
        let mut new = hoisting.roots.into_iter();
        self.update_emitted(|e| new.next().unwrap_or(e));
        self.symbols
            .add_parameter_constants(hoisting.constants.iter().map(|&(s, _)| s));
        self.parameter_constants = hoisting.constants.into_iter().map(|(_, d)| d).collect();
    }

    /// Replace every expression the functions emit (all but the characteristic length, a
    /// function of the parameters alone) by `f` of it, always in the same order.
    fn update_emitted(&mut self, mut f: impl FnMut(ExprId) -> ExprId) {
        self.mass_matrix.update(&mut f);
        for v in [
            &mut self.k,
            &mut self.q,
            &mut self.c,
            &mut self.gamma,
            &mut self.closing_rate,
            &mut self.outputs,
            &mut self.residual,
            &mut self.residual_tangent,
        ] {
            v.iter_mut().for_each(|e| *e = f(*e));
        }
        self.potential_energy = f(self.potential_energy);
        for matrix in [
            &mut self.closing_jacobian,
            &mut self.d_coordinates,
            &mut self.d_velocities,
            &mut self.d_inputs,
        ] {
            matrix.iter_mut().flatten().for_each(|e| *e = f(*e));
        }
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

    /// Add `term` to entry `i` without crediting a source; exact zeros are dropped.
    pub(crate) fn push(&mut self, arena: &Arena, i: usize, term: ExprId) {
        if !arena.is_zero(term) {
            self.terms[i].push(term);
        }
    }

    /// Credit `source` for entry `i` (once).
    pub(crate) fn credit(&mut self, i: usize, source: &str) {
        if !self.sources[i].iter().any(|s| s == source) {
            self.sources[i].push(source.to_owned());
        }
    }

    /// The sums so far (built in the arena; the same nodes [`Accumulator::finish`] returns).
    fn sums(&self, arena: &mut Arena) -> Vec<ExprId> {
        self.terms.iter().map(|t| vector::sum(arena, t)).collect()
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
    pub(crate) formulation: Formulation,
    pub(crate) arena: Arena,
    pub(crate) symbols: Symbols,
    pub(crate) model: &'m Model,
    pub(crate) kinematics: Kinematics,
    pub(crate) mass_matrix: SymmetricEntries,
    pub(crate) mass_sources: MassSources,
    pub(crate) k: Accumulator,
    pub(crate) q: Accumulator,
    pub(crate) energy: Vec<ExprId>,
    pub(crate) c: Vec<ExprId>,
    pub(crate) closing_jacobian: Vec<Vec<ExprId>>,
    pub(crate) gamma: Vec<ExprId>,
    pub(crate) closing_rate: Vec<ExprId>,
    pub(crate) c_names: Vec<String>,
    pub(crate) outputs: Vec<ExprId>,
    pub(crate) output_names: Vec<String>,
    pub(crate) characteristic_length: ExprId,
    /// `(δ, δ̇)` of every coupling whose deflection a load reads, by index in
    /// `Model::couplings` (see [`loads`]).
    pub(crate) deflections: std::collections::BTreeMap<usize, (ExprId, ExprId)>,
}

impl Derivation<'_> {
    /// `ℓ = max |r|` over the frame origins and points at the reference configuration (the
    /// coordinates replaced by their reference values; prescribed motions at `t = 0` in
    /// [`Derivation::substitute_prescribed`]).
    fn add_characteristic_length(&mut self) {
        let model = self.model;
        let reference: std::collections::BTreeMap<_, _> = (self.symbols.coordinates.iter())
            .zip(&model.coordinates)
            .map(|(&y, c)| (y, self.arena.num(c.reference)))
            .collect();
        let positions: Vec<vector::Vec3> = (0..model.frames.len())
            .map(|k| self.kinematics.frame(mbs_spec::FrameId(k)).position)
            .chain(
                (0..model.points.len())
                    .map(|k| self.kinematics.point(mbs_spec::PointId(k)).position),
            )
            .collect();
        // `sqrt(max |r|²)`: one root; origins that stay at the world origin are left out.
        let mut largest: Option<ExprId> = None;
        for r in positions {
            let squared = vector::dot(&mut self.arena, &r, &r);
            let squared = self.arena.substitute(squared, &reference);
            if self.arena.is_zero(squared) {
                continue;
            }
            largest = Some(match largest {
                Some(l) => self.arena.max(l, squared),
                None => squared,
            });
        }
        self.characteristic_length = match largest {
            Some(l) => self.arena.sqrt(l),
            None => self.arena.zero(),
        };
    }
}

impl<'m> Derivation<'m> {
    /// Derive `M^b`, `k^b`, `q^b`, closures and outputs of `model` in `formulation`.
    fn run(model: &'m Model, formulation: Formulation) -> Result<Self, CodegenError> {
        let mut arena = Arena::new();
        let symbols = Symbols::new(&mut arena, model);
        let velocities = match formulation {
            Formulation::Projection => VelocityForm::FromColumns,
            Formulation::Recursive => VelocityForm::Recursive,
        };
        let velocities = prescribed::velocity_form(model, velocities);
        let kinematics = Kinematics::derive(&mut arena, &symbols, model, velocities);
        let n = model.coordinates.len();
        let zero = arena.zero();
        let mut derivation = Derivation {
            formulation,
            arena,
            symbols,
            model,
            kinematics,
            mass_matrix: SymmetricEntries::new(n, zero),
            mass_sources: MassSources::new(),
            k: Accumulator::new(n),
            q: Accumulator::new(n),
            energy: Vec::new(),
            c: Vec::new(),
            closing_jacobian: Vec::new(),
            gamma: Vec::new(),
            closing_rate: Vec::new(),
            c_names: Vec::new(),
            outputs: Vec::new(),
            output_names: output_component_names(model),
            characteristic_length: zero,
            deflections: std::collections::BTreeMap::new(),
        };
        match formulation {
            Formulation::Projection => {
                derivation.add_bodies();
                derivation.add_couplings()?;
                derivation.add_loads();
            }
            Formulation::Recursive => {
                derivation.add_bodies_and_loads_recursively();
                derivation.add_couplings()?;
            }
        }
        derivation.substitute_kinematic()?;
        derivation.add_closures()?;
        derivation.add_outputs();
        derivation.add_closing_rates();
        derivation.add_characteristic_length();
        derivation.substitute_prescribed();
        Ok(derivation)
    }

    /// Operations after CSE of everything derived so far (what the formulations are
    /// compared by).
    fn operations(&mut self) -> u64 {
        let mut roots: Vec<ExprId> = Vec::new();
        roots.extend(self.mass_matrix.upper().map(|(_, _, e)| e));
        roots.extend(self.k.sums(&mut self.arena));
        roots.extend(self.q.sums(&mut self.arena));
        roots.extend_from_slice(&self.c);
        roots.extend(self.closing_jacobian.iter().flatten().copied());
        roots.extend_from_slice(&self.gamma);
        roots.extend_from_slice(&self.closing_rate);
        roots.extend_from_slice(&self.outputs);
        let energy = vector::sum(&mut self.arena, &self.energy);
        roots.push(energy);
        Program::new(&self.arena, &roots).op_counts_after().total()
    }

    fn finish(self, mode: Option<JacobianMode>) -> Equations {
        let Derivation {
            formulation,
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
            closing_rate,
            c_names,
            outputs,
            output_names,
            characteristic_length,
            ..
        } = self;
        let (k, k_sources) = k.finish(&mut arena);
        let (q, q_sources) = q.finish(&mut arena);
        let potential_energy = vector::sum(&mut arena, &energy);
        let n = model.coordinates.len();

        // Residual r = M ÿ + k − q and its Jacobians.
        let residual: Vec<ExprId> = (0..n)
            .map(|i| {
                // Structural zeros are not stored: a diagonal M^b costs one term per row.
                let mut terms: Vec<ExprId> = (mass_matrix.row(i))
                    .map(|(j, entry)| {
                        let ydd = arena.var(symbols.accelerations[j]);
                        vector::mul(&mut arena, entry, ydd)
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
        let mut seeds = Vec::new();
        for (coordinates, tangents) in [
            (&symbols.coordinates, &symbols.coordinate_tangents),
            (&symbols.velocities, &symbols.velocity_tangents),
            (&symbols.inputs, &symbols.input_tangents),
        ] {
            for (&s, &ds) in coordinates.iter().zip(tangents.iter()) {
                seeds.push((s, arena.var(ds)));
            }
        }
        let jacobian_mode = mode.unwrap_or_default();
        let residual_tangent = if jacobian_mode == JacobianMode::Omitted {
            Vec::new()
        } else {
            arena.tangents(&residual, &seeds)
        };
        let jacobian = |arena: &mut Arena, wrt: &[crate::symbolic::SymbolId]| -> Vec<Vec<ExprId>> {
            if jacobian_mode != JacobianMode::Symbolic {
                return Vec::new();
            }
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

        let mut equations = Equations {
            arena,
            symbols,
            mass_matrix,
            k,
            q,
            c,
            closing_jacobian,
            gamma,
            closing_rate,
            outputs,
            potential_energy,
            characteristic_length,
            residual,
            residual_tangent,
            jacobian_mode,
            formulation,
            formulation_ops: vec![(formulation, 0)],
            d_coordinates,
            d_velocities,
            d_inputs,
            mass_matrix_sources: mass_sources,
            k_sources,
            q_sources,
            c_sources: c_names,
            output_names,
            parameter_constants: Vec::new(),
        };
        equations.hoist_parameter_constants();
        equations
    }
}

/// Operations after CSE of the symbolic residual Jacobians (0 in the other modes).
fn jacobian_operations(equations: &Equations) -> u64 {
    let roots: Vec<ExprId> = [
        &equations.d_coordinates,
        &equations.d_velocities,
        &equations.d_inputs,
    ]
    .into_iter()
    .flatten()
    .flatten()
    .copied()
    .collect();
    Program::new(&equations.arena, &roots)
        .op_counts_after()
        .total()
}

/// The line `mbs stats` prints about the formulation: which one was kept and, when both were
/// derived, each one's operation count, e.g.
/// `formulation: recursive (ops after CSE: projection 2411, recursive 1342)`.
pub fn formulation_summary(equations: &Equations) -> String {
    let mut line = format!("formulation: {}", equations.formulation.name());
    if equations.formulation_ops.len() > 1 {
        let counts: Vec<String> = (equations.formulation_ops.iter())
            .map(|(f, ops)| format!("{} {ops}", f.name()))
            .collect();
        line.push_str(&format!(" (ops after CSE: {})", counts.join(", ")));
    } else {
        line.push_str(&format!(
            " (the only one derived: more than {COMPARED_COORDINATES} coordinates, or asked for)"
        ));
    }
    line
}

/// The `residual_jacobians` row of `mbs stats` when they are not a program of their own:
/// how they are computed instead (`None` for [`JacobianMode::Symbolic`], whose program has its
/// own row of operation counts).
pub fn jacobian_summary(equations: &Equations) -> Option<String> {
    let columns = 2 * equations.open_dofs() + equations.symbols.inputs.len();
    match equations.jacobian_mode {
        JacobianMode::Symbolic => None,
        JacobianMode::ByTangents => Some(format!(
            "{:<20} by tangents (--jacobians tangents): {columns} calls of residual_tangent",
            "residual_jacobians"
        )),
        JacobianMode::Omitted => Some(format!(
            "{:<20} not generated (--jacobians none), nor residual_tangent",
            "residual_jacobians"
        )),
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

#[cfg(test)]
mod tests {
    use super::*;

    fn load(relative: &str) -> Model {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(relative);
        mbs_spec::load(&path).unwrap_or_else(|d| panic!("{relative}: {d}"))
    }

    #[test]
    fn jacobian_mode_names_round_trip_and_unknown_ones_are_listed() {
        for (mode, name) in JacobianMode::ALL.into_iter().zip(JacobianMode::NAMES) {
            assert_eq!(mode.name(), name);
            assert_eq!(name.parse::<JacobianMode>(), Ok(mode));
        }
        let error = "fast".parse::<JacobianMode>().unwrap_err();
        assert!(
            JacobianMode::NAMES.iter().all(|n| error.contains(n)),
            "{error}"
        );
        assert_eq!(JacobianMode::default(), JacobianMode::ByTangents);
    }

    #[test]
    fn each_jacobian_mode_derives_what_it_emits() {
        let model = load("../tests/specs/double_pendulum.toml");
        let n = model.coordinates.len();
        let derive = |mode| Equations::derive_with(&model, mode).unwrap();
        let default = derive(None);
        assert_eq!(default.jacobian_mode, JacobianMode::ByTangents);
        assert_eq!(default.residual_tangent.len(), n);
        assert!(default.d_coordinates.is_empty() && default.d_velocities.is_empty());
        let symbolic = derive(Some(JacobianMode::Symbolic));
        assert_eq!(symbolic.d_coordinates.len(), n);
        assert_eq!(symbolic.d_velocities.len(), n);
        let omitted = derive(Some(JacobianMode::Omitted));
        assert!(omitted.residual_tangent.is_empty() && omitted.d_coordinates.is_empty());
        // The equations themselves do not depend on the mode.
        assert_eq!(omitted.residual.len(), n);
    }

    #[test]
    fn the_formulation_with_fewer_operations_is_kept_and_both_are_reported() {
        let model = load("../tests/specs/double_pendulum.toml");
        let equations = Equations::derive(&model).unwrap();
        let counts = &equations.formulation_ops;
        assert_eq!(
            counts.iter().map(|(f, _)| *f).collect::<Vec<_>>(),
            [Formulation::Projection, Formulation::Recursive]
        );
        let best = counts.iter().map(|(_, ops)| *ops).min().unwrap();
        let kept = counts
            .iter()
            .find(|(f, _)| *f == equations.formulation)
            .unwrap();
        assert_eq!(kept.1, best);
        assert!(best > 0);
        let line = formulation_summary(&equations);
        assert!(
            line.contains("projection") && line.contains("recursive"),
            "{line}"
        );
        // Asked for one: only that one is derived.
        let recursive = Equations::derive_in(&model, None, Some(Formulation::Recursive)).unwrap();
        assert_eq!(recursive.formulation, Formulation::Recursive);
        assert_eq!(recursive.formulation_ops.len(), 1);
    }
}
