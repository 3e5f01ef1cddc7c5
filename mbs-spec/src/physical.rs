//! The ranges physics asks of a model's parameter expressions (a body's mass positive, its
//! moments of inertia, every stiffness and damping constant not negative, a distance closure's length positive) and the ranges a
//! spec states for its parameters (`L_A = { value = 0.3, min_exclusive = 0, unit = "m" }`),
//! as one list that a run-time parameter change is checked against. `check` enforces the same
//! rules at the spec values (`elements.rs`, `inertia.rs`, `validate.rs`); this list lets
//! `Multibody::set_parameter` of the generated model and of the generic solver refuse a value
//! that breaks them.

use crate::expr::{Expr, ParameterId, Symbol};
use crate::model::{Closure, CoordinateKind, Coupling, Model};

/// One end of a range.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bound {
    /// The limit (finite; in the quantity's unit).
    pub value: f64,
    /// Whether the limit itself is allowed (`min`, `max`) or not (`min_exclusive`,
    /// `max_exclusive`).
    pub inclusive: bool,
}

/// The values a quantity may take: an optional lower and upper [`Bound`]. The default is
/// unbounded (every finite value).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ParameterRange {
    /// Lower end.
    pub min: Option<Bound>,
    /// Upper end.
    pub max: Option<Bound>,
    /// The unit the spec states for the parameter (`unit = "m"`), free text for messages;
    /// `None` where it states none.
    pub unit: Option<String>,
}

impl ParameterRange {
    /// Whether the range restricts anything.
    pub fn is_bounded(&self) -> bool {
        self.min.is_some() || self.max.is_some()
    }

    /// Whether `value` lies in the range; NaN never does.
    pub fn admits(&self, value: f64) -> bool {
        let above = self.min.is_none_or(|b| {
            if b.inclusive {
                value >= b.value
            } else {
                value > b.value
            }
        });
        let below = self.max.is_none_or(|b| {
            if b.inclusive {
                value <= b.value
            } else {
                value < b.value
            }
        });
        !value.is_nan() && above && below
    }

    /// The rule in words: "must be positive", "must not be negative", "must be at least 0.1",
    /// "must be less than 1", "must lie in [0, 1)"; empty for an unbounded range.
    pub fn rule(&self) -> String {
        match (self.min, self.max) {
            (Some(lo), Some(hi)) => format!(
                "must lie in {}{}, {}{}",
                if lo.inclusive { '[' } else { '(' },
                lo.value,
                hi.value,
                if hi.inclusive { ']' } else { ')' }
            ),
            (
                Some(Bound {
                    value: 0.0,
                    inclusive,
                }),
                None,
            ) => if inclusive {
                "must not be negative"
            } else {
                "must be positive"
            }
            .to_owned(),
            (Some(Bound { value, inclusive }), None) => {
                if inclusive {
                    format!("must be at least {value}")
                } else {
                    format!("must be greater than {value}")
                }
            }
            (None, Some(Bound { value, inclusive })) => {
                if inclusive {
                    format!("must be at most {value}")
                } else {
                    format!("must be less than {value}")
                }
            }
            (None, None) => String::new(),
        }
    }
}

/// One quantity whose range physics (or the spec) fixes.
#[derive(Clone, Debug, PartialEq)]
pub struct SignConstraint {
    /// What it is, by spec names: "the mass of body `cabin`", "parameter `L_A`".
    pub quantity: String,
    /// Its unit.
    pub unit: String,
    /// Its expression in parameters.
    pub expr: Expr,
    /// The values it may take.
    pub range: ParameterRange,
}

impl SignConstraint {
    /// Whether `value` (of [`SignConstraint::expr`]) breaks the constraint; NaN always does.
    pub fn is_violated_by(&self, value: f64) -> bool {
        !self.range.admits(value)
    }

    /// "must be positive", "must not be negative", "must lie in [0, 1]", …
    pub fn rule(&self) -> String {
        self.range.rule()
    }
}

impl Model {
    /// Every range-constrained quantity of the model: the bodies, the couplings (in spec
    /// order), then the parameters with a range in the spec (in [`Model::parameters`] order).
    pub fn sign_constraints(&self) -> Vec<SignConstraint> {
        let mut list = Vec::new();
        let mut push = |quantity: String, unit: &'static str, expr: &Expr, allow_zero: bool| {
            // A literal zero (an axis a planar body or a coupling leaves out) constrains nothing.
            if !matches!(expr, Expr::Number(v) if *v == 0.0) {
                list.push(SignConstraint {
                    quantity,
                    unit: unit.to_owned(),
                    expr: expr.clone(),
                    range: ParameterRange {
                        min: Some(Bound {
                            value: 0.0,
                            inclusive: allow_zero,
                        }),
                        max: None,
                        unit: None,
                    },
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
        // The spec's own ranges last: where a physical rule breaks too, its message (which
        // says what the value is for) comes first.
        for (i, parameter) in self.parameters.iter().enumerate() {
            if parameter.range.is_bounded() {
                list.push(SignConstraint {
                    quantity: format!("parameter `{}`", parameter.name),
                    unit: parameter.range.unit.clone().unwrap_or_default(),
                    expr: Expr::Symbol(Symbol::Parameter(ParameterId(i))),
                    range: parameter.range.clone(),
                });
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
        assert_eq!(list[0].rule(), "must be positive");
        assert_eq!(list[2].rule(), "must not be negative");
        assert!(list[0].is_violated_by(0.0) && !list[2].is_violated_by(0.0));
        assert!(list[2].is_violated_by(f64::NAN) && list[2].is_violated_by(-1.0));
        assert!(!list[0].is_violated_by(1e-300));
    }
}
