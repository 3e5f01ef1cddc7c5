//! The specs shipped in the repository validate, have the documented sizes, and describe the
//! geometry and physics they claim. The checks evaluate the frame chain in this file by hand
//! (3×3 rotations, finite differences) from the conventions stated in `model.rs`, and compare
//! with numbers taken from MODEL.md and textbook formulas, not from the code under test.

use std::path::PathBuf;

use mbs_spec::{Axis, Closure, Expr, Load, Model, Symbol};

fn spec(relative: &str) -> Model {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join(relative);
    mbs_spec::load(&path).unwrap_or_else(|e| panic!("{relative} does not validate:\n{e}"))
}

type Vec3 = [f64; 3];
type Mat3 = [[f64; 3]; 3];

fn mat_vec(m: &Mat3, v: &Vec3) -> Vec3 {
    [0, 1, 2].map(|i| m[i][0] * v[0] + m[i][1] * v[1] + m[i][2] * v[2])
}

fn mat_mat(a: &Mat3, b: &Mat3) -> Mat3 {
    [0, 1, 2].map(|i| [0, 1, 2].map(|j| (0..3).map(|k| a[i][k] * b[k][j]).sum()))
}

/// The elementary rotation about `axis` (model.rs: about y, `[[c, 0, s], [0, 1, 0], [-s, 0, c]]`).
fn elementary(axis: Axis, angle: f64) -> Mat3 {
    let (s, c) = angle.sin_cos();
    match axis {
        Axis::X => [[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]],
        Axis::Y => [[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]],
        Axis::Z => [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]],
    }
}

/// A configuration of the model evaluated numerically.
struct Pose {
    /// Per frame: origin (m), rotation to world, and the summed y angle (planar use).
    frames: Vec<(Vec3, Mat3, f64)>,
}

struct Evaluator<'m> {
    model: &'m Model,
    inputs: Vec<f64>,
}

impl Evaluator<'_> {
    fn value(&self, e: &Expr, y: &[f64]) -> f64 {
        e.eval(&|s| match s {
            Symbol::Parameter(p) => self.model.parameters[p.0].value,
            Symbol::Coordinate(q) => y[q.0],
            Symbol::Input(u) => self.inputs[u.0],
            Symbol::Time => 0.0,
            // The shipped specs' loads do not read velocities, and this evaluator does not
            // follow prescribed motions; NaN would show if either were used here.
            Symbol::Velocity(_) | Symbol::Prescribed(_) | Symbol::Kinematic(_) => f64::NAN,
        })
    }

    fn vector(&self, e: &[Expr; 3], y: &[f64]) -> Vec3 {
        [0, 1, 2].map(|i| self.value(&e[i], y))
    }

    fn pose(&self, y: &[f64]) -> Pose {
        let identity = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        let mut frames: Vec<(Vec3, Mat3, f64)> = Vec::new();
        for f in &self.model.frames {
            let (origin, rotation, angle) = match f.parent {
                None => ([0.0; 3], identity, 0.0),
                Some(p) => frames[p.0],
            };
            let t = mat_vec(&rotation, &self.vector(&f.translation, y));
            let origin = [0, 1, 2].map(|i| origin[i] + t[i]);
            let mut rotation = rotation;
            let mut angle = angle;
            for r in &f.rotations {
                let a = self.value(&r.angle, y);
                rotation = mat_mat(&rotation, &elementary(r.axis, a));
                if r.axis == Axis::Y {
                    angle += a;
                }
            }
            frames.push((origin, rotation, angle));
        }
        Pose { frames }
    }

    /// World position of a point given in frame coordinates.
    fn world(&self, pose: &Pose, frame: usize, local: &Vec3) -> Vec3 {
        let (origin, rotation, _) = &pose.frames[frame];
        let r = mat_vec(rotation, local);
        [0, 1, 2].map(|i| origin[i] + r[i])
    }

    fn point(&self, y: &[f64], name: &str) -> Vec3 {
        let p = self
            .model
            .points
            .iter()
            .find(|p| p.name == name)
            .unwrap_or_else(|| panic!("no point {name}"));
        self.world(&self.pose(y), p.frame.0, &self.vector(&p.position, y))
    }

    /// All closing conditions, world components of the dimension.
    fn closures(&self, y: &[f64]) -> Vec<f64> {
        let mut c = Vec::new();
        for closure in &self.model.closures {
            let Closure::Point { a, b, .. } = closure else {
                panic!("only point closures here")
            };
            let (a, b) = (&self.model.points[a.0], &self.model.points[b.0]);
            let (ra, rb) = (self.point(y, &a.name), self.point(y, &b.name));
            for &i in self.model.dimension.components() {
                c.push(rb[i] - ra[i]);
            }
        }
        c
    }

    /// Generalized applied forces (gravity and loads) by virtual work, with central
    /// differences of the positions (step `h`); forces taken at `y`.
    fn applied_forces(&self, y: &[f64]) -> Vec<f64> {
        let h = 1e-6;
        let pose = self.pose(y);
        let g = self.vector(&self.model.gravity, y);
        let mut q = vec![0.0; y.len()];
        for j in 0..y.len() {
            let (mut plus, mut minus) = (y.to_vec(), y.to_vec());
            plus[j] += h;
            minus[j] -= h;
            let (pose_p, pose_m) = (self.pose(&plus), self.pose(&minus));
            let velocity = |frame: usize, local: &Vec3| {
                let (a, b) = (
                    self.world(&pose_p, frame, local),
                    self.world(&pose_m, frame, local),
                );
                [0, 1, 2].map(|i| (a[i] - b[i]) / (2.0 * h))
            };
            let dot = |a: Vec3, b: Vec3| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
            for body in &self.model.bodies {
                let m = self.value(&body.mass, y);
                q[j] += m * dot(g, velocity(body.frame.0, &self.vector(&body.cog, y)));
            }
            for load in &self.model.loads {
                match load {
                    Load::Force {
                        point,
                        components,
                        axes,
                        reaction,
                        ..
                    } => {
                        let force = mat_vec(&pose.frames[axes.0].1, &self.vector(components, y));
                        let p = &self.model.points[point.0];
                        q[j] += dot(force, velocity(p.frame.0, &self.vector(&p.position, y)));
                        if let Some(r) = reaction {
                            let r = &self.model.points[r.0];
                            q[j] -= dot(force, velocity(r.frame.0, &self.vector(&r.position, y)));
                        }
                    }
                    Load::Torque {
                        frame,
                        components,
                        reaction,
                        ..
                    } => {
                        // Planar: the y torque does work on the summed y angle of the frame.
                        let t = self.value(&components[1], y);
                        let turn = |k: usize| (pose_p.frames[k].2 - pose_m.frames[k].2) / (2.0 * h);
                        q[j] += t * turn(frame.0);
                        if let Some(r) = reaction {
                            q[j] -= t * turn(r.0);
                        }
                    }
                }
            }
        }
        q
    }
}

fn reference(model: &Model) -> Vec<f64> {
    model.coordinates.iter().map(|c| c.reference).collect()
}

fn parameter(model: &Model, name: &str) -> f64 {
    model.parameters[model.parameter(name).unwrap().0].value
}

fn assert_close(actual: &[f64], expected: &[f64], tolerance: f64, what: &str) {
    assert_eq!(actual.len(), expected.len(), "{what}");
    for (a, e) in actual.iter().zip(expected) {
        assert!(
            (a - e).abs() <= tolerance,
            "{what}: {actual:?} != {expected:?}"
        );
    }
}

/// x and z of a spatial vector.
fn xz(v: Vec3) -> [f64; 2] {
    [v[0], v[2]]
}

#[test]
fn pts2d_has_the_papers_sizes() {
    let model = spec("pts-model/specs/pts2d.toml");
    assert_eq!(
        (
            model.open_dofs(),
            model.constraint_count(),
            model.minimal_dofs()
        ),
        (10, 4, 6)
    );
    let names = |v: Vec<&str>| v.join(" ");
    assert_eq!(
        names(model.coordinates.iter().map(|c| c.name.as_str()).collect()),
        "x_b z_b beta_b x_c z_c beta_c l_1 beta_1 l_2 beta_2"
    );
    assert_eq!(
        names(model.inputs.iter().map(|u| u.name.as_str()).collect()),
        "F_A1 F_A2 F_bx F_bz T_b F_dx T_d"
    );
    assert_eq!(
        (model.bodies.len(), model.frames.len(), model.outputs.len()),
        (4, 7, 3)
    );
    // Table 2 values, and the dampings as √stiffness (MODEL.md prints 1000 and 2782.1).
    assert_eq!(parameter(&model, "I_A"), 0.075);
    assert!((parameter(&model, "d_betaB") - 2782.1).abs() < 0.05);
    assert_eq!(parameter(&model, "d_xB"), 1000.0);
}

#[test]
fn pts2d_reference_configuration_closes_and_matches_model_md() {
    let model = spec("pts-model/specs/pts2d.toml");
    let eval = Evaluator {
        model: &model,
        inputs: vec![0.0; model.inputs.len()],
    };
    let y = reference(&model);
    assert_close(
        &y,
        &[0.0, 0.0, 0.0, 0.915, -0.6, 0.0, 0.3, 0.0, 0.3, 0.0],
        1e-12,
        "reference y^b",
    );
    assert_close(&eval.closures(&y), &[0.0; 4], 1e-12, "c(y_ref)");
    // Point positions of MODEL.md in the reference configuration.
    for (name, expected) in [
        ("O", [0.0, 0.0]),
        ("B_s", [0.0, 0.0]),
        ("C_b", [0.165, -0.6]),
        ("B_1", [0.415, -0.9]),
        ("B_2", [1.415, -0.9]),
        ("P_1", [0.415, -0.6]),
        ("P_2", [1.415, -0.6]),
        ("C_c", [0.915, 0.163]),
        ("A_end_1", [0.415, -0.6]),
        ("C_A1", [0.415, -0.75]),
        ("C_A2", [1.415, -0.75]),
    ] {
        assert_close(&xz(eval.point(&y, name)), &expected, 1e-12, name);
    }
    // Body CoGs coincide with the named points.
    let pose = eval.pose(&y);
    let cog = |name: &str| {
        let b = model.bodies.iter().find(|b| b.name == name).unwrap();
        xz(eval.world(&pose, b.frame.0, &eval.vector(&b.cog, &y)))
    };
    assert_close(&cog("frame_body"), &[0.165, -0.6], 1e-12, "C_b");
    assert_close(&cog("cabin_body"), &[0.915, 0.163], 1e-12, "C_c");
    assert_close(&cog("rod_body_2"), &[1.415, -0.75], 1e-12, "C_A2");
    // Chapter 5: cabin and frame rigidly rotating about B_s have about 10 Hz.
    let i_o = 1000.0
        + 1000.0 * (0.915f64.powi(2) + 0.163f64.powi(2))
        + 20.0
        + 200.0 * (0.165f64.powi(2) + 0.6f64.powi(2));
    let hz = (parameter(&model, "k_betaB") / i_o).sqrt() / (2.0 * std::f64::consts::PI);
    assert!(
        (i_o - 1961.2).abs() < 0.05 && (hz - 9.998).abs() < 5e-4,
        "{i_o} {hz}"
    );
}

#[test]
fn pts2d_closure_follows_the_actuator_when_perturbed() {
    // Turning actuator 1 by β_1 moves its tip to B_1 + l_1 (sin β, cos β) (MODEL.md's rotation
    // maps the axis +z to [sin β, cos β]); the closure residual follows.
    let model = spec("pts-model/specs/pts2d.toml");
    let eval = Evaluator {
        model: &model,
        inputs: vec![0.0; model.inputs.len()],
    };
    let mut y = reference(&model);
    let (beta, stroke) = (0.2f64, 0.35f64);
    y[7] = beta;
    y[6] = stroke;
    let tip = xz(eval.point(&y, "A_end_1"));
    let expected = [0.415 + stroke * beta.sin(), -0.9 + stroke * beta.cos()];
    assert_close(&tip, &expected, 1e-12, "tip of actuator 1");
    let c = eval.closures(&y);
    assert_close(
        &c[..2],
        &[0.415 - expected[0], -0.6 - expected[1]],
        1e-12,
        "c_A1 = r_P1 − r_A1,end",
    );
}

/// Residual of `Q = Cᵀ λ` (least squares over λ): zero iff the applied forces are balanced by
/// constraint forces alone, i.e. the configuration is a static equilibrium.
fn equilibrium_residual(eval: &Evaluator<'_>, y: &[f64]) -> f64 {
    let q = eval.applied_forces(y);
    let h = 1e-6;
    let n = y.len();
    let m = eval.closures(y).len();
    let mut jacobian = vec![vec![0.0; n]; m];
    for j in 0..n {
        let (mut plus, mut minus) = (y.to_vec(), y.to_vec());
        plus[j] += h;
        minus[j] -= h;
        let (cp, cm) = (eval.closures(&plus), eval.closures(&minus));
        for i in 0..m {
            jacobian[i][j] = (cp[i] - cm[i]) / (2.0 * h);
        }
    }
    // Normal equations (C Cᵀ) λ = C Q, solved by Gaussian elimination with partial pivoting.
    let mut a: Vec<Vec<f64>> = (0..m)
        .map(|i| {
            let mut row: Vec<f64> = (0..m)
                .map(|k| (0..n).map(|j| jacobian[i][j] * jacobian[k][j]).sum())
                .collect();
            row.push((0..n).map(|j| jacobian[i][j] * q[j]).sum());
            row
        })
        .collect();
    for col in 0..m {
        let pivot = (col..m)
            .max_by(|&x, &y| a[x][col].abs().total_cmp(&a[y][col].abs()))
            .unwrap();
        a.swap(col, pivot);
        let pivot_row = a[col].clone();
        for (r, row) in a.iter_mut().enumerate() {
            if r != col {
                let f = row[col] / pivot_row[col];
                for (entry, p) in row.iter_mut().zip(&pivot_row).skip(col) {
                    *entry -= f * p;
                }
            }
        }
    }
    let lambda: Vec<f64> = (0..m).map(|i| a[i][m] / a[i][i]).collect();
    (0..n)
        .map(|j| (q[j] - (0..m).map(|i| jacobian[i][j] * lambda[i]).sum::<f64>()).abs())
        .fold(0.0, f64::max)
}

#[test]
fn pts2d_equation_4_inputs_hold_the_reference_configuration() {
    let model = spec("pts-model/specs/pts2d.toml");
    let g: f64 = 9.81;
    let (m_b, m_c, m_a): (f64, f64, f64) = (200.0, 1000.0, 10.0);
    let f_a = (m_c / 2.0 + m_a) * g;
    let f_bz = (m_c + m_b + 2.0 * m_a) * g;
    let t_b = -g * (m_b * 0.165 + (m_c + 2.0 * m_a) * 0.915);
    assert!(
        (f_a - 5003.1).abs() < 0.05 && (f_bz - 11968.2).abs() < 0.05 && (t_b + 9479.4).abs() < 0.05
    );
    // u = [F_A1, F_A2, F_bx, F_bz, T_b, F_dx, T_d]
    let balanced = Evaluator {
        model: &model,
        inputs: vec![f_a, f_a, 0.0, f_bz, t_b, 0.0, 0.0],
    };
    let y = reference(&model);
    // Forces are ~1e4 N; central differences with h = 1e-6 are exact for the linear position
    // dependence of a translation and accurate to ~1e-8 for the rotations.
    let residual = equilibrium_residual(&balanced, &y);
    assert!(residual < 1e-4, "unbalanced by {residual}");
    // The check can fail: without the virtual torque T_b, the frame is not in equilibrium.
    let unbalanced = Evaluator {
        model: &model,
        inputs: vec![f_a, f_a, 0.0, f_bz, 0.0, 0.0, 0.0],
    };
    assert!(equilibrium_residual(&unbalanced, &y) > 1000.0);
    // Nor with the actuator force of a lighter cabin.
    let light = Evaluator {
        model: &model,
        inputs: vec![f_a - 10.0, f_a - 10.0, 0.0, f_bz, t_b, 0.0, 0.0],
    };
    assert!(equilibrium_residual(&light, &y) > 1.0);
}

#[test]
fn pts2d_springs_are_relaxed_in_the_reference_configuration() {
    let model = spec("pts-model/specs/pts2d.toml");
    let eval = Evaluator {
        model: &model,
        inputs: vec![0.0; model.inputs.len()],
    };
    let y = reference(&model);
    for c in &model.couplings {
        if let mbs_spec::Coupling::OnCoordinate {
            coordinate,
            free_value,
            ..
        } = c
        {
            assert_eq!(eval.value(free_value, &y), y[coordinate.0], "{}", c.name());
        }
    }
}

#[test]
fn double_pendulum_has_the_textbook_linear_modes() {
    let model = spec("tests/specs/double_pendulum.toml");
    assert_eq!(
        (
            model.open_dofs(),
            model.constraint_count(),
            model.minimal_dofs()
        ),
        (2, 0, 2)
    );
    let eval = Evaluator {
        model: &model,
        inputs: vec![],
    };
    let y0 = reference(&model);
    // Mass matrix M = Σ m Jᵀ J of the point masses, stiffness K = ∂²V/∂y² with V = −Σ m g·r.
    let h = 1e-5;
    let cogs = |y: &[f64]| -> Vec<(f64, Vec3)> {
        let pose = eval.pose(y);
        model
            .bodies
            .iter()
            .map(|b| {
                (
                    eval.value(&b.mass, y),
                    eval.world(&pose, b.frame.0, &eval.vector(&b.cog, y)),
                )
            })
            .collect()
    };
    let shifted = |i: usize, d: f64| {
        let mut y = y0.clone();
        y[i] += d;
        y
    };
    let jac = |i: usize| -> Vec<Vec3> {
        let (p, m) = (cogs(&shifted(i, h)), cogs(&shifted(i, -h)));
        p.iter()
            .zip(&m)
            .map(|(a, b)| [0, 1, 2].map(|k| (a.1[k] - b.1[k]) / (2.0 * h)))
            .collect()
    };
    let g = 9.81;
    let potential = |y: &[f64]| cogs(y).iter().map(|(m, r)| m * g * r[2]).sum::<f64>();
    let (j0, j1) = (jac(0), jac(1));
    let dot = |a: &Vec3, b: &Vec3| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let mass = |a: &[Vec3], b: &[Vec3]| (0..2).map(|k| dot(&a[k], &b[k])).sum::<f64>(); // m = 1
    let m = [
        [mass(&j0, &j0), mass(&j0, &j1)],
        [mass(&j1, &j0), mass(&j1, &j1)],
    ];
    let second = |i: usize, j: usize| {
        let at = |di: f64, dj: f64| {
            let mut y = y0.clone();
            y[i] += di;
            y[j] += dj;
            potential(&y)
        };
        let e = 1e-4;
        (at(e, e) - at(e, -e) - at(-e, e) + at(-e, -e)) / (4.0 * e * e)
    };
    let k = [[second(0, 0), second(0, 1)], [second(1, 0), second(1, 1)]];
    // det(K − ω² M) = 0: a ω⁴ + b ω² + c = 0.
    let a = m[0][0] * m[1][1] - m[0][1] * m[1][0];
    let b = -(k[0][0] * m[1][1] + k[1][1] * m[0][0] - k[0][1] * m[1][0] - k[1][0] * m[0][1]);
    let c = k[0][0] * k[1][1] - k[0][1] * k[1][0];
    let root = (b * b - 4.0 * a * c).sqrt();
    let mut w2 = [(-b - root) / (2.0 * a), (-b + root) / (2.0 * a)];
    w2.sort_by(f64::total_cmp);
    let expected = [g * (2.0 - 2f64.sqrt()), g * (2.0 + 2f64.sqrt())];
    // Finite-difference error of the second derivative with e = 1e-4 is ~1e-7 relative.
    assert_close(&w2, &expected, 1e-5, "ω² of the double pendulum");
}

#[test]
fn slider_crank_closes_at_dead_centre_and_has_one_dof() {
    let model = spec("tests/specs/slider_crank.toml");
    assert_eq!(
        (
            model.open_dofs(),
            model.constraint_count(),
            model.minimal_dofs()
        ),
        (3, 2, 1)
    );
    let eval = Evaluator {
        model: &model,
        inputs: vec![0.0],
    };
    let y = reference(&model);
    assert_close(&y, &[0.0, 0.0, 0.4], 1e-15, "reference");
    assert_close(&eval.closures(&y), &[0.0, 0.0], 1e-15, "c(y_ref)");
    // A hand-solved configuration: crank at φ, rod at absolute angle θ with r sin φ = −L sin θ
    // (the pin and the slider share z = 0), slider at x = r cos φ + L cos θ.
    let (r, l, phi) = (0.1f64, 0.3f64, 0.7f64);
    let theta = (-r * phi.sin() / l).asin();
    let closed = [phi, theta - phi, r * phi.cos() + l * theta.cos()];
    assert_close(&eval.closures(&closed), &[0.0, 0.0], 1e-15, "c at φ = 0.7");
    assert!(matches!(
        model.loads[0],
        Load::Torque {
            reaction: Some(mbs_spec::FrameId::WORLD),
            ..
        }
    ));
}

#[test]
fn spatial_double_pendulum_hangs_along_minus_z() {
    let model = spec("tests/specs/spatial_double_pendulum.toml");
    assert_eq!(
        (
            model.open_dofs(),
            model.constraint_count(),
            model.minimal_dofs()
        ),
        (4, 0, 4)
    );
    assert_eq!(model.output_components(), 6);
    let eval = Evaluator {
        model: &model,
        inputs: vec![],
    };
    assert_close(
        &eval.point(&[0.0; 4], "tip"),
        &[0.0, 0.0, -2.0],
        1e-15,
        "tip at rest",
    );
    // Turning the first joint about x by α swings the whole chain in the y–z plane.
    let a = 0.3f64;
    assert_close(
        &eval.point(&[a, 0.0, 0.0, 0.0], "tip"),
        &[0.0, 2.0 * a.sin(), -2.0 * a.cos()],
        1e-15,
        "tip after α1",
    );
    // The 3×3 and 6-entry inertia notations give the same tensor.
    assert_eq!(model.bodies[0].inertia, model.bodies[1].inertia);
}

#[test]
fn spring_mass_validates() {
    let model = spec("tests/specs/spring_mass.toml");
    assert_eq!(
        (
            model.open_dofs(),
            model.constraint_count(),
            model.minimal_dofs()
        ),
        (1, 0, 1)
    );
    assert_eq!(model.inputs.len(), 1);
    let eval = Evaluator {
        model: &model,
        inputs: vec![0.0],
    };
    // Spring relaxed at z = 0: anchor and attachment are one free length apart.
    let (anchor, attachment) = (
        eval.point(&[0.0], "anchor"),
        eval.point(&[0.0], "attachment"),
    );
    assert_eq!(anchor[2] - attachment[2], parameter(&model, "h"));
}

#[test]
fn the_example_in_spec_md_validates() {
    let doc = include_str!("../SPEC.md");
    let start = doc.find("```toml\n").expect("SPEC.md has a TOML example") + "```toml\n".len();
    let end = start + doc[start..].find("```").unwrap();
    let model =
        mbs_spec::parse_str(&doc[start..end], "SPEC.md example").unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(
        (model.open_dofs(), model.minimal_dofs(), model.outputs.len()),
        (1, 1, 1)
    );
    // The bob hangs l below the pivot; by the rotation convention R(β) [0, −l] = [−l sin β, −l cos β].
    let eval = Evaluator {
        model: &model,
        inputs: vec![],
    };
    let l = parameter(&model, "l");
    assert_close(
        &xz(eval.point(&[0.3], "tip")),
        &[-l * 0.3f64.sin(), -l * 0.3f64.cos()],
        1e-15,
        "tip",
    );
}

#[test]
fn spatial_bushings_validates() {
    let model = spec("tests/specs/spatial_bushings.toml");
    assert_eq!(
        (
            model.open_dofs(),
            model.constraint_count(),
            model.minimal_dofs()
        ),
        (8, 1, 7)
    );
    assert_eq!(model.inputs.len(), 2);
    let eval = Evaluator {
        model: &model,
        inputs: vec![0.0; 2],
    };
    // At the reference the block sits at z = −0.003 m unrotated and the arm's x axis (turned
    // about x only, by gamma_0) still points along world x: tip at block + (0.2, 0, 0.1) + (L, 0, 0).
    let reference: Vec<f64> = model.coordinates.iter().map(|c| c.reference).collect();
    assert_close(
        &eval.point(&reference, "arm_tip"),
        &[1.0, 0.0, 0.097],
        1e-15,
        "arm tip at the reference",
    );
}
