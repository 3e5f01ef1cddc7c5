//! Applied loads into `q^b`: a force `F` at point `P` contributes `J_T,Pᵀ F`, a torque `T` on
//! frame `K` contributes `J_R,Kᵀ T` (world components, turned from the load's axes), each
//! reaction the same with the opposite sign at its own point or frame.
//!
//! The named kinematic quantities a load may read ([`mbs_spec::Kinematic`]: a coupling's
//! deflection and its rate, a point's position and velocity) enter as placeholder symbols
//! ([`super::Symbols::kinematic`]); once the couplings are derived,
//! [`Derivation::substitute_kinematic`] replaces them by the derivation's own expressions: the
//! `δ` and `δ̇` the coupling's spring-damper uses, the point's world position and velocity
//! from the kinematics. So a law on `deflection(s)` is exactly the law on the expression of
//! the coordinates, its derivatives (residual Jacobians, tangents) follow from the arena, and
//! the prescribed motions in them are substituted afterwards like everywhere else.

use std::collections::BTreeMap;

use mbs_spec::{Kinematic, Load};

use super::Derivation;
use super::columns::Columns;
use super::vector;
use crate::CodegenError;

impl Derivation<'_> {
    /// Add every load to `q^b`.
    pub(super) fn add_loads(&mut self) {
        let model = self.model;
        for load in &model.loads {
            let arena = &mut self.arena;
            let (components, axes) = match load {
                Load::Force {
                    components, axes, ..
                }
                | Load::Torque {
                    components, axes, ..
                } => (components, axes),
            };
            let local = self.symbols.convert3(arena, components);
            let world = vector::mat_vec(arena, &self.kinematics.frame(*axes).rotation, &local);
            let (action, reaction): (&Columns, Option<&Columns>) = match load {
                Load::Force {
                    point, reaction, ..
                } => (
                    &self.kinematics.point(*point).translational,
                    reaction.map(|r| &self.kinematics.point(r).translational),
                ),
                Load::Torque {
                    frame, reaction, ..
                } => (
                    &self.kinematics.frame(*frame).rotational,
                    reaction.map(|r| &self.kinematics.frame(r).rotational),
                ),
            };
            let source = format!("load `{}`", load.name());
            for i in 0..model.coordinates.len() {
                if let Some(column) = &action[i] {
                    let work = vector::dot(arena, column, &world);
                    self.q.add(arena, i, work, &source);
                }
                if let Some(Some(column)) = reaction.map(|r| &r[i]) {
                    let work = vector::dot(arena, column, &world);
                    let work = arena.neg(work);
                    self.q.add(
                        arena,
                        i,
                        work,
                        &format!("reaction of load `{}`", load.name()),
                    );
                }
            }
        }
    }
}

impl Derivation<'_> {
    /// Replace the placeholders of the named kinematic quantities in `k^b` and `q^b` (the
    /// loads' terms, in either formulation) by their expressions; nothing to do where no load
    /// reads one.
    pub(super) fn substitute_kinematic(&mut self) -> Result<(), CodegenError> {
        if self.symbols.kinematic.is_empty() {
            return Ok(());
        }
        let mut map = BTreeMap::new();
        for (&quantity, &placeholder) in &self.symbols.kinematic {
            let value =
                match quantity {
                    Kinematic::Deflection(c) => self.deflections.get(&c.0).map(|d| d.0),
                    Kinematic::DeflectionRate(c) => self.deflections.get(&c.0).map(|d| d.1),
                    Kinematic::Position(p, axis) => (self.kinematics.points.get(p.0))
                        .and_then(|k| k.position.get(axis).copied()),
                    Kinematic::Velocity(p, axis) => (self.kinematics.points.get(p.0))
                        .and_then(|k| k.velocity.get(axis).copied()),
                };
            let Some(value) = value else {
                let element = match quantity {
                    Kinematic::Deflection(c) | Kinematic::DeflectionRate(c) => (self.model)
                        .couplings
                        .get(c.0)
                        .map_or_else(|| format!("coupling #{}", c.0), |k| k.name().to_owned()),
                    Kinematic::Position(p, _) | Kinematic::Velocity(p, _) => {
                        format!("point #{}", p.0)
                    }
                };
                return Err(CodegenError::Unsupported {
                    element,
                    reason: "a load reads a kinematic quantity it does not have (a deflection \
                             needs a point-to-point, coordinate or planar rotational coupling)"
                        .to_owned(),
                });
            };
            map.insert(placeholder, value);
        }
        let arena = &mut self.arena;
        for terms in self.k.terms.iter_mut().chain(self.q.terms.iter_mut()) {
            for e in terms.iter_mut() {
                *e = arena.substitute(*e, &map);
            }
        }
        Ok(())
    }
}
