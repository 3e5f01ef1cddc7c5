//! Compiling a checked [`Model`] into the generic solver's evaluation plan: every expression
//! lowered into a tape (see [`super::tape`]), every reference resolved to an index and checked,
//! so that evaluation never parses, looks anything up by name, or allocates.

use mbs_spec::{
    Axis, Closure, Coupling, Dimension, Kinematic, Load, Model, ParameterDefinition, Quantity,
};

use super::GenericError;
use super::tape::{Op, Tapes, Target};

/// A frame of the tree: its parent and the kinematic-tape slots of its joint expressions.
#[derive(Clone, Debug)]
pub(crate) struct FramePlan {
    /// Parent frame index (smaller than the frame's own index).
    pub parent: usize,
    /// Kinematic-tape slots of the translation in the parent's axes (m).
    pub translation: [usize; 3],
    /// `(axis index, kinematic-tape slot of the angle)` in order.
    pub rotations: Vec<(usize, usize)>,
}

/// A point fixed to a frame; its position is folded constants (parameter-tape slots).
#[derive(Clone, Debug)]
pub(crate) struct PointPlan {
    /// Frame index.
    pub frame: usize,
    /// Parameter-tape slots of the position in frame axes (m).
    pub position: [usize; 3],
}

/// A rigid body: parameter-tape slots of its mass properties.
#[derive(Clone, Debug)]
pub(crate) struct BodyPlan {
    /// Frame index.
    pub frame: usize,
    /// Mass (kg).
    pub mass: usize,
    /// CoG in frame axes (m).
    pub cog: [usize; 3],
    /// `[I_xx, I_yy, I_zz, I_xy, I_xz, I_yz]` about the CoG in frame axes (kg m²).
    pub inertia: [usize; 6],
}

/// A spring-damper (constants are parameter-tape slots).
#[derive(Clone, Debug)]
pub(crate) enum CouplingPlan {
    /// `δ = |r_b − r_a| − free_length`.
    PointToPoint {
        /// Point indices.
        a: usize,
        /// Point indices.
        b: usize,
        /// N/m
        stiffness: usize,
        /// N s/m
        damping: usize,
        /// m
        free_length: usize,
    },
    /// Per-axis translational and rotational spring-dampers between two frame origins.
    Bushing {
        /// Frame indices.
        a: usize,
        /// Frame indices.
        b: usize,
        /// Frame whose axes the constants refer to.
        axes: usize,
        /// `(stiffness, damping)` per translational axis.
        translational: [(usize, usize); 3],
        /// `(stiffness, damping)` per rotational axis.
        rotational: [(usize, usize); 3],
    },
    /// `δ = y_i − free_value`.
    OnCoordinate {
        /// Coordinate index.
        coordinate: usize,
        /// N/m or N m/rad
        stiffness: usize,
        /// N s/m or N m s/rad
        damping: usize,
        /// m or rad
        free_value: usize,
    },
}

/// A force or torque; components are load-tape slots.
#[derive(Clone, Debug)]
pub(crate) enum LoadPlan {
    /// Force at a point.
    Force {
        /// Point index.
        point: usize,
        /// Load-tape slots of the components in `axes` (N).
        components: [usize; 3],
        /// Frame index of the axes.
        axes: usize,
        /// Point index of the reaction.
        reaction: Option<usize>,
    },
    /// Torque on a frame.
    Torque {
        /// Frame index.
        frame: usize,
        /// Load-tape slots of the components in `axes` (N m).
        components: [usize; 3],
        /// Frame index of the axes.
        axes: usize,
        /// Frame index of the reaction.
        reaction: Option<usize>,
    },
}

/// A closing condition.
#[derive(Clone, Debug)]
pub(crate) enum ClosurePlan {
    /// `r_b − r_a = 0`.
    Point {
        /// Point indices.
        a: usize,
        /// Point indices.
        b: usize,
    },
    /// `(R_fᵀ (r_b − r_a))_i = 0` for the listed axes `i` of frame `frame`.
    PointAlong {
        /// Point indices.
        a: usize,
        /// Point indices.
        b: usize,
        /// Frame index of the axes.
        frame: usize,
        /// Axis indices.
        axes: Vec<usize>,
    },
    /// `(|r_b − r_a|² − L²) / (2 L) = 0`.
    Distance {
        /// Point indices.
        a: usize,
        /// Point indices.
        b: usize,
        /// Parameter-tape slot of `L` (m).
        length: usize,
    },
    /// Relative orientation about the listed axes of frame `a`.
    Rotation {
        /// Frame indices.
        a: usize,
        /// Frame indices.
        b: usize,
        /// Axis indices.
        axes: Vec<usize>,
    },
}

/// A named kinematic quantity a load reads ([`mbs_spec::Kinematic`]), one per entry of
/// `Tapes::kinematic`, as the assembly computes it from the kinematics.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum KinematicPlan {
    /// The deflection of coupling `coupling` (index in [`Plan::couplings`]), or its rate.
    Deflection {
        /// The coupling: point-to-point, on a coordinate, or a planar bushing (its rotation).
        coupling: usize,
        /// `δ̇` instead of `δ`.
        rate: bool,
    },
    /// World component `axis` of a point's position (m).
    Position {
        /// Point index.
        point: usize,
        /// 0, 1, 2: x, y, z.
        axis: usize,
    },
    /// World component `axis` of a point's velocity (m/s).
    Velocity {
        /// Point index.
        point: usize,
        /// 0, 1, 2: x, y, z.
        axis: usize,
    },
}

/// An output: a point and what is measured.
#[derive(Clone, Debug)]
pub(crate) struct OutputPlan {
    /// Point index.
    pub point: usize,
    /// Position, velocity or acceleration.
    pub quantity: Quantity,
}

/// The compiled model.
#[derive(Clone, Debug)]
pub(crate) struct Plan {
    /// Planar or spatial.
    pub dimension: Dimension,
    /// The tapes.
    pub tapes: Tapes,
    /// Parameter-tape slots of the gravity vector (m/s²).
    pub gravity: [usize; 3],
    /// Frames; index 0 is the world (its entry is unused).
    pub frames: Vec<FramePlan>,
    /// Points.
    pub points: Vec<PointPlan>,
    /// Bodies.
    pub bodies: Vec<BodyPlan>,
    /// Couplings.
    pub couplings: Vec<CouplingPlan>,
    /// Loads.
    pub loads: Vec<LoadPlan>,
    /// Closures.
    pub closures: Vec<ClosurePlan>,
    /// Outputs.
    pub outputs: Vec<OutputPlan>,
    /// The prescribed coordinates' motions, in model order.
    pub prescribed: Vec<MotionPlan>,
    /// The named kinematic quantities the loads read, in the order of `Tapes::kinematic`.
    pub kinematic: Vec<KinematicPlan>,
}

/// Where a prescribed coordinate's motion lives on the motion tape.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum MotionPlan {
    /// The slot of `y_p(t)`; `ẏ_p`, `ÿ_p` are its jet's `d1`, `d2` along `t`.
    Derived(usize),
    /// The slots of `y_p`, `ẏ_p`, `ÿ_p` as the spec gives them (evaluated as values).
    Given([usize; 3]),
}

/// Check an index against a length.
fn index(element: &str, what: &'static str, i: usize, len: usize) -> Result<usize, GenericError> {
    if i < len {
        Ok(i)
    } else {
        Err(GenericError::Reference {
            element: element.to_string(),
            what,
            index: i,
        })
    }
}

impl Plan {
    /// Compile `model`.
    pub fn compile(model: &Model) -> Result<Plan, GenericError> {
        let mut tapes = Tapes {
            coordinates: model.coordinates.len(),
            inputs: model.inputs.len(),
            prescribed: model.prescribed.len(),
            ..Tapes::default()
        };
        for (i, parameter) in model.parameters.iter().enumerate() {
            // Every parameter gets a slot of its own, so that a derived one can be overridden.
            let op = match &parameter.definition {
                ParameterDefinition::Literal(_) => Op::Literal(i),
                ParameterDefinition::Derived(expr) => {
                    Op::Derived(i, tapes.constant(expr, &parameter.name)?)
                }
            };
            tapes.parameter_slots.push(tapes.parameters.ops.len());
            tapes.parameters.ops.push(op);
        }
        let planar = model.dimension == Dimension::Planar;
        let n_frames = model.frames.len();
        let n_points = model.points.len();

        let mut gravity = [0; 3];
        for (g, e) in gravity.iter_mut().zip(&model.gravity) {
            *g = tapes.constant(e, "gravity")?;
        }

        let mut frames = Vec::with_capacity(n_frames);
        for (k, frame) in model.frames.iter().enumerate() {
            let parent = match (k, frame.parent) {
                (0, None) => 0,
                (0, Some(_)) => {
                    return Err(GenericError::frame(
                        &frame.name,
                        "the world frame has a parent",
                    ));
                }
                (_, None) => return Err(GenericError::frame(&frame.name, "it has no parent")),
                (_, Some(p)) if p.0 >= k => {
                    return Err(GenericError::frame(
                        &frame.name,
                        "its parent does not come before it",
                    ));
                }
                (_, Some(p)) => p.0,
            };
            let mut translation = [0; 3];
            let mut rotations = Vec::with_capacity(frame.rotations.len());
            if k > 0 {
                for (t, e) in translation.iter_mut().zip(&frame.translation) {
                    *t = tapes.variable(e, Target::Kinematics, &frame.name)?;
                }
                for rotation in &frame.rotations {
                    if planar && rotation.axis != Axis::Y {
                        return Err(GenericError::PlanarRotation {
                            element: frame.name.clone(),
                        });
                    }
                    let slot = tapes.variable(&rotation.angle, Target::Kinematics, &frame.name)?;
                    rotations.push((rotation.axis.index(), slot));
                }
            }
            frames.push(FramePlan {
                parent,
                translation,
                rotations,
            });
        }
        if frames.is_empty() {
            return Err(GenericError::frame("world", "the model has no frames"));
        }

        let mut points = Vec::with_capacity(n_points);
        for point in &model.points {
            let frame = index(&point.name, "frame", point.frame.0, n_frames)?;
            let mut position = [0; 3];
            for (p, e) in position.iter_mut().zip(&point.position) {
                *p = tapes.constant(e, &point.name)?;
            }
            points.push(PointPlan { frame, position });
        }

        let mut bodies = Vec::with_capacity(model.bodies.len());
        for body in &model.bodies {
            let frame = index(&body.name, "frame", body.frame.0, n_frames)?;
            let mass = tapes.constant(&body.mass, &body.name)?;
            let mut cog = [0; 3];
            for (c, e) in cog.iter_mut().zip(&body.cog) {
                *c = tapes.constant(e, &body.name)?;
            }
            let mut inertia = [0; 6];
            for (c, e) in inertia.iter_mut().zip(&body.inertia) {
                *c = tapes.constant(e, &body.name)?;
            }
            bodies.push(BodyPlan {
                frame,
                mass,
                cog,
                inertia,
            });
        }

        let mut couplings = Vec::with_capacity(model.couplings.len());
        for coupling in &model.couplings {
            let name = coupling.name();
            couplings.push(match coupling {
                Coupling::PointToPoint {
                    a,
                    b,
                    stiffness,
                    damping,
                    free_length,
                    ..
                } => CouplingPlan::PointToPoint {
                    a: index(name, "point", a.0, n_points)?,
                    b: index(name, "point", b.0, n_points)?,
                    stiffness: tapes.constant(stiffness, name)?,
                    damping: tapes.constant(damping, name)?,
                    free_length: tapes.constant(free_length, name)?,
                },
                Coupling::Bushing {
                    a,
                    b,
                    axes,
                    translational_stiffness,
                    translational_damping,
                    rotational_stiffness,
                    rotational_damping,
                    ..
                } => {
                    let mut translational = [(0, 0); 3];
                    let mut rotational = [(0, 0); 3];
                    for i in 0..3 {
                        translational[i] = (
                            tapes.constant(&translational_stiffness[i], name)?,
                            tapes.constant(&translational_damping[i], name)?,
                        );
                        rotational[i] = (
                            tapes.constant(&rotational_stiffness[i], name)?,
                            tapes.constant(&rotational_damping[i], name)?,
                        );
                    }
                    CouplingPlan::Bushing {
                        a: index(name, "frame", a.0, n_frames)?,
                        b: index(name, "frame", b.0, n_frames)?,
                        axes: index(name, "frame", axes.0, n_frames)?,
                        translational,
                        rotational,
                    }
                }
                Coupling::OnCoordinate {
                    coordinate,
                    stiffness,
                    damping,
                    free_value,
                    ..
                } => CouplingPlan::OnCoordinate {
                    coordinate: index(name, "coordinate", coordinate.0, model.coordinates.len())?,
                    stiffness: tapes.constant(stiffness, name)?,
                    damping: tapes.constant(damping, name)?,
                    free_value: tapes.constant(free_value, name)?,
                },
            });
        }

        let mut loads = Vec::with_capacity(model.loads.len());
        for load in &model.loads {
            let name = load.name();
            let (Load::Force { components: c, .. } | Load::Torque { components: c, .. }) = load;
            let mut components = [0; 3];
            for (slot, e) in components.iter_mut().zip(c) {
                *slot = tapes.variable(e, Target::Loads, name)?;
            }
            loads.push(match load {
                Load::Force {
                    point,
                    axes,
                    reaction,
                    ..
                } => LoadPlan::Force {
                    point: index(name, "point", point.0, n_points)?,
                    components,
                    axes: index(name, "frame", axes.0, n_frames)?,
                    reaction: reaction
                        .map(|r| index(name, "point", r.0, n_points))
                        .transpose()?,
                },
                Load::Torque {
                    frame,
                    axes,
                    reaction,
                    ..
                } => LoadPlan::Torque {
                    frame: index(name, "frame", frame.0, n_frames)?,
                    components,
                    axes: index(name, "frame", axes.0, n_frames)?,
                    reaction: reaction
                        .map(|r| index(name, "frame", r.0, n_frames))
                        .transpose()?,
                },
            });
        }

        let mut closures = Vec::with_capacity(model.closures.len());
        for closure in &model.closures {
            let name = closure.name();
            closures.push(match closure {
                Closure::Point { a, b, .. } => ClosurePlan::Point {
                    a: index(name, "point", a.0, n_points)?,
                    b: index(name, "point", b.0, n_points)?,
                },
                Closure::PointAlong {
                    a, b, frame, axes, ..
                } => ClosurePlan::PointAlong {
                    a: index(name, "point", a.0, n_points)?,
                    b: index(name, "point", b.0, n_points)?,
                    frame: index(name, "frame", frame.0, n_frames)?,
                    axes: axes.iter().map(|x| x.index()).collect(),
                },
                Closure::Distance { a, b, length, .. } => ClosurePlan::Distance {
                    a: index(name, "point", a.0, n_points)?,
                    b: index(name, "point", b.0, n_points)?,
                    length: tapes.constant(length, name)?,
                },
                Closure::Rotation { a, b, axes, .. } => {
                    if planar && axes.iter().any(|&x| x != Axis::Y) {
                        return Err(GenericError::PlanarRotation {
                            element: name.to_string(),
                        });
                    }
                    ClosurePlan::Rotation {
                        a: index(name, "frame", a.0, n_frames)?,
                        b: index(name, "frame", b.0, n_frames)?,
                        axes: axes.iter().map(|x| x.index()).collect(),
                    }
                }
            });
        }

        let mut kinematic = Vec::with_capacity(tapes.kinematic.len());
        for &quantity in &tapes.kinematic {
            let axis = |a: usize| index("a load", "axis", a, 3);
            kinematic.push(match quantity {
                Kinematic::Deflection(c) | Kinematic::DeflectionRate(c) => {
                    let coupling = index("a load", "coupling", c.0, couplings.len())?;
                    let several = match couplings[coupling] {
                        CouplingPlan::Bushing { .. } => model.dimension == Dimension::Spatial,
                        _ => false,
                    };
                    if several {
                        return Err(GenericError::UnexpectedSymbol {
                            element: model.couplings[coupling].name().to_string(),
                            symbol: "the deflection of a spatial bushing (one per axis)"
                                .to_string(),
                        });
                    }
                    KinematicPlan::Deflection {
                        coupling,
                        rate: matches!(quantity, Kinematic::DeflectionRate(_)),
                    }
                }
                Kinematic::Position(p, a) => KinematicPlan::Position {
                    point: index("a load", "point", p.0, n_points)?,
                    axis: axis(a)?,
                },
                Kinematic::Velocity(p, a) => KinematicPlan::Velocity {
                    point: index("a load", "point", p.0, n_points)?,
                    axis: axis(a)?,
                },
            });
        }

        let mut outputs = Vec::with_capacity(model.outputs.len());
        for output in &model.outputs {
            outputs.push(OutputPlan {
                point: index(&output.name, "point", output.point.0, n_points)?,
                quantity: output.quantity,
            });
        }

        let mut prescribed = Vec::with_capacity(model.prescribed.len());
        for p in &model.prescribed {
            let mut slot = |e: &mbs_spec::Expr| tapes.variable(e, Target::Motion, &p.name);
            prescribed.push(match &p.derivatives {
                None => MotionPlan::Derived(slot(&p.position)?),
                Some([v, a]) => MotionPlan::Given([slot(&p.position)?, slot(v)?, slot(a)?]),
            });
        }

        Ok(Plan {
            dimension: model.dimension,
            prescribed,
            kinematic,
            tapes,
            gravity,
            frames,
            points,
            bodies,
            couplings,
            loads,
            closures,
            outputs,
        })
    }
}
