//! The spec as written: serde types mirroring the TOML layout, every value wrapped in
//! [`toml::Spanned`] so that validation can point back into the file. Nothing here is checked
//! beyond its TOML type; `validate` turns these into the checked [`crate::Model`].

use std::fmt;

use serde::Deserialize;
use serde::de::{self, IgnoredAny, SeqAccess, Visitor};
use toml::Spanned;

/// A value that may be an expression or a (nested) list of them: a TOML number, a string
/// holding an expression, or an array of such values.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum RawValue {
    /// A TOML integer or float.
    Number(f64),
    /// A TOML string, to be parsed as an expression.
    Text(String),
    /// A TOML array.
    List(Vec<Spanned<RawValue>>),
}

impl<'de> Deserialize<'de> for RawValue {
    fn deserialize<D: de::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        deserializer.deserialize_any(RawValueVisitor)
    }
}

struct RawValueVisitor;

impl<'de> Visitor<'de> for RawValueVisitor {
    type Value = RawValue;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a number, an expression string, or an array of them")
    }

    fn visit_i64<E: de::Error>(self, v: i64) -> Result<RawValue, E> {
        // Spec integers are small; the conversion is exact below 2^53.
        Ok(RawValue::Number(v as f64))
    }

    fn visit_u64<E: de::Error>(self, v: u64) -> Result<RawValue, E> {
        Ok(RawValue::Number(v as f64))
    }

    fn visit_f64<E: de::Error>(self, v: f64) -> Result<RawValue, E> {
        Ok(RawValue::Number(v))
    }

    fn visit_str<E: de::Error>(self, v: &str) -> Result<RawValue, E> {
        Ok(RawValue::Text(v.to_owned()))
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<RawValue, A::Error> {
        let mut items = Vec::new();
        while let Some(item) = seq.next_element::<Spanned<RawValue>>()? {
            items.push(item);
        }
        Ok(RawValue::List(items))
    }
}

/// A spanned string field.
pub(crate) type Name = Spanned<String>;
/// A spanned expression-or-list field.
pub(crate) type Value = Spanned<RawValue>;

/// `[model]`
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawModel {
    pub name: Name,
    pub dimension: Name,
    /// The plane of a planar model, `"xz"` (default) or `"xy"` (see `plane.rs`).
    #[serde(default)]
    pub plane: Option<Name>,
    pub gravity: Value,
    /// Free text for the reader; not used.
    #[serde(default, rename = "description")]
    pub _description: Option<IgnoredAny>,
}

/// `[[coordinates]]`
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawCoordinate {
    pub name: Name,
    pub kind: Name,
    #[serde(default)]
    pub reference: Option<Value>,
    #[serde(default)]
    pub minimal: Option<Spanned<bool>>,
    /// A prescribed (rheonomic) coordinate: its value as an expression of `t`, parameters
    /// (and inputs, with both derivatives given), see `prescribed.rs`.
    #[serde(default)]
    pub prescribed: Option<Value>,
    /// Its first time derivative, given instead of derived (m/s or rad/s).
    #[serde(default)]
    pub prescribed_velocity: Option<Value>,
    /// Its second time derivative, given instead of derived (m/s² or rad/s²).
    #[serde(default)]
    pub prescribed_acceleration: Option<Value>,
}

/// `[[inputs]]` written as a table.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawInput {
    pub name: Name,
    /// Free text for the reader; not used.
    #[serde(default, rename = "description")]
    pub _description: Option<IgnoredAny>,
}

/// An elementary rotation `{ axis = "y", angle = "beta_b" }`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawRotation {
    pub axis: Name,
    pub angle: Value,
}

/// `[[frames]]`
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawFrame {
    pub name: Name,
    #[serde(default)]
    pub parent: Option<Name>,
    #[serde(default)]
    pub translation: Option<Value>,
    #[serde(default)]
    pub rotations: Vec<Spanned<RawRotation>>,
    /// Coordinates added to the translation along a parent axis (`(axis, coordinate)`); only
    /// joint shorthands produce these.
    #[serde(skip)]
    pub slides: Vec<(Name, Name)>,
    /// Whether a joint shorthand produced this frame (its translation is called `at`).
    #[serde(skip)]
    pub from_joint: bool,
}

/// `[[bodies]]`
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawBody {
    pub name: Name,
    pub frame: Name,
    pub mass: Value,
    pub inertia: Value,
    #[serde(default)]
    pub cog: Option<Value>,
}

/// `[[points]]`
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawPoint {
    pub name: Name,
    pub frame: Name,
    #[serde(default)]
    pub position: Option<Value>,
}

/// `[[couplings]]` with `type = "point_to_point"`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawPointToPoint {
    #[serde(rename = "type")]
    pub _type: IgnoredAny,
    pub name: Name,
    pub a: Name,
    pub b: Name,
    pub stiffness: Value,
    #[serde(default)]
    pub damping: Option<Value>,
    #[serde(default)]
    pub free_length: Option<Value>,
}

/// `[[couplings]]` with `type = "bushing"`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawBushing {
    #[serde(rename = "type")]
    pub _type: IgnoredAny,
    pub name: Name,
    pub a: Name,
    pub b: Name,
    #[serde(default)]
    pub axes: Option<Name>,
    #[serde(default)]
    pub translational_stiffness: Option<Value>,
    #[serde(default)]
    pub translational_damping: Option<Value>,
    #[serde(default)]
    pub rotational_stiffness: Option<Value>,
    #[serde(default)]
    pub rotational_damping: Option<Value>,
}

/// `[[couplings]]` with `type = "rotational"`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawRotational {
    #[serde(rename = "type")]
    pub _type: IgnoredAny,
    pub name: Name,
    pub a: Name,
    pub b: Name,
    #[serde(default)]
    pub axes: Option<Name>,
    pub stiffness: Value,
    #[serde(default)]
    pub damping: Option<Value>,
}

/// `[[couplings]]` with `type = "coordinate"`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawOnCoordinate {
    #[serde(rename = "type")]
    pub _type: IgnoredAny,
    pub name: Name,
    pub coordinate: Name,
    pub stiffness: Value,
    #[serde(default)]
    pub damping: Option<Value>,
    #[serde(default)]
    pub free_value: Option<Value>,
}

/// `[[loads]]` with `type = "force"`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawForce {
    #[serde(rename = "type")]
    pub _type: IgnoredAny,
    pub name: Name,
    pub at: Name,
    pub components: Value,
    #[serde(default)]
    pub axes: Option<Name>,
    #[serde(default)]
    pub reaction: Option<Name>,
}

/// `[[loads]]` with `type = "torque"`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawTorque {
    #[serde(rename = "type")]
    pub _type: IgnoredAny,
    pub name: Name,
    pub frame: Name,
    pub components: Value,
    #[serde(default)]
    pub axes: Option<Name>,
    #[serde(default)]
    pub reaction: Option<Name>,
}

/// `[[closures]]` with `type = "point"`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawPointClosure {
    #[serde(rename = "type")]
    pub _type: IgnoredAny,
    pub name: Name,
    pub a: Name,
    pub b: Name,
    /// Only these directions are closed (axes of `frame`); all of the dimension if absent.
    #[serde(default)]
    pub axes: Option<Spanned<Vec<Name>>>,
    /// The frame whose axes `axes` refers to; the world if absent.
    #[serde(default)]
    pub frame: Option<Name>,
}

/// `[[closures]]` with `type = "distance"`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawDistanceClosure {
    #[serde(rename = "type")]
    pub _type: IgnoredAny,
    pub name: Name,
    pub a: Name,
    pub b: Name,
    pub length: Value,
}

/// `[[closures]]` with `type = "rotation"`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawRotationClosure {
    #[serde(rename = "type")]
    pub _type: IgnoredAny,
    pub name: Name,
    pub a: Name,
    pub b: Name,
    #[serde(default)]
    pub axes: Option<Spanned<Vec<Name>>>,
}

/// `[[outputs]]`
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawOutput {
    pub name: Name,
    pub point: Name,
    pub quantity: Name,
}

/// A coupling of any type.
#[derive(Debug)]
pub(crate) enum RawCoupling {
    PointToPoint(RawPointToPoint),
    Bushing(RawBushing),
    Rotational(RawRotational),
    OnCoordinate(RawOnCoordinate),
}

/// A load of any type.
#[derive(Debug)]
pub(crate) enum RawLoad {
    Force(RawForce),
    Torque(RawTorque),
}

/// A closure of any type.
#[derive(Debug)]
pub(crate) enum RawClosure {
    Point(RawPointClosure),
    Rotation(RawRotationClosure),
    Distance(RawDistanceClosure),
}

/// A parameter `name = value` from `[parameters]`, or `name = { value = …, min = …, … }`
/// with a range annotation.
#[derive(Debug)]
pub(crate) struct RawParameter {
    pub name: Name,
    pub value: Value,
    /// The range annotation; all `None` for a plain `name = value`.
    pub range: RawRange,
}

/// The annotated form of a parameter: `{ value = 0.3, min_exclusive = 0, unit = "m" }`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawAnnotatedParameter {
    pub value: Value,
    pub min: Option<Spanned<f64>>,
    pub min_exclusive: Option<Spanned<f64>>,
    pub max: Option<Spanned<f64>>,
    pub max_exclusive: Option<Spanned<f64>>,
    pub unit: Option<Spanned<String>>,
    /// Free text, ignored.
    #[serde(default, rename = "description")]
    pub _description: Option<IgnoredAny>,
}

/// Range keys of an annotated parameter (bounds are plain numbers, in the parameter's unit).
#[derive(Debug, Default)]
pub(crate) struct RawRange {
    /// Inclusive lower bound: `value ≥ min`.
    pub min: Option<Spanned<f64>>,
    /// Exclusive lower bound: `value > min_exclusive`.
    pub min_exclusive: Option<Spanned<f64>>,
    /// Inclusive upper bound: `value ≤ max`.
    pub max: Option<Spanned<f64>>,
    /// Exclusive upper bound: `value < max_exclusive`.
    pub max_exclusive: Option<Spanned<f64>>,
    /// The unit, free text for messages (`"m"`, `"kg m^2"`).
    pub unit: Option<Spanned<String>>,
}

/// The whole document, with the elements that could be read. `broken` lists names of
/// elements that failed to deserialize (per namespace), so that references to them do not
/// produce follow-up errors.
#[derive(Debug, Default)]
pub(crate) struct RawSpec {
    pub model: Option<RawModel>,
    pub parameters: Vec<RawParameter>,
    pub coordinates: Vec<RawCoordinate>,
    /// The `[[coordinates]]` entries with `prescribed`, moved out of `coordinates` before
    /// validation (`prescribed::split`), so that a free coordinate's index is its `y^b` index.
    pub prescribed: Vec<RawCoordinate>,
    pub inputs: Vec<Name>,
    pub frames: Vec<RawFrame>,
    pub bodies: Vec<RawBody>,
    pub points: Vec<RawPoint>,
    pub couplings: Vec<RawCoupling>,
    pub loads: Vec<RawLoad>,
    pub closures: Vec<RawClosure>,
    pub outputs: Vec<RawOutput>,
    pub joints: Vec<crate::joints::RawJoint>,
    /// (section, name) of elements that could not be read.
    pub broken: Vec<(&'static str, String)>,
    /// Span of the first coordinate element, for the loop-count diagnostic.
    pub coordinates_span: Option<std::ops::Range<usize>>,
}
