//! Applied loads into `q^b`: a force `F` at point `P` contributes `J_T,Pᵀ F`, a torque `T` on
//! frame `K` contributes `J_R,Kᵀ T` (world components, turned from the load's axes), each
//! reaction the same with the opposite sign at its own point or frame.

use mbs_spec::Load;

use super::Derivation;
use super::columns::Columns;
use super::vector;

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
