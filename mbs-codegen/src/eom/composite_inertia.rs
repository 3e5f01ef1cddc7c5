//! The mass matrix of the recursive form, composite-rigid-body style: the inertia of every
//! subtree is accumulated once, backward over the frame tree, as mass `m` (kg), first moment
//! `h = Σ m_b (r_b − r_a)` (kg m) and inertia `J` about the frame's origin (kg m², world
//! axes). Then, for each coordinate `j` entering the joint of frame `a'`, the wrench of the
//! composite body of `a'` for a unit `ÿ_j`,
//!
//! `F = m v + ω × h`, `N = J ω + h × v` (with `(v, ω)` the joint columns of `j` at `a'`),
//!
//! is carried up the ancestors `a` of `a'` (`N_p = N + (r_a − r_p) × F`) and projected onto
//! the joint columns of each coordinate `i` there: `M_ij += ΔJ_T,a,i · F + ΔJ_R,a,i · N`.
//! The bodies moving with both `y_i` and `y_j` are exactly the subtree of the deeper joint,
//! so this is `Σ_b J_bᵀ M_b J_b` summed once per pair of joints on an ancestor path: one
//! projection per entry of `M^b` (for a chain, `O(N²)` operations for `N²/2` entries, where
//! the sum over bodies is `O(N³)`).

// Index loops mirror the tensor formulas (entries `(i, j)`, frames by index).
#![allow(clippy::needless_range_loop)]

use super::Derivation;
use super::newton_euler::{BodyInertia, Wrench, moving_coordinates};
use super::vector::{self, Mat3, Vec3};
use crate::symbolic::{Arena, ExprId};

/// The inertia of a set of bodies about one point, world axes.
#[derive(Clone, Copy, Debug)]
struct Composite {
    /// kg
    mass: ExprId,
    /// `Σ m_b ρ_b` (kg m), `ρ_b` the CoG relative to the point.
    first_moment: Vec3,
    /// `Σ I_b + m_b (|ρ_b|² 1 − ρ_b ρ_bᵀ)` (kg m²), symmetric.
    inertia: Mat3,
}

impl Composite {
    fn zero(arena: &mut Arena) -> Self {
        let z = arena.zero();
        Composite {
            mass: z,
            first_moment: [z; 3],
            inertia: [[z; 3]; 3],
        }
    }

    /// A body of mass `m` with world inertia `inertia` about its CoG at `rho` from the point.
    fn body(arena: &mut Arena, b: &BodyInertia) -> Self {
        let zero = vector::zero(arena);
        let point = Composite {
            mass: b.mass,
            first_moment: zero,
            inertia: b.inertia,
        };
        point.shifted(arena, &b.cog_offset)
    }

    /// The same bodies about a point `d` (m) behind the current one (`r_new = r_old − d`):
    /// `h' = h + m d`, `J' = J + (m |d|² + 2 d·h) 1 − m d dᵀ − d hᵀ − h dᵀ`.
    fn shifted(&self, arena: &mut Arena, d: &Vec3) -> Self {
        if vector::is_zero(arena, d) {
            return *self;
        }
        let m = self.mass;
        let h = self.first_moment;
        let md = vector::scale(arena, m, d);
        let first_moment = vector::vadd(arena, &h, &md);
        let d_squared = vector::dot(arena, d, d);
        let m_d_squared = vector::mul(arena, m, d_squared);
        let d_h = vector::dot(arena, d, &h);
        let two = arena.num(2.0);
        let two_d_h = vector::mul(arena, two, d_h);
        let diagonal = vector::add(arena, m_d_squared, two_d_h);
        let mut inertia = self.inertia;
        for i in 0..3 {
            for j in i..3 {
                let mut terms = vec![self.inertia[i][j]];
                if i == j {
                    terms.push(diagonal);
                }
                // − m d_i d_j − d_i h_j − h_i d_j = −(md_i d_j + d_i h_j + h_i d_j)
                let a = vector::mul(arena, md[i], d[j]);
                let b = vector::mul(arena, d[i], h[j]);
                let c = vector::mul(arena, h[i], d[j]);
                for t in [a, b, c] {
                    if !arena.is_zero(t) {
                        terms.push(arena.neg(t));
                    }
                }
                let entry = vector::sum(arena, &terms);
                inertia[i][j] = entry;
                inertia[j][i] = entry;
            }
        }
        Composite {
            mass: m,
            first_moment,
            inertia,
        }
    }

    fn plus(&self, arena: &mut Arena, other: &Composite) -> Self {
        let mut inertia = self.inertia;
        for i in 0..3 {
            for j in i..3 {
                let entry = vector::add(arena, self.inertia[i][j], other.inertia[i][j]);
                inertia[i][j] = entry;
                inertia[j][i] = entry;
            }
        }
        Composite {
            mass: vector::add(arena, self.mass, other.mass),
            first_moment: vector::vadd(arena, &self.first_moment, &other.first_moment),
            inertia,
        }
    }

    /// The wrench about the point for the unit motion `(v, ω)` of the point:
    /// `F = m v + ω × h`, `N = J ω + h × v`.
    fn wrench(&self, arena: &mut Arena, v: &Vec3, omega: &Vec3) -> Wrench {
        let mv = vector::scale(arena, self.mass, v);
        let wh = vector::cross(arena, omega, &self.first_moment);
        let jw = vector::mat_vec(arena, &self.inertia, omega);
        let hv = vector::cross(arena, &self.first_moment, v);
        Wrench {
            force: vector::vadd(arena, &mv, &wh),
            moment: vector::vadd(arena, &jw, &hv),
        }
    }
}

impl Derivation<'_> {
    /// `M^b` by composite inertias (see the module docs); `bodies` are in model order.
    pub(super) fn add_composite_mass_matrix(&mut self, bodies: &[BodyInertia]) {
        let model = self.model;
        let frames = model.frames.len();
        let arena = &mut self.arena;
        let kinematics = &self.kinematics;
        let zero = Composite::zero(arena);
        let mut composite = vec![zero; frames];
        for (body, b) in model.bodies.iter().zip(bodies) {
            let own = Composite::body(arena, b);
            let f = body.frame.0;
            composite[f] = composite[f].plus(arena, &own);
        }
        for f in (1..frames).rev() {
            let Some(parent) = model.frames[f].parent else {
                continue;
            };
            if parent.0 == 0 {
                continue;
            }
            let shifted = composite[f].shifted(arena, &kinematics.frames[f].offset);
            composite[parent.0] = composite[parent.0].plus(arena, &shifted);
        }

        // Entries of the upper triangle, as sums of terms: (i, j) with i ≤ j.
        let mut terms: std::collections::BTreeMap<(usize, usize), Vec<ExprId>> =
            std::collections::BTreeMap::new();
        let mut push = |arena: &Arena, i: usize, j: usize, term: ExprId| {
            if !arena.is_zero(term) {
                terms.entry((i.min(j), i.max(j))).or_default().push(term);
            }
        };
        for start in 1..frames {
            let columns = &kinematics.frames[start].joint_columns;
            for (position, column_j) in columns.iter().enumerate() {
                let j = column_j.coordinate;
                let mut wrench =
                    composite[start].wrench(arena, &column_j.translational, &column_j.rotational);
                // The joint's own frame: each unordered pair once.
                for column_i in &columns[..=position] {
                    let term = wrench.power(arena, &column_i.translational, &column_i.rotational);
                    push(arena, column_i.coordinate, j, term);
                }
                // Up the ancestors.
                let mut frame = start;
                while let Some(parent) = model.frames[frame].parent {
                    if parent.0 == 0 {
                        break;
                    }
                    wrench = wrench.shifted(arena, &kinematics.frames[frame].offset);
                    frame = parent.0;
                    for column_i in &kinematics.frames[frame].joint_columns {
                        let i = column_i.coordinate;
                        let mut term =
                            wrench.power(arena, &column_i.translational, &column_i.rotational);
                        if i == j {
                            // Both orders of the pair of joints of one coordinate.
                            let two = arena.num(2.0);
                            term = vector::mul(arena, two, term);
                        }
                        push(arena, i, j, term);
                    }
                }
            }
        }
        for ((i, j), entry_terms) in terms {
            let entry = vector::sum(arena, &entry_terms);
            self.mass_matrix.set(i, j, entry);
        }

        // Sources: the bodies moving with both coordinates, in model order.
        let moving = moving_coordinates(model, &self.kinematics);
        for body in &model.bodies {
            let source = format!("body `{}`", body.name);
            let set = &moving[body.frame.0];
            for (a, &i) in set.iter().enumerate() {
                for &j in &set[a..] {
                    if !self.arena.is_zero(self.mass_matrix.get(i, j)) {
                        self.mass_sources
                            .entry((i, j))
                            .or_default()
                            .push(source.clone());
                    }
                }
            }
        }
    }
}
