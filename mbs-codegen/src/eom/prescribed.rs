//! Prescribed (rheonomic) coordinates in the derivation ([`mbs_spec::PrescribedCoordinate`]).
//!
//! A prescribed coordinate `y_p(t)` is not an entry of `y^b`. It is derived as a kinematic
//! symbol of its own with a velocity `ẏ_p` and an acceleration `ÿ_p`:
//! - the kinematics add its rates to the joints' (`ḋ += ∂d/∂y_p ẏ_p`, `w += u ∂θ/∂y_p ẏ_p`)
//!   and differentiate along it ([`kinematic_pairs`]: `y_p → ẏ_p → ÿ_p`), so the local
//!   accelerations (`J̇ ẏ` of the free coordinates) also hold `J_p ÿ_p` and every velocity
//!   product with `ẏ_p`; the Jacobian columns stay those of the free coordinates;
//! - a coupling's deflection rate adds `∂δ/∂y_p ẏ_p` ([`Derivation::with_prescribed_rate`]);
//! - so `M^b` is over the free coordinates only, and `k^b` holds `M_fp ÿ_p` and the velocity
//!   terms (d'Alembert over the free columns of the full acceleration);
//! - finally ([`Derivation::substitute_prescribed`]) the three symbols are replaced by the
//!   motion: `y_p(t)` and its exact time derivatives, taken symbolically (`diff` by `t`), or
//!   the spec's given velocity and acceleration. This happens before the residual Jacobians,
//!   so `∂r/∂u` sees inputs that enter through a given motion.
//!
//! The closures on frames a prescribed coordinate moves depend on time: `c(y^b, t)`, their
//! `c_t = Σ_p ∂c/∂y_p ẏ_p` ([`Derivation::add_closing_rates`]), and a `γ` that differentiates
//! along the prescribed chain too (the point and distance closures through the kinematics'
//! accelerations, the others in `closures.rs`). Outputs on such frames depend on `t` and `u`.
//!
//! The potential energy has no `t` or `u` argument: there the motion is taken at `t = 0`,
//! `u = 0` (a rheonomic model does not conserve energy; the generic solver does the same).
//! A model without prescribed coordinates goes through none of this (every hook returns its
//! input unchanged), so its emitted code is unchanged.

use std::collections::BTreeMap;

use mbs_spec::Model;

use super::Derivation;
use super::kinematics::VelocityForm;
use super::symbols::Symbols;
use super::vector::{self, Vec3};
use crate::symbolic::{Arena, ExprId, SymbolId};

/// The symbols `[y_p, ẏ_p, ÿ_p]` of every prescribed coordinate of `model`, in order. They
/// have no [`super::Role`]: they never reach emitted code.
pub fn intern(arena: &mut Arena, model: &Model) -> Vec<[SymbolId; 3]> {
    (model.prescribed.iter())
        .map(|p| ["yp", "ypd", "ypdd"].map(|prefix| arena.symbol(&format!("{prefix}.{}", p.name))))
        .collect()
}

/// The chain of [`Arena::time_derivative`] in the kinematics: `pairs`, the `(y_i, ẏ_i)` of the free
/// coordinates (their `ÿ` parts are in `J ÿ`), then `(y_p, ẏ_p)` and `(ẏ_p, ÿ_p)` of the
/// prescribed ones (whose acceleration is known).
pub fn kinematic_pairs(
    symbols: &Symbols,
    mut pairs: Vec<(SymbolId, SymbolId)>,
) -> Vec<(SymbolId, SymbolId)> {
    for &[y, yd, ydd] in &symbols.prescribed {
        pairs.push((y, yd));
        pairs.push((yd, ydd));
    }
    pairs
}

/// Velocities from the Jacobian columns miss the prescribed rates, so a model with
/// prescribed coordinates composes them recursively (the same values otherwise).
pub fn velocity_form(model: &Model, form: VelocityForm) -> VelocityForm {
    if model.prescribed.is_empty() {
        form
    } else {
        VelocityForm::Recursive
    }
}

/// `rate + Σ_p ∂e/∂y_p ẏ_p`, per component (`rate` itself without prescribed coordinates).
pub fn add_rates(arena: &mut Arena, symbols: &Symbols, e: &Vec3, rate: Vec3) -> Vec3 {
    let mut total = rate;
    for &[y, yd, _] in &symbols.prescribed {
        if e.iter().any(|&c| arena.depends_on(c, y)) {
            let v = arena.var(yd);
            let partial = e.map(|c| arena.diff(c, y));
            let term = vector::scale(arena, v, &partial);
            total = vector::vadd(arena, &total, &term);
        }
    }
    total
}

/// The relative angular velocity of one elementary rotation through the prescribed
/// coordinates: `sum + axis Σ_p ∂θ/∂y_p ẏ_p` (`sum` unchanged where `θ` mentions none).
pub fn rotation_rate(
    arena: &mut Arena,
    symbols: &Symbols,
    angle: ExprId,
    axis: &Vec3,
    sum: Option<Vec3>,
) -> Option<Vec3> {
    let zero = [arena.zero(); 3];
    let rate = add_rates(arena, symbols, &[angle, angle, angle], zero);
    if vector::is_zero(arena, &rate) {
        return sum;
    }
    // All three components of `rate` are `Σ_p ∂θ/∂y_p ẏ_p`.
    let column = vector::scale(arena, rate[0], axis);
    Some(match sum {
        Some(s) => vector::vadd(arena, &s, &column),
        None => column,
    })
}

/// `w + w_p` where the prescribed coordinates turn the joint.
pub fn with_rate(arena: &mut Arena, w: Vec3, prescribed: Option<Vec3>) -> Vec3 {
    match prescribed {
        Some(p) => vector::vadd(arena, &w, &p),
        None => w,
    }
}

impl Derivation<'_> {
    /// A coupling's deflection rate with the prescribed coordinates' part:
    /// `rate + Σ_p ∂δ/∂y_p ẏ_p`.
    pub(super) fn with_prescribed_rate(&mut self, rate: ExprId, delta: ExprId) -> ExprId {
        let zero = self.arena.zero();
        let [total, _, _] = add_rates(
            &mut self.arena,
            &self.symbols,
            &[delta, zero, zero],
            [rate, zero, zero],
        );
        total
    }

    /// `c_t = Σ_p ∂c/∂y_p ẏ_p` of every closing condition (zeros without prescribed
    /// coordinates): with `c(y^b, y_p(t))`, the velocity constraint is `C ẏ^b + c_t = 0`.
    pub(super) fn add_closing_rates(&mut self) {
        let zero = self.arena.zero();
        self.closing_rate = (self.c.iter())
            .map(|&c| {
                let [rate, _, _] =
                    add_rates(&mut self.arena, &self.symbols, &[c, zero, zero], [zero; 3]);
                rate
            })
            .collect();
    }

    /// Replace `y_p`, `ẏ_p`, `ÿ_p` by the motion in everything derived (`M^b`, `k^b`, `q^b`,
    /// the closures (`c(y^b, t)`, `C`, `c_t`, `γ`: validation admits only motions of `t` and
    /// parameters there), the outputs (`t`, `u`), and the energy at `t = 0`, `u = 0`).
    pub(super) fn substitute_prescribed(&mut self) {
        if self.model.prescribed.is_empty() {
            return;
        }
        let arena = &mut self.arena;
        let symbols = &self.symbols;
        let t = symbols.time;
        let mut motion = BTreeMap::new();
        let mut at_start = BTreeMap::new();
        let mut start_values = BTreeMap::new();
        start_values.insert(t, arena.zero());
        for &u in &symbols.inputs {
            start_values.insert(u, arena.zero());
        }
        for (p, &[y, yd, ydd]) in self.model.prescribed.iter().zip(&symbols.prescribed) {
            let position = symbols.convert(arena, &p.position);
            let (velocity, acceleration) = match &p.derivatives {
                Some([v, a]) => (symbols.convert(arena, v), symbols.convert(arena, a)),
                None => {
                    let v = arena.diff(position, t);
                    (v, arena.diff(v, t))
                }
            };
            motion.insert(y, position);
            motion.insert(yd, velocity);
            motion.insert(ydd, acceleration);
            let initial = arena.substitute(position, &start_values);
            at_start.insert(y, initial);
        }
        let apply = |arena: &mut Arena, e: &mut ExprId, map: &BTreeMap<SymbolId, ExprId>| {
            *e = arena.substitute(*e, map);
        };
        // The upper triangle row by row: the order in which the full rows first met each
        // distinct entry, so the arena grows as it did with a dense table.
        self.mass_matrix.update(|e| arena.substitute(e, &motion));
        for terms in self.k.terms.iter_mut().chain(self.q.terms.iter_mut()) {
            for e in terms.iter_mut() {
                apply(arena, e, &motion);
            }
        }
        let derived = (self.c.iter_mut())
            .chain(self.closing_jacobian.iter_mut().flatten())
            .chain(self.gamma.iter_mut())
            .chain(self.closing_rate.iter_mut())
            .chain(self.outputs.iter_mut());
        for e in derived {
            apply(arena, e, &motion);
        }
        for e in &mut self.energy {
            apply(arena, e, &at_start);
        }
        apply(arena, &mut self.characteristic_length, &at_start);
    }
}
