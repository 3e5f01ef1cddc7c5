//! The signs physics asks of a model's parameter expressions (a body's mass positive, its
//! moments of inertia, every stiffness and damping constant not negative, a distance closure's
//! length positive), as a list that a
//! run-time parameter change is checked against. `check` enforces the same rules at the spec
//! values (`elements.rs`, `inertia.rs`); this list lets `Multibody::set_parameter` of the
//! generated model and of the generic solver refuse a value that breaks them.

use crate::expr::Expr;
use crate::model::{Closure, CoordinateKind, Coupling, Model};

/// One quantity whose sign physics fixes.
#[derive(Clone, Debug, PartialEq)]
pub struct SignConstraint {
    /// What it is, by spec names: "the mass of body `cabin`".
    pub quantity: String,
    /// Its unit.
    pub unit: &'static str,
    /// Its expression in parameters.
    pub expr: Expr,
    /// Whether zero is allowed (a stiffness may be zero, a mass may not).
    pub allow_zero: bool,
}

impl SignConstraint {
    /// Whether `value` (of [`SignConstraint::expr`]) breaks the constraint; NaN always does.
    pub fn is_violated_by(&self, value: f64) -> bool {
        value.is_nan() || value < 0.0 || (!self.allow_zero && value == 0.0)
    }

    /// "must be positive" or "must not be negative".
    pub fn rule(&self) -> &'static str {
        if self.allow_zero {
            "must not be negative"
        } else {
            "must be positive"
        }
    }
}

impl Model {
    /// Every sign-constrained quantity of the model, bodies first, then couplings, in spec
    /// order.
    pub fn sign_constraints(&self) -> Vec<SignConstraint> {
        let mut list = Vec::new();
        let mut push = |quantity: String, unit: &'static str, expr: &Expr, allow_zero: bool| {
            // A literal zero (an axis a planar body or a coupling leaves out) constrains nothing.
            if !matches!(expr, Expr::Number(v) if *v == 0.0) {
                list.push(SignConstraint {
                    quantity,
                    unit,
                    expr: expr.clone(),
                    allow_zero,
                });
            }
        };
        for body in &self.bodies {
            push(
                format!("the mass of body `{}`", body.name),
                "kg",
                &body.mass,
                false,
            );
            for (axis, moment) in ["I_xx", "I_yy", "I_zz"].iter().zip(&body.inertia) {
                push(
                    format!("the moment of inertia {axis} of body `{}`", body.name),
                    "kg m²",
                    moment,
                    true,
                );
            }
        }
        for coupling in &self.couplings {
            let name = coupling.name();
            match coupling {
                Coupling::PointToPoint {
                    stiffness, damping, ..
                } => {
                    push(format!("the stiffness of `{name}`"), "N/m", stiffness, true);
                    push(format!("the damping of `{name}`"), "N s/m", damping, true);
                }
                Coupling::OnCoordinate {
                    coordinate,
                    stiffness,
                    damping,
                    ..
                } => {
                    let rotational = self
                        .coordinates
                        .get(coordinate.0)
                        .is_some_and(|c| c.kind == CoordinateKind::Rotational);
                    let (k_unit, d_unit) = if rotational {
                        ("N m/rad", "N m s/rad")
                    } else {
                        ("N/m", "N s/m")
                    };
                    push(
                        format!("the stiffness of `{name}`"),
                        k_unit,
                        stiffness,
                        true,
                    );
                    push(format!("the damping of `{name}`"), d_unit, damping, true);
                }
                Coupling::Bushing {
                    translational_stiffness,
                    translational_damping,
                    rotational_stiffness,
                    rotational_damping,
                    ..
                } => {
                    let groups: [(&str, &str, &[Expr; 3]); 4] = [
                        ("translational stiffness", "N/m", translational_stiffness),
                        ("translational damping", "N s/m", translational_damping),
                        ("rotational stiffness", "N m/rad", rotational_stiffness),
                        ("rotational damping", "N m s/rad", rotational_damping),
                    ];
                    for (what, unit, exprs) in groups {
                        for (axis, e) in ["x", "y", "z"].iter().zip(exprs) {
                            push(format!("the {what} ({axis}) of `{name}`"), unit, e, true);
                        }
                    }
                }
            }
        }
        for closure in &self.closures {
            if let Closure::Distance { name, length, .. } = closure {
                push(
                    format!("the length of closure `{name}`"),
                    "m",
                    length,
                    false,
                );
            }
        }
        list
    }
}

#[cfg(test)]
mod tests {

    const SPEC: &str = r#"
[model]
name = "m"
dimension = "planar"
gravity = [0, "-g"]

[parameters]
g = 9.81
m = 2.0
k = 100.0
d = "sqrt(k)"

[[coordinates]]
name = "x"
kind = "translational"

[[frames]]
name = "f"
translation = ["x", 0]

[[bodies]]
name = "cart"
frame = "f"
mass = "m"
inertia = 0.5

[[couplings]]
type = "coordinate"
name = "spring"
coordinate = "x"
stiffness = "k"
damping = "d"
"#;

    #[test]
    fn masses_inertias_and_constants_are_listed() {
        let model = crate::parse_str(SPEC, "m.toml").unwrap();
        let list = model.sign_constraints();
        let quantities: Vec<&str> = list.iter().map(|c| c.quantity.as_str()).collect();
        assert_eq!(
            quantities,
            [
                "the mass of body `cart`",
                "the moment of inertia I_yy of body `cart`",
                "the stiffness of `spring`",
                "the damping of `spring`"
            ]
        );
        assert!(!list[0].allow_zero && list[2].allow_zero);
        assert!(list[0].is_violated_by(0.0) && !list[2].is_violated_by(0.0));
        assert!(list[2].is_violated_by(f64::NAN) && list[2].is_violated_by(-1.0));
        assert!(!list[0].is_violated_by(1e-300));
    }
}
