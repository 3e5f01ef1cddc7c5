//! Spring-damper couplings: each contributes, per deflection `δ_j(y^b)` with stiffness `k_j` and
//! damping `d_j`, the generalized force `(∂δ_j/∂y^b)ᵀ (k_j δ_j + d_j δ̇_j)` to `k^b` and the
//! energy `½ k_j δ_j²` (see [`mbs_spec::Coupling`] for the deflections of each kind).

use mbs_spec::{Coupling, CouplingId, Dimension, Expr, Kinematic};

use super::Derivation;
use super::vector::{self, Vec3};
use crate::CodegenError;
use crate::symbolic::ExprId;

const AXIS_NAMES: [&str; 3] = ["x", "y", "z"];

/// One scalar deflection of a bushing: its label (`x`, `ry`), `δ`, `∂δ/∂y^b` (sparse), the axis
/// index of its constants, and whether it is rotational.
type Deflection = (String, ExprId, Vec<Option<ExprId>>, usize, bool);

impl Derivation<'_> {
    /// Add every coupling's forces and spring energy.
    pub(super) fn add_couplings(&mut self) -> Result<(), CodegenError> {
        let model = self.model;
        for (index, coupling) in model.couplings.iter().enumerate() {
            match coupling {
                Coupling::PointToPoint {
                    name,
                    a,
                    b,
                    stiffness,
                    damping,
                    free_length,
                } => {
                    let arena = &mut self.arena;
                    let (pa, pb) = (self.kinematics.point(*a), self.kinematics.point(*b));
                    let relative = vector::vsub(arena, &pb.position, &pa.position);
                    let squared = vector::dot(arena, &relative, &relative);
                    let length = arena.sqrt(squared);
                    let free = self.symbols.convert(arena, free_length);
                    let delta = arena.sub(length, free);
                    // ∂|r|/∂y_i = r·(J_b − J_a)[:,i] / |r|
                    let gradient: Vec<Option<ExprId>> = (0..model.coordinates.len())
                        .map(|i| {
                            let column =
                                relative_column(arena, &pb.translational[i], &pa.translational[i])?;
                            let projected = vector::dot(arena, &relative, &column);
                            Some(arena.div(projected, length))
                        })
                        .collect();
                    self.record_deflection(index, delta, &gradient);
                    let source = format!("coupling `{name}`");
                    self.add_deflection(&source, delta, gradient, stiffness, damping);
                }
                Coupling::Bushing {
                    name,
                    a,
                    b,
                    axes,
                    translational_stiffness,
                    translational_damping,
                    rotational_stiffness,
                    rotational_damping,
                } => {
                    let (fa, fb) = (self.kinematics.frame(*a), self.kinematics.frame(*b));
                    let frame_axes = self.kinematics.frame(*axes);
                    let arena = &mut self.arena;
                    let relative = vector::vsub(arena, &fb.position, &fa.position);
                    let rotation = frame_axes.rotation;
                    let mut deflections: Vec<Deflection> = Vec::new();
                    for &c in model.dimension.components() {
                        if translational_stiffness[c].is_zero()
                            && translational_damping[c].is_zero()
                        {
                            continue;
                        }
                        let axis = [rotation[0][c], rotation[1][c], rotation[2][c]];
                        let delta = vector::dot(arena, &axis, &relative);
                        let gradient = (0..model.coordinates.len())
                            .map(|i| {
                                let mut column = relative_column(
                                    arena,
                                    &fb.translational[i],
                                    &fa.translational[i],
                                );
                                if let Some(jr) = &frame_axes.rotational[i] {
                                    let turn = vector::cross(arena, jr, &relative);
                                    let base = column.unwrap_or_else(|| vector::zero(arena));
                                    column = Some(vector::vsub(arena, &base, &turn));
                                }
                                let g = vector::dot(arena, &axis, &column?);
                                (!arena.is_zero(g)).then_some(g)
                            })
                            .collect();
                        deflections.push((AXIS_NAMES[c].to_owned(), delta, gradient, c, false));
                    }
                    let rotational: Vec<(usize, ExprId)> = match model.dimension {
                        Dimension::Planar => {
                            let (Some(phi_a), Some(phi_b)) = (fa.planar_angle, fb.planar_angle)
                            else {
                                return Err(CodegenError::Unsupported {
                                    element: name.clone(),
                                    reason: "a planar rotational bushing needs frames that \
                                             only rotate about y"
                                        .to_owned(),
                                });
                            };
                            vec![(1, arena.sub(phi_b, phi_a))]
                        }
                        Dimension::Spatial => {
                            let at = vector::transpose(&rotation);
                            let ra_t = vector::transpose(&fa.rotation);
                            let s1 = vector::mat_mul(arena, &at, &fb.rotation);
                            let s2 = vector::mat_mul(arena, &s1, &ra_t);
                            let s = vector::mat_mul(arena, &s2, &rotation);
                            let axial = vector::skew_axial(arena, &s);
                            vec![(0, axial[0]), (1, axial[1]), (2, axial[2])]
                        }
                    };
                    for (c, delta) in rotational {
                        // A planar rotational coupling's one deflection, which loads may read
                        // (`deflection(r)`) whatever its constants.
                        let read =
                            model.dimension == Dimension::Planar && self.deflection_read(index);
                        if !read
                            && rotational_stiffness[c].is_zero()
                            && rotational_damping[c].is_zero()
                        {
                            continue;
                        }
                        let arena = &mut self.arena;
                        let gradient = self.symbols.coordinates.iter().map(|&y| {
                            if arena.depends_on(delta, y) {
                                let g = arena.diff(delta, y);
                                (!arena.is_zero(g)).then_some(g)
                            } else {
                                None
                            }
                        });
                        let gradient: Vec<Option<ExprId>> = gradient.collect();
                        if read {
                            self.record_deflection(index, delta, &gradient);
                        }
                        if rotational_stiffness[c].is_zero() && rotational_damping[c].is_zero() {
                            continue;
                        }
                        deflections.push((format!("r{}", AXIS_NAMES[c]), delta, gradient, c, true));
                    }
                    for (axis, delta, gradient, c, is_rotational) in deflections {
                        let (k, d) = if is_rotational {
                            (&rotational_stiffness[c], &rotational_damping[c])
                        } else {
                            (&translational_stiffness[c], &translational_damping[c])
                        };
                        let source = format!("coupling `{name}` ({axis})");
                        self.add_deflection(&source, delta, gradient, k, d);
                    }
                }
                Coupling::OnCoordinate {
                    name,
                    coordinate,
                    stiffness,
                    damping,
                    free_value,
                } => {
                    let arena = &mut self.arena;
                    let y = arena.var(self.symbols.coordinates[coordinate.0]);
                    let free = self.symbols.convert(arena, free_value);
                    let delta = arena.sub(y, free);
                    let mut gradient = vec![None; model.coordinates.len()];
                    gradient[coordinate.0] = Some(arena.one());
                    self.record_deflection(index, delta, &gradient);
                    let source = format!("coupling `{name}`");
                    self.add_deflection(&source, delta, gradient, stiffness, damping);
                }
            }
        }
        Ok(())
    }

    /// Whether a load reads the deflection (or its rate) of coupling `index`.
    fn deflection_read(&self, index: usize) -> bool {
        let id = CouplingId(index);
        (self.symbols.kinematic.keys()).any(
            |k| matches!(k, Kinematic::Deflection(c) | Kinematic::DeflectionRate(c) if *c == id),
        )
    }

    /// Keep `δ` and `δ̇` of coupling `index` where a load reads them (`deflection(s)`,
    /// `deflection_rate(s)`): the same expressions its spring-damper uses.
    fn record_deflection(&mut self, index: usize, delta: ExprId, gradient: &[Option<ExprId>]) {
        if self.deflection_read(index) {
            let rate = self.deflection_rate(delta, gradient);
            self.deflections.insert(index, (delta, rate));
        }
    }

    /// `δ̇ = (∂δ/∂y^b) ẏ^b + Σ_p ∂δ/∂y_p ẏ_p`.
    fn deflection_rate(&mut self, delta: ExprId, gradient: &[Option<ExprId>]) -> ExprId {
        let arena = &mut self.arena;
        let rates: Vec<ExprId> = (gradient.iter().enumerate())
            .filter_map(|(i, g)| {
                let g = (*g)?;
                let yd = arena.var(self.symbols.velocities[i]);
                Some(vector::mul(arena, g, yd))
            })
            .collect();
        let rate = vector::sum(arena, &rates);
        self.with_prescribed_rate(rate, delta)
    }

    /// `(∂δ/∂y)ᵀ (k δ + d δ̇)` into `k^b`, `½ k δ²` into the energy.
    fn add_deflection(
        &mut self,
        source: &str,
        delta: ExprId,
        gradient: Vec<Option<ExprId>>,
        stiffness: &Expr,
        damping: &Expr,
    ) {
        let arena = &mut self.arena;
        let k = self.symbols.convert(arena, stiffness);
        let d = self.symbols.convert(arena, damping);
        let rate = self.deflection_rate(delta, &gradient);
        let arena = &mut self.arena;
        let elastic = vector::mul(arena, k, delta);
        let viscous = vector::mul(arena, d, rate);
        let force = vector::add(arena, elastic, viscous);
        for (i, g) in gradient.iter().enumerate() {
            if let Some(g) = g {
                let term = vector::mul(arena, *g, force);
                self.k.add(arena, i, term, source);
            }
        }
        let half = arena.num(0.5);
        let squared = arena.powi(delta, 2);
        let spring = vector::mul(arena, k, squared);
        let energy = vector::mul(arena, half, spring);
        if !arena.is_zero(energy) {
            self.energy.push(energy);
        }
    }
}

/// `J_b[:,i] − J_a[:,i]`, `None` where both are zero.
fn relative_column(
    arena: &mut crate::symbolic::Arena,
    b: &Option<Vec3>,
    a: &Option<Vec3>,
) -> Option<Vec3> {
    match (b, a) {
        (None, None) => None,
        (Some(b), None) => Some(*b),
        (None, Some(a)) => {
            let z = vector::zero(arena);
            Some(vector::vsub(arena, &z, a))
        }
        (Some(b), Some(a)) => Some(vector::vsub(arena, b, a)),
    }
}
