//! What each emitted function computes: its arguments, its output buffer, and the assignments
//! (one per output entry, zero or not) with the spec elements they come from.

use super::Context;
use super::functions::{Arg, Assignment, Output, Plan};
use crate::eom::{Equations, JacobianMode};
use crate::symbolic::ExprId;

/// Comments list at most this many contributing elements in full; longer lists (an entry of
/// `M^b` near the root of an N-link chain has N bodies, so listing them all is `O(N³)` text)
/// are shortened to their first and last ones and the count.
pub const LISTED_SOURCES: usize = 12;

fn sources(label: String, elements: &[String]) -> Option<String> {
    match elements {
        [] => Some(label),
        _ if elements.len() <= LISTED_SOURCES => Some(format!("{label}: {}", elements.join(", "))),
        [first, second, .., last] => Some(format!(
            "{label}: {first}, {second}, …, {last} ({} elements)",
            elements.len()
        )),
        _ => Some(format!("{label}: {}", elements.join(", "))),
    }
}

/// Targets `prefix[i]` for a vector.
fn vector(
    prefix: &str,
    exprs: &[ExprId],
    comment: &dyn Fn(usize) -> Option<String>,
) -> Vec<Assignment> {
    (exprs.iter().enumerate())
        .map(|(i, &expr)| Assignment {
            expr,
            target: format!("{prefix}[{i}]"),
            comment: comment(i),
            heading: false,
        })
        .collect()
}

/// Targets `prefix[i][j]` for a full matrix.
fn matrix(prefix: &str, rows: &[Vec<ExprId>], label: &str) -> Vec<Assignment> {
    let mut out = Vec::new();
    for (i, row) in rows.iter().enumerate() {
        for (j, &expr) in row.iter().enumerate() {
            out.push(Assignment {
                expr,
                target: format!("{prefix}[{i}][{j}]"),
                comment: (j == 0).then(|| format!("{label} row {i}")),
                heading: true,
            });
        }
    }
    out
}

/// Structural zeros of a list of expressions.
fn zeros(equations: &Equations, exprs: impl IntoIterator<Item = ExprId>) -> usize {
    exprs
        .into_iter()
        .filter(|&e| equations.arena.is_zero(e))
        .count()
}

/// Structural zeros among the `n²` entries of `M^b` (those not stored, and stored ones that
/// are zero), counted from its stored entries.
fn mass_matrix_zeros(equations: &Equations) -> usize {
    let n = equations.mass_matrix.dimension();
    let non_zero: usize = (equations.mass_matrix.upper())
        .filter(|&(_, _, e)| !equations.arena.is_zero(e))
        .map(|(i, j, _)| if i == j { 1 } else { 2 })
        .sum();
    n * n - non_zero
}

/// The assignments of `M^b`, the statements copying the non-zero upper entries into the
/// lower triangle, and the number of structural zeros left out.
struct MassMatrixPlan {
    assignments: Vec<Assignment>,
    mirror: Vec<String>,
    implicit_zeros: usize,
}

/// The upper triangle of `M^b` into `prefix[i][j]` (and the structurally zero entries of the
/// lower one), and the statements copying the non-zero upper entries into the lower triangle.
/// With `sparse` (the function zeroes its output in bulk, see [`Plan::implicit_zeros`]), the
/// structural zeros are left out and counted instead: the plan is then the size of the
/// non-zero entries (a diagonal `M^b` of 10 000 bodies has 10⁸ entries and 10⁴ non-zero).
fn mass_matrix(
    equations: &Equations,
    names: &[String],
    prefix: &str,
    sparse: bool,
) -> MassMatrixPlan {
    let mut assignments = Vec::new();
    let mut mirror = Vec::new();
    let n = equations.open_dofs();
    // Sparse: the stored entries of the upper triangle only (their cost, not n²); dense: every
    // entry, as the function writes them all.
    let entries: Vec<(usize, usize, ExprId)> = if sparse {
        equations.mass_matrix.upper().collect()
    } else {
        (0..n)
            .flat_map(|i| (i..n).map(move |j| (i, j)))
            .map(|(i, j)| (i, j, equations.mass_matrix.get(i, j)))
            .collect()
    };
    // Entries of the full matrix written non-zero (those left to the bulk zeroing: the rest).
    let mut written = 0;
    for (i, j, expr) in entries {
        let zero = equations.arena.is_zero(expr);
        if zero && sparse {
            continue;
        }
        written += if i == j { 1 } else { 2 };
        assignments.push(Assignment {
            expr,
            target: format!("{prefix}[{i}][{j}]"),
            comment: sources(
                format!("M[{}, {}]", names[i], names[j]),
                equations.mass_matrix_sources(i, j),
            ),
            heading: false,
        });
        if i != j {
            if zero {
                // A structural zero like any other (written as `0.0` or by the bulk zeroing).
                assignments.push(Assignment {
                    expr,
                    target: format!("{prefix}[{j}][{i}]"),
                    comment: None,
                    heading: false,
                });
            } else {
                mirror.push(format!("{prefix}[{j}][{i}] = {prefix}[{i}][{j}];"));
            }
        }
    }
    MassMatrixPlan {
        assignments,
        mirror,
        implicit_zeros: if sparse { n * n - written } else { 0 },
    }
}

/// Every function, in emission order.
pub fn plans(equations: &Equations, context: &Context<'_>) -> Vec<Plan> {
    use Arg::{
        Accelerations, CoordinateTangents, Coordinates, InputTangents, Inputs, Parameters, Time,
        Velocities, VelocityTangents,
    };
    let model = context.model;
    let names: Vec<String> = model.coordinates.iter().map(|c| c.name.clone()).collect();
    let (n, nc, nu, no) = (
        model.open_dofs(),
        model.constraint_count(),
        model.inputs.len(),
        model.output_components(),
    );
    let k_comment = |i: usize| sources(format!("k[{}]", names[i]), &equations.k_sources[i]);
    let q_comment = |i: usize| sources(format!("q[{}]", names[i]), &equations.q_sources[i]);
    let c_comment = |i: usize| Some(equations.c_sources[i].clone());
    let out_comment = |i: usize| Some(format!("output {}", equations.output_names[i]));
    let args_doc = |args: &[Arg], out: &str| {
        let list: Vec<&str> = args.iter().map(|a| a.doc()).collect();
        format!(" Arguments, in order: {}, {out}.", list.join(", "))
    };

    // Whether an output is zeroed in bulk: more than half of its entries are structural
    // zeros (the rule of `Compiled::body`).
    let bulk = |zeros: usize, entries: usize| 2 * zeros > entries;
    let m_zeros = mass_matrix_zeros(equations);
    let mass = mass_matrix(equations, &names, "m", bulk(m_zeros, n * n));
    // Prescribed coordinates move frames with `t` (and inputs): then `M^b` and `k^b` take
    // them too (`eom::prescribed`); other models keep their signatures.
    let motion: &[Arg] = if model.prescribed.is_empty() {
        &[]
    } else {
        &[Inputs, Time]
    };
    let with_motion = |args: &[Arg]| -> Vec<Arg> { args.iter().chain(motion).copied().collect() };
    // Closures on frames a prescribed coordinate moves take `t` (`c(y^b, t)`), and `u` too
    // where a motion given by inputs moves one (`c(y^b, u, t)`); outputs on such points `u`
    // and `t`; the others keep theirs.
    let closures_move = model.closures_depend_on_time();
    let closure_motion: &[Arg] = if model.closures_depend_on_inputs() {
        &[Inputs, Time]
    } else if closures_move {
        &[Time]
    } else {
        &[]
    };
    let closure_args =
        |args: &[Arg]| -> Vec<Arg> { args.iter().chain(closure_motion).copied().collect() };
    let output_args = {
        let mut args = vec![Parameters, Coordinates, Velocities, Accelerations];
        if model.outputs_depend_on_time() {
            args.extend([Inputs, Time]);
        }
        args
    };
    let prepared = &context.prepared_type;
    let h = equations.parameter_constants.len();
    let mut plans = vec![Plan {
        name: "parameter_constants",
        docs: vec![
            format!(
                " The {h} parameter-only subexpressions of the functions below (sums and \
                 products of parameters), computed once per parameter set by \
                 [`{prepared}::new`] and read there as `p.__h[i]`."
            ),
            args_doc(&[Arg::ParameterValues], "`h`"),
        ],
        args: vec![Arg::ParameterValues],
        output: Output::Vector("h", h),
        assignments: vector("h", &equations.parameter_constants, &|_| None),
        epilogue: Vec::new(),
        implicit_zeros: 0,
    }];
    plans.push(Plan {
        name: "mass_matrix",
        docs: vec![
            " Mass matrix `M^b(y^b)` of the open loop (kg, kg m, kg m²), symmetric, written \
             row-major into `m`."
                .to_owned(),
            args_doc(&with_motion(&[Parameters, Coordinates]), "`m` (f^b × f^b)"),
        ],
        args: with_motion(&[Parameters, Coordinates]),
        output: Output::Matrix("m", n, n),
        assignments: mass.assignments,
        epilogue: mass.mirror,
        implicit_zeros: mass.implicit_zeros,
    });
    plans.push(Plan {
        name: "k",
        docs: vec![
            " `k^b(y^b, ẏ^b)`: Coriolis, centrifugal and gyroscopic forces plus the spring \
             and damper forces of the couplings (N, N m), into `k`."
                .to_owned(),
            args_doc(
                &with_motion(&[Parameters, Coordinates, Velocities]),
                "`k` (f^b)",
            ),
        ],
        args: with_motion(&[Parameters, Coordinates, Velocities]),
        output: Output::Vector("k", n),
        assignments: vector("k", &equations.k, &k_comment),
        epilogue: Vec::new(),
        implicit_zeros: 0,
    });
    plans.push(Plan {
        name: "q",
        docs: vec![
            " `q^b(y^b, ẏ^b, u, t)`: gravity and the applied forces and torques (N, N m), \
             into `q`."
                .to_owned(),
            args_doc(
                &[Parameters, Coordinates, Velocities, Inputs, Time],
                "`q` (f^b)",
            ),
        ],
        args: vec![Parameters, Coordinates, Velocities, Inputs, Time],
        output: Output::Vector("q", n),
        assignments: vector("q", &equations.q, &q_comment),
        epilogue: Vec::new(),
        implicit_zeros: 0,
    });
    plans.push(Plan {
        name: "closing_conditions",
        docs: vec![
            " Closing conditions `c(y^b)` (m, rad); zero on the constraint manifold.".to_owned(),
            args_doc(&closure_args(&[Parameters, Coordinates]), "`c` (q)"),
        ],
        args: closure_args(&[Parameters, Coordinates]),
        output: Output::Vector("c", nc),
        assignments: vector("c", &equations.c, &c_comment),
        epilogue: Vec::new(),
        implicit_zeros: 0,
    });
    plans.push(Plan {
        name: "closing_jacobian",
        docs: vec![
            " Closing Jacobian `C = ∂c/∂y^b`, row-major into `cj`.".to_owned(),
            args_doc(&closure_args(&[Parameters, Coordinates]), "`cj` (q × f^b)"),
        ],
        args: closure_args(&[Parameters, Coordinates]),
        output: Output::Matrix("cj", nc, n),
        assignments: matrix("cj", &equations.closing_jacobian, "C"),
        epilogue: Vec::new(),
        implicit_zeros: 0,
    });
    plans.push(Plan {
        name: "gamma",
        docs: vec![
            " `γ = ∂(C ẏ^b)/∂y^b · ẏ^b` (m/s², rad/s²), so that `C ÿ^b + γ = 0`.".to_owned(),
            args_doc(
                &closure_args(&[Parameters, Coordinates, Velocities]),
                "`gamma` (q)",
            ),
        ],
        args: closure_args(&[Parameters, Coordinates, Velocities]),
        output: Output::Vector("gamma", nc),
        assignments: vector("gamma", &equations.gamma, &c_comment),
        epilogue: Vec::new(),
        implicit_zeros: 0,
    });
    if closures_move {
        plans.push(Plan {
            name: "closing_rate",
            docs: vec![
                " `c_t = ∂c/∂t` (m/s, rad/s): the closures' motion with the prescribed \
                 coordinates, so that `C ẏ^b + c_t = 0`."
                    .to_owned(),
                args_doc(&closure_args(&[Parameters, Coordinates]), "`c_t` (q)"),
            ],
            args: closure_args(&[Parameters, Coordinates]),
            output: Output::Vector("c_t", nc),
            assignments: vector("c_t", &equations.closing_rate, &c_comment),
            epilogue: Vec::new(),
            implicit_zeros: 0,
        });
    }

    // The combined evaluation: one program over everything the dynamics need.
    let evaluation_entries = n * n + 2 * n + nc * (n + 2);
    let evaluation_zeros = m_zeros
        + zeros(equations, equations.k.iter().copied())
        + zeros(equations, equations.q.iter().copied())
        + zeros(equations, equations.c.iter().copied())
        + zeros(
            equations,
            equations.closing_jacobian.iter().flatten().copied(),
        )
        + zeros(equations, equations.gamma.iter().copied());
    let all_mass = mass_matrix(
        equations,
        &names,
        "out.mass_matrix",
        bulk(evaluation_zeros, evaluation_entries),
    );
    let mut all = all_mass.assignments;
    all.extend(vector("out.k", &equations.k, &k_comment));
    all.extend(vector("out.q", &equations.q, &q_comment));
    all.extend(vector("out.c", &equations.c, &c_comment));
    all.extend(matrix(
        "out.closing_jacobian",
        &equations.closing_jacobian,
        "C",
    ));
    all.extend(vector("out.gamma", &equations.gamma, &c_comment));
    let evaluation = &context.evaluation_type;
    plans.push(Plan {
        name: "evaluate",
        docs: vec![
            format!(
                " `M^b`, `k^b`, `q^b`, `c`, `C` and `γ` at one state, sharing their common \
                 subexpressions, into `out` (see [`{evaluation}`] for units)."
            ),
            args_doc(
                &[Parameters, Coordinates, Velocities, Inputs, Time],
                "`out`",
            ),
        ],
        args: vec![Parameters, Coordinates, Velocities, Inputs, Time],
        output: Output::Struct(evaluation.clone(), evaluation_entries),
        assignments: all,
        epilogue: all_mass.mirror,
        implicit_zeros: all_mass.implicit_zeros,
    });
    plans.push(Plan {
        name: "outputs",
        docs: vec![
            " Outputs: world components of point positions (m), velocities (m/s) and \
             accelerations (m/s², given `ÿ^b`), in the order of `OUTPUT_NAMES`."
                .to_owned(),
            args_doc(&output_args, "`out` (outputs)"),
        ],
        args: output_args.clone(),
        output: Output::Vector("out", no),
        assignments: vector("out", &equations.outputs, &out_comment),
        epilogue: Vec::new(),
        implicit_zeros: 0,
    });
    plans.push(Plan {
        name: "potential_energy",
        docs: vec![
            " Potential energy (J) of gravity and of the coupling springs at `y^b`.".to_owned(),
            format!(
                "{} Returns the energy.",
                args_doc(&[Parameters, Coordinates], "nothing else")
            ),
        ],
        args: vec![Parameters, Coordinates],
        output: Output::Scalar,
        assignments: vec![Assignment {
            expr: equations.potential_energy,
            target: String::new(),
            comment: Some("gravity of every body and every coupling spring".to_owned()),
            heading: false,
        }],
        epilogue: Vec::new(),
        implicit_zeros: 0,
    });
    plans.push(Plan {
        name: "characteristic_length",
        docs: vec![
            " The model's size `ℓ` (m): the largest distance of a point or a frame origin from \
             the world origin at the reference configuration; the loop closures scale their \
             Newton tolerance on length conditions by it."
                .to_owned(),
            format!(
                "{} Returns the length.",
                args_doc(&[Parameters], "nothing else")
            ),
        ],
        args: vec![Parameters],
        output: Output::Scalar,
        assignments: vec![Assignment {
            expr: equations.characteristic_length,
            target: String::new(),
            comment: Some("the largest distance from the world origin".to_owned()),
            heading: false,
        }],
        epilogue: Vec::new(),
        implicit_zeros: 0,
    });
    let tangent_comment = |i: usize| Some(format!("δr[{}]", names[i]));
    let full_state = [
        Parameters,
        Coordinates,
        Velocities,
        Accelerations,
        Inputs,
        Time,
    ];
    let mut tangent_args = full_state.to_vec();
    tangent_args.extend([CoordinateTangents, VelocityTangents, InputTangents]);
    if equations.jacobian_mode == JacobianMode::Omitted {
        return plans;
    }
    plans.push(Plan {
        name: "residual_tangent",
        docs: vec![
            " Directional derivative of the residual `r = M^b ÿ^b + k^b − q^b`: \
             `(∂r/∂y^b) dy + (∂r/∂ẏ^b) dyd + (∂r/∂u) du` (N, N m per unit of the direction), \
             exact (forward mode), into `out`."
                .to_owned(),
            args_doc(&tangent_args, "`out` (f^b)"),
        ],
        args: tangent_args,
        output: Output::Vector("out", n),
        assignments: vector("out", &equations.residual_tangent, &tangent_comment),
        epilogue: Vec::new(),
        implicit_zeros: 0,
    });
    if equations.jacobian_mode == JacobianMode::Symbolic {
        let jacobians = &context.jacobians_type;
        let mut residual = matrix("out.d_coordinates", &equations.d_coordinates, "∂r/∂y");
        residual.extend(matrix("out.d_velocities", &equations.d_velocities, "∂r/∂ẏ"));
        residual.extend(matrix("out.d_inputs", &equations.d_inputs, "∂r/∂u"));
        plans.push(Plan {
            name: "residual_jacobians",
            docs: vec![
                format!(
                    " Jacobians of the residual `r = M^b ÿ^b + k^b − q^b` with respect to \
                     `y^b`, `ẏ^b` and `u`, into `out` (see [`{jacobians}`])."
                ),
                args_doc(&full_state, "`out`"),
            ],
            args: full_state.to_vec(),
            output: Output::Struct(jacobians.clone(), n * (2 * n + nu)),
            assignments: residual,
            epilogue: Vec::new(),
            implicit_zeros: 0,
        });
    }
    plans
}
