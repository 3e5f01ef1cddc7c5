//! Closing conditions `c(y^b)`, their Jacobian `C = ∂c/∂y^b` and `γ = ∂(C ẏ^b)/∂y^b · ẏ^b`
//! (so that `C ÿ^b + γ = 0`), and the outputs (point positions, velocities, accelerations).
//!
//! A point closure reuses the point kinematics: `C = J_T,b − J_T,a` and `γ` is the difference
//! of the local accelerations. A distance closure `c = (d·d − L²)/(2L)`, `d = r_b − r_a`, does
//! too: `C = dᵀ (J_T,b − J_T,a) / L` and `γ = (ḋ·ḋ + d·(a_b − a_a)) / L` with the local
//! accelerations `a`. A rotation closure and a point closure along the axes of a moving frame
//! are differentiated symbolically (`C = ∂c/∂y^b`, `γ = d(C ẏ^b)/dt` at `ÿ^b = 0`).

use mbs_spec::{Axis, Closure, Dimension, Quantity};

use super::Derivation;
use super::vector;
use crate::CodegenError;
use crate::symbolic::{ExprId, SymbolId};

const AXIS_NAMES: [&str; 3] = ["x", "y", "z"];

impl Derivation<'_> {
    /// Derive `c`, `C` and `γ` of every closure, in order.
    pub(super) fn add_closures(&mut self) -> Result<(), CodegenError> {
        let model = self.model;
        let n = model.coordinates.len();
        for closure in &model.closures {
            let arena = &mut self.arena;
            match closure {
                Closure::Point { name, a, b } => {
                    let (pa, pb) = (self.kinematics.point(*a), self.kinematics.point(*b));
                    let relative = vector::vsub(arena, &pb.position, &pa.position);
                    let local = vector::vsub(arena, &pb.acceleration, &pa.acceleration);
                    for &c in model.dimension.components() {
                        let row: Vec<ExprId> = (0..n)
                            .map(|i| {
                                let jb = pb.translational[i].map_or(arena.zero(), |j| j[c]);
                                let ja = pa.translational[i].map_or(arena.zero(), |j| j[c]);
                                vector::sub(arena, jb, ja)
                            })
                            .collect();
                        self.c.push(relative[c]);
                        self.closing_jacobian.push(row);
                        self.gamma.push(local[c]);
                        self.c_names
                            .push(format!("closure `{name}` ({})", AXIS_NAMES[c]));
                    }
                }
                Closure::Distance { name, a, b, length } => {
                    let (pa, pb) = (self.kinematics.point(*a), self.kinematics.point(*b));
                    let length = self.symbols.convert(arena, length);
                    let d = vector::vsub(arena, &pb.position, &pa.position);
                    let d_rate = vector::vsub(arena, &pb.velocity, &pa.velocity);
                    let local = vector::vsub(arena, &pb.acceleration, &pa.acceleration);
                    let dd = vector::dot(arena, &d, &d);
                    let l2 = arena.mul(length, length);
                    let excess = arena.sub(dd, l2);
                    let two = arena.num(2.0);
                    let two_l = arena.mul(two, length);
                    let condition = arena.div(excess, two_l);
                    let row: Vec<ExprId> = (0..n)
                        .map(|i| {
                            let jb = pb.translational[i];
                            let ja = pa.translational[i];
                            let column = match (jb, ja) {
                                (None, None) => return arena.zero(),
                                (Some(jb), None) => jb,
                                (None, Some(ja)) => {
                                    let z = vector::zero(arena);
                                    vector::vsub(arena, &z, &ja)
                                }
                                (Some(jb), Some(ja)) => vector::vsub(arena, &jb, &ja),
                            };
                            let projected = vector::dot(arena, &d, &column);
                            arena.div(projected, length)
                        })
                        .collect();
                    let rate2 = vector::dot(arena, &d_rate, &d_rate);
                    let curvature = vector::dot(arena, &d, &local);
                    let sum = arena.add(rate2, curvature);
                    self.c.push(condition);
                    self.closing_jacobian.push(row);
                    self.gamma.push(arena.div(sum, length));
                    self.c_names.push(format!("closure `{name}` (distance)"));
                }
                Closure::PointAlong {
                    name,
                    a,
                    b,
                    frame,
                    axes,
                } => {
                    let (pa, pb) = (self.kinematics.point(*a), self.kinematics.point(*b));
                    let rotation = self.kinematics.frame(*frame).rotation;
                    let d = vector::vsub(arena, &pb.position, &pa.position);
                    let local = vector::mat_t_vec(arena, &rotation, &d);
                    let conditions: Vec<(usize, ExprId)> =
                        axes.iter().map(|x| (x.index(), local[x.index()])).collect();
                    let pairs = super::prescribed::kinematic_pairs(
                        &self.symbols,
                        self.symbols.coordinate_velocity_pairs(),
                    );
                    for (axis, condition) in conditions {
                        let (row, gamma) = self.differentiated_row(condition, &pairs);
                        self.c.push(condition);
                        self.closing_jacobian.push(row);
                        self.gamma.push(gamma);
                        self.c_names
                            .push(format!("closure `{name}` ({})", AXIS_NAMES[axis]));
                    }
                }
                Closure::Rotation { name, a, b, axes } => {
                    let (fa, fb) = (self.kinematics.frame(*a), self.kinematics.frame(*b));
                    let mut conditions = Vec::with_capacity(axes.len());
                    match model.dimension {
                        Dimension::Planar => {
                            let (Some(phi_a), Some(phi_b)) = (fa.planar_angle, fb.planar_angle)
                            else {
                                return Err(CodegenError::Unsupported {
                                    element: name.clone(),
                                    reason: "a planar rotation closure needs frames that only \
                                             rotate about y"
                                        .to_owned(),
                                });
                            };
                            for axis in axes {
                                if *axis != Axis::Y {
                                    return Err(CodegenError::Unsupported {
                                        element: name.clone(),
                                        reason: "a planar rotation closure constrains only y"
                                            .to_owned(),
                                    });
                                }
                                conditions.push((1, arena.sub(phi_b, phi_a)));
                            }
                        }
                        Dimension::Spatial => {
                            let rt = vector::transpose(&fa.rotation);
                            let relative = vector::mat_mul(arena, &rt, &fb.rotation);
                            let axial = vector::skew_axial(arena, &relative);
                            for axis in axes {
                                conditions.push((axis.index(), axial[axis.index()]));
                            }
                        }
                    }
                    let pairs = super::prescribed::kinematic_pairs(
                        &self.symbols,
                        self.symbols.coordinate_velocity_pairs(),
                    );
                    for (axis, condition) in conditions {
                        let (row, gamma) = self.differentiated_row(condition, &pairs);
                        self.c.push(condition);
                        self.closing_jacobian.push(row);
                        self.gamma.push(gamma);
                        self.c_names
                            .push(format!("closure `{name}` (r{})", AXIS_NAMES[axis]));
                    }
                }
            }
        }
        Ok(())
    }

    /// `C = ∂c/∂y^b` of one condition and `γ = d(C ẏ^b + c_t)/dt` (at `ÿ^b = 0`),
    /// symbolically: `c_t = Σ_p ∂c/∂y_p ẏ_p` of the prescribed coordinates (none: `γ =
    /// d(C ẏ^b)/dt`), differentiated along `pairs` ([`super::prescribed::kinematic_pairs`]).
    fn differentiated_row(
        &mut self,
        condition: ExprId,
        pairs: &[(SymbolId, SymbolId)],
    ) -> (Vec<ExprId>, ExprId) {
        let arena = &mut self.arena;
        let row: Vec<ExprId> = (self.symbols.coordinates.iter())
            .map(|&y| {
                if arena.depends_on(condition, y) {
                    arena.diff(condition, y)
                } else {
                    arena.zero()
                }
            })
            .collect();
        let rate_terms: Vec<ExprId> = (row.iter().enumerate())
            .map(|(i, &g)| {
                let yd = arena.var(self.symbols.velocities[i]);
                vector::mul(arena, g, yd)
            })
            .collect();
        let rate = vector::sum(arena, &rate_terms);
        let zero = arena.zero();
        let [rate, _, _] = super::prescribed::add_rates(
            arena,
            &self.symbols,
            &[condition, zero, zero],
            [rate, zero, zero],
        );
        let gamma = arena.time_derivative(rate, pairs);
        (row, gamma)
    }

    /// Derive every output component, in order.
    pub(super) fn add_outputs(&mut self) {
        let model = self.model;
        for output in &model.outputs {
            let arena = &mut self.arena;
            let point = self.kinematics.point(output.point);
            let value = match output.quantity {
                Quantity::Position => point.position,
                Quantity::Velocity => point.velocity,
                Quantity::Acceleration => {
                    let mut total = point.acceleration;
                    for (i, column) in point.translational.iter().enumerate() {
                        if let Some(column) = column {
                            let ydd = arena.var(self.symbols.accelerations[i]);
                            let term = vector::scale(arena, ydd, column);
                            total = vector::vadd(arena, &total, &term);
                        }
                    }
                    total
                }
            };
            for &c in model.dimension.components() {
                self.outputs.push(value[c]);
            }
        }
    }
}
