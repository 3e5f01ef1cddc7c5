//! Newton–Euler per body, projected with d'Alembert onto the open-loop coordinates:
//! `M^b = Σ J_Tᵀ m J_T + J_Rᵀ I J_R` (each distinct entry once, summed only over the bodies
//! that move with both coordinates), the inertial part of `k^b`
//! (`Σ J_Tᵀ m J̇_T ẏ + J_Rᵀ (I J̇_R ẏ + ω × I ω)`), and gravity in `q^b`.

use mbs_spec::Body;

use super::Derivation;
use super::columns::Columns;
use super::kinematics::{Kinematics, fixed_point};
use super::symbols::Symbols;
use super::vector::{self, Vec3};
use crate::symbolic::{Arena, ExprId};

/// Mass, inertia and kinematics of one body, in the form the projections need.
struct BodyTerms {
    mass: ExprId,
    /// Non-zero columns of `J_T` of the CoG, by coordinate.
    translational: Columns,
    /// Non-zero columns of `J_R`, by coordinate.
    rotational: Columns,
    /// `I_w J_R[:,i]` (world inertia about the CoG times the column).
    inertia_rotational: Columns,
    /// `m a_C` with the local acceleration of the CoG (N).
    inertial_force: Vec3,
    /// `I_w α + ω × I_w ω` with the local angular acceleration (N m).
    inertial_torque: Vec3,
    /// `m g` (N).
    weight: Vec3,
    /// World position of the CoG (m).
    cog: Vec3,
}

fn body_terms(
    arena: &mut Arena,
    symbols: &Symbols,
    kinematics: &Kinematics,
    gravity: &Vec3,
    body: &Body,
) -> BodyTerms {
    let frame = kinematics.frame(body.frame);
    let offset = symbols.convert3(arena, &body.cog);
    let cog = fixed_point(arena, frame, body.frame, &offset);
    let mass = symbols.convert(arena, &body.mass);
    let entries = [0, 1, 2, 3, 4, 5].map(|i| symbols.convert(arena, &body.inertia[i]));
    let local = vector::inertia_tensor(&entries);
    let r = frame.rotation;
    let rt = vector::transpose(&r);
    let ri = vector::mat_mul(arena, &r, &local);
    let world = vector::mat_mul(arena, &ri, &rt);

    let inertia_rotational = (frame.rotational.iter())
        .map(|c| c.map(|c| vector::mat_vec(arena, &world, &c)))
        .collect();
    let inertial_force = vector::scale(arena, mass, &cog.acceleration);
    let i_alpha = vector::mat_vec(arena, &world, &frame.angular_acceleration);
    let i_omega = vector::mat_vec(arena, &world, &frame.angular_velocity);
    let gyroscopic = vector::cross(arena, &frame.angular_velocity, &i_omega);
    BodyTerms {
        mass,
        translational: cog.translational.clone(),
        rotational: frame.rotational.clone(),
        inertia_rotational,
        inertial_force,
        inertial_torque: vector::vadd(arena, &i_alpha, &gyroscopic),
        weight: vector::scale(arena, mass, gravity),
        cog: cog.position,
    }
}

impl Derivation<'_> {
    /// Add the mass matrix, the inertial forces (to `k^b`), gravity (to `q^b`) and the
    /// gravitational potential energy of every body.
    pub(super) fn add_bodies(&mut self) {
        let model = self.model;
        let n = model.coordinates.len();
        let arena = &mut self.arena;
        let gravity = self.symbols.convert3(arena, &model.gravity);
        let mut mass_terms: Vec<Vec<ExprId>> = vec![Vec::new(); n * (n + 1) / 2];
        let mut mass_sources: Vec<Vec<String>> = vec![Vec::new(); n * (n + 1) / 2];
        for body in &model.bodies {
            let terms = body_terms(arena, &self.symbols, &self.kinematics, &gravity, body);
            let source = format!("body `{}`", body.name);
            let moving: Vec<usize> = (0..n)
                .filter(|&i| terms.translational[i].is_some() || terms.rotational[i].is_some())
                .collect();
            for (a, &i) in moving.iter().enumerate() {
                for &j in &moving[a..] {
                    let mut entry = Vec::with_capacity(2);
                    if let (Some(ti), Some(tj)) = (&terms.translational[i], &terms.translational[j])
                    {
                        let d = vector::dot(arena, ti, tj);
                        entry.push(vector::mul(arena, terms.mass, d));
                    }
                    if let (Some(ri), Some(irj)) =
                        (&terms.rotational[i], &terms.inertia_rotational[j])
                    {
                        entry.push(vector::dot(arena, ri, irj));
                    }
                    let entry = vector::sum(arena, &entry);
                    if !arena.is_zero(entry) {
                        let index = upper_index(n, i, j);
                        mass_terms[index].push(entry);
                        mass_sources[index].push(source.clone());
                    }
                }
                if let Some(ti) = &terms.translational[i] {
                    let inertial = vector::dot(arena, ti, &terms.inertial_force);
                    self.k.add(arena, i, inertial, &source);
                    let weight = vector::dot(arena, ti, &terms.weight);
                    self.q.add(
                        arena,
                        i,
                        weight,
                        &format!("gravity on body `{}`", body.name),
                    );
                }
                if let Some(ri) = &terms.rotational[i] {
                    let inertial = vector::dot(arena, ri, &terms.inertial_torque);
                    self.k.add(arena, i, inertial, &source);
                }
            }
            let height = vector::dot(arena, &terms.weight, &terms.cog);
            let energy = arena.neg(height);
            self.energy.push(energy);
        }
        for i in 0..n {
            for j in i..n {
                let index = upper_index(n, i, j);
                let entry = vector::sum(arena, &mass_terms[index]);
                self.mass_matrix.set(i, j, entry);
                let sources = std::mem::take(&mut mass_sources[index]);
                if !sources.is_empty() {
                    self.mass_sources.insert((i, j), sources);
                }
            }
        }
    }
}

/// Index of `(i, j)`, `i ≤ j`, in the row-major upper triangle of an `n × n` matrix.
fn upper_index(n: usize, i: usize, j: usize) -> usize {
    i * n - i * (i + 1) / 2 + j
}

#[cfg(test)]
mod tests {
    use super::upper_index;

    #[test]
    fn upper_triangle_indices_are_dense_and_distinct() {
        let n = 5;
        let mut seen = Vec::new();
        for i in 0..n {
            for j in i..n {
                seen.push(upper_index(n, i, j));
            }
        }
        let expected: Vec<usize> = (0..n * (n + 1) / 2).collect();
        assert_eq!(seen, expected);
    }
}
