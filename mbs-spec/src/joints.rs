//! Joint shorthands (`[[joints]]`): the paper's Table 1 elements — revolute, prismatic, planar
//! free, spatial free and rigid clamping — and the compound joints translation (planar and
//! spatial), spherical, universal and cylindrical, written as such and expanded into a frame
//! plus the coordinates it moves by. A joint's coordinates are declared by the joint unless they
//! are already listed in `[[coordinates]]` (which then fixes their order in `y^b`).
//!
//! Every compound joint is one frame whose translation is `at` plus its sliding coordinates
//! along the parent's axes and whose rotations are elementary rotations by its angles, in the
//! order its coordinates are listed:
//!
//! | type | coordinates | frame |
//! |---|---|---|
//! | `translation` | planar `[x, z]`, spatial `[x, y, z]` (m) | slides along the parent's axes, no rotation |
//! | `spherical` | `[α, β, γ]` (rad), spatial only | `R = R_x(α) R_y(β) R_z(γ)` (Cardan); singular at `β = ±π/2`, where the x and z turns share an axis |
//! | `universal` | `[θ₁, θ₂]` (rad), spatial only | `R = R_a₁(θ₁) R_a₂(θ₂)` about `axes = [a₁, a₂]` (default `["x", "y"]`, distinct) |
//! | `cylindrical` | `[θ, s]` (rad, m), spatial only | slides by `s` along `axis` (default `z`) and turns by `θ` about it |

use serde::Deserialize;
use serde::de::IgnoredAny;
use toml::Spanned;

use crate::check::Checker;
use crate::raw::{Name, RawCoordinate, RawFrame, RawRotation, RawSpec, RawValue, Value};

/// `type = "revolute"`: a frame turned by one rotational coordinate about `axis`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawRevolute {
    #[serde(rename = "type")]
    pub _type: IgnoredAny,
    pub name: Name,
    #[serde(default)]
    pub parent: Option<Name>,
    #[serde(default)]
    pub at: Option<Value>,
    #[serde(default)]
    pub axis: Option<Name>,
    pub coordinate: Name,
    #[serde(default)]
    pub reference: Option<Value>,
    #[serde(default)]
    pub minimal: Option<Spanned<bool>>,
}

/// `type = "prismatic"`: a frame shifted by one translational coordinate along `axis`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawPrismatic {
    #[serde(rename = "type")]
    pub _type: IgnoredAny,
    pub name: Name,
    #[serde(default)]
    pub parent: Option<Name>,
    #[serde(default)]
    pub at: Option<Value>,
    pub axis: Name,
    pub coordinate: Name,
    #[serde(default)]
    pub reference: Option<Value>,
    #[serde(default)]
    pub minimal: Option<Spanned<bool>>,
}

/// `type = "planar_free"` (`[x, z, β]`) or `"spatial_free"` (`[x, y, z, α, β, γ]`, Cardan
/// angles about x, then y, then z).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawFree {
    #[serde(rename = "type")]
    pub _type: IgnoredAny,
    pub name: Name,
    #[serde(default)]
    pub parent: Option<Name>,
    #[serde(default)]
    pub at: Option<Value>,
    pub coordinates: Spanned<Vec<Name>>,
    #[serde(default)]
    pub reference: Option<Value>,
    #[serde(default)]
    pub minimal: Option<Spanned<bool>>,
}

/// `type = "universal"`: two rotations about two distinct axes (`axes`, default `["x", "y"]`).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawUniversal {
    #[serde(rename = "type")]
    pub _type: IgnoredAny,
    pub name: Name,
    #[serde(default)]
    pub parent: Option<Name>,
    #[serde(default)]
    pub at: Option<Value>,
    #[serde(default)]
    pub axes: Option<Spanned<Vec<Name>>>,
    pub coordinates: Spanned<Vec<Name>>,
    #[serde(default)]
    pub reference: Option<Value>,
    #[serde(default)]
    pub minimal: Option<Spanned<bool>>,
}

/// `type = "cylindrical"`: a turn about and a slide along one axis (`axis`, default `z`).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawCylindrical {
    #[serde(rename = "type")]
    pub _type: IgnoredAny,
    pub name: Name,
    #[serde(default)]
    pub parent: Option<Name>,
    #[serde(default)]
    pub at: Option<Value>,
    #[serde(default)]
    pub axis: Option<Name>,
    pub coordinates: Spanned<Vec<Name>>,
    #[serde(default)]
    pub reference: Option<Value>,
    #[serde(default)]
    pub minimal: Option<Spanned<bool>>,
}

/// `type = "clamp"`: a frame rigidly fixed to its parent.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawClamp {
    #[serde(rename = "type")]
    pub _type: IgnoredAny,
    pub name: Name,
    #[serde(default)]
    pub parent: Option<Name>,
    #[serde(default)]
    pub at: Option<Value>,
    #[serde(default)]
    pub rotations: Vec<Spanned<RawRotation>>,
}

/// A joint of any type.
#[derive(Debug)]
pub(crate) enum RawJoint {
    Revolute(RawRevolute),
    Prismatic(RawPrismatic),
    /// `true` for `spatial_free`.
    Free(RawFree, bool),
    /// `translation`: slides only.
    Translation(RawFree),
    /// `spherical`: three Cardan angles.
    Spherical(RawFree),
    Universal(RawUniversal),
    Cylindrical(RawCylindrical),
    Clamp(RawClamp),
}

/// The joint types, for messages.
pub(crate) const JOINT_TYPES: &[&str] = &[
    "revolute",
    "prismatic",
    "planar_free",
    "spatial_free",
    "translation",
    "spherical",
    "universal",
    "cylindrical",
    "clamp",
];

/// A coordinate a joint moves by.
struct JointCoordinate<'a> {
    name: &'a Name,
    kind: &'static str,
    reference: Option<Value>,
    minimal: Option<Spanned<bool>>,
}

/// Replace every joint by its frame and the coordinates it declares.
///
/// In an x–y model (`xy`) the joints use the spec's axes (slides along x and y, turns about
/// z); `plane::to_xz` translates them with the rest of the spec afterwards.
pub(crate) fn expand(c: &mut Checker<'_>, raw: &mut RawSpec, xy: bool) {
    let joints = std::mem::take(&mut raw.joints);
    let mut new_coordinates = Vec::new();
    let planar = raw
        .model
        .as_ref()
        .map(|m| m.dimension.get_ref() == "planar");
    for joint in &joints {
        let (frame, coordinates) = match joint {
            RawJoint::Revolute(j) => {
                let default = if xy { "z" } else { "y" };
                let axis = j
                    .axis
                    .clone()
                    .unwrap_or_else(|| Spanned::new(j.name.span(), default.to_owned()));
                let angle = Spanned::new(
                    j.coordinate.span(),
                    RawValue::Text(j.coordinate.get_ref().clone()),
                );
                let rotation = Spanned::new(j.coordinate.span(), RawRotation { axis, angle });
                let frame = frame(&j.name, &j.parent, &j.at, vec![rotation], vec![]);
                (
                    frame,
                    vec![JointCoordinate {
                        name: &j.coordinate,
                        kind: "rotational",
                        reference: j.reference.clone(),
                        minimal: j.minimal.clone(),
                    }],
                )
            }
            RawJoint::Prismatic(j) => {
                let frame = frame(
                    &j.name,
                    &j.parent,
                    &j.at,
                    vec![],
                    vec![(j.axis.clone(), j.coordinate.clone())],
                );
                (
                    frame,
                    vec![JointCoordinate {
                        name: &j.coordinate,
                        kind: "translational",
                        reference: j.reference.clone(),
                        minimal: j.minimal.clone(),
                    }],
                )
            }
            RawJoint::Free(j, spatial) => {
                let Some(expanded) = free(c, j, *spatial, planar, xy) else {
                    raw.broken.push(("frame", j.name.get_ref().clone()));
                    continue;
                };
                expanded
            }
            RawJoint::Translation(j) => {
                let slides: &[&str] = if planar == Some(true) {
                    if xy { &["x", "y"] } else { &["x", "z"] }
                } else {
                    &["x", "y", "z"]
                };
                let motions = slides
                    .iter()
                    .map(|a| Motion::Slide(fixed(a, &j.name)))
                    .collect();
                let shape = Shape {
                    kind: "translation",
                    list: if planar == Some(true) {
                        if xy { "[x, y]" } else { "[x, z]" }
                    } else {
                        "[x, y, z]"
                    },
                    spatial_only: false,
                    motions,
                };
                let Some(expanded) = compound(c, j, shape, planar) else {
                    raw.broken.push(("frame", j.name.get_ref().clone()));
                    continue;
                };
                expanded
            }
            RawJoint::Spherical(j) => {
                let motions = ["x", "y", "z"]
                    .iter()
                    .map(|a| Motion::Turn(fixed(a, &j.name)))
                    .collect();
                let shape = Shape {
                    kind: "spherical",
                    list: "[α, β, γ]",
                    spatial_only: true,
                    motions,
                };
                let Some(expanded) = compound(c, j, shape, planar) else {
                    raw.broken.push(("frame", j.name.get_ref().clone()));
                    continue;
                };
                expanded
            }
            RawJoint::Universal(j) => {
                let Some(expanded) = universal(c, j, planar) else {
                    raw.broken.push(("frame", j.name.get_ref().clone()));
                    continue;
                };
                expanded
            }
            RawJoint::Cylindrical(j) => {
                let axis = j.axis.clone().unwrap_or_else(|| fixed("z", &j.name));
                let shape = Shape {
                    kind: "cylindrical",
                    list: "[θ, s]",
                    spatial_only: true,
                    motions: vec![Motion::Turn(axis.clone()), Motion::Slide(axis)],
                };
                let free = RawFree {
                    _type: IgnoredAny,
                    name: j.name.clone(),
                    parent: j.parent.clone(),
                    at: j.at.clone(),
                    coordinates: j.coordinates.clone(),
                    reference: j.reference.clone(),
                    minimal: j.minimal.clone(),
                };
                let Some((frame, coordinates)) = compound(c, &free, shape, planar) else {
                    raw.broken.push(("frame", j.name.get_ref().clone()));
                    continue;
                };
                // The coordinates borrow from `free`; re-borrow them from the joint itself.
                let coordinates = rebind(coordinates, &j.coordinates);
                (frame, coordinates)
            }
            RawJoint::Clamp(j) => (
                frame(&j.name, &j.parent, &j.at, j.rotations.clone(), vec![]),
                vec![],
            ),
        };
        raw.frames.push(frame);
        for q in coordinates {
            declare(c, raw, &mut new_coordinates, q);
        }
    }
    raw.coordinates.extend(new_coordinates);
    // Coordinates (and frames) in file order, wherever they were written.
    raw.coordinates.sort_by_key(|q| q.name.span().start);
    raw.frames.sort_by_key(|f| f.name.span().start);
}

fn frame(
    name: &Name,
    parent: &Option<Name>,
    at: &Option<Value>,
    rotations: Vec<Spanned<RawRotation>>,
    slides: Vec<(Name, Name)>,
) -> RawFrame {
    RawFrame {
        name: name.clone(),
        parent: parent.clone(),
        translation: at.clone(),
        rotations,
        slides,
        from_joint: true,
    }
}

/// A free joint: slides along every axis of the dimension, then turns about every axis.
fn free<'j>(
    c: &mut Checker<'_>,
    j: &'j RawFree,
    spatial: bool,
    planar: Option<bool>,
    xy: bool,
) -> Option<(RawFrame, Vec<JointCoordinate<'j>>)> {
    let kind = if spatial {
        "spatial_free"
    } else {
        "planar_free"
    };
    if planar == Some(spatial) {
        let dimension = if spatial { "planar" } else { "spatial" };
        c.error(
            j.name.span(),
            format!(
                "joint `{}` is {kind}, which does not exist in a {dimension} model",
                j.name.get_ref()
            ),
            None,
        );
        return None;
    }
    let (slides, turns): (&[&str], &[&str]) = if spatial {
        (&["x", "y", "z"], &["x", "y", "z"])
    } else if xy {
        (&["x", "y"], &["z"])
    } else {
        (&["x", "z"], &["y"])
    };
    let names = j.coordinates.get_ref();
    let count = slides.len() + turns.len();
    if names.len() != count {
        let list = if spatial {
            "[x, y, z, α, β, γ]"
        } else {
            "[x, z, β]"
        };
        c.error(
            j.coordinates.span(),
            format!(
                "a {kind} joint has {count} coordinates {list}, found {}",
                names.len()
            ),
            None,
        );
        return None;
    }
    let references: Vec<Option<Value>> = match &j.reference {
        None => vec![None; count],
        Some(value) => match value.get_ref() {
            RawValue::List(items) if items.len() == count => {
                items.iter().cloned().map(Some).collect()
            }
            _ => {
                c.error(
                    value.span(),
                    format!("`reference` of a {kind} joint must be an array of {count} values"),
                    None,
                );
                return None;
            }
        },
    };
    let axis = |a: &str, n: &Name| Spanned::new(n.span(), a.to_owned());
    let slides = slides
        .iter()
        .zip(names)
        .map(|(a, n)| (axis(a, n), n.clone()))
        .collect();
    let rotations = turns
        .iter()
        .zip(&names[slides_len(spatial)..])
        .map(|(a, n)| {
            Spanned::new(
                n.span(),
                RawRotation {
                    axis: axis(a, n),
                    angle: Spanned::new(n.span(), RawValue::Text(n.get_ref().clone())),
                },
            )
        })
        .collect();
    let coordinates = names
        .iter()
        .zip(references)
        .enumerate()
        .map(|(i, (name, reference))| JointCoordinate {
            name,
            kind: if i < slides_len(spatial) {
                "translational"
            } else {
                "rotational"
            },
            reference,
            minimal: j.minimal.clone(),
        })
        .collect();
    Some((
        frame(&j.name, &j.parent, &j.at, rotations, slides),
        coordinates,
    ))
}

/// One coordinate's motion in a compound joint: a slide along, or a turn about, an axis.
enum Motion {
    Slide(Name),
    Turn(Name),
}

/// A compound joint's type: its name and coordinate list for messages, and its motions in the
/// order of its coordinates.
struct Shape {
    kind: &'static str,
    list: &'static str,
    spatial_only: bool,
    motions: Vec<Motion>,
}

/// An axis name the joint type fixes, located at the joint's name.
fn fixed(axis: &str, at: &Name) -> Name {
    Spanned::new(at.span(), axis.to_owned())
}

/// The same coordinates, named by `names` (equal to the ones they were made from).
fn rebind<'j>(
    coordinates: Vec<JointCoordinate<'_>>,
    names: &'j Spanned<Vec<Name>>,
) -> Vec<JointCoordinate<'j>> {
    coordinates
        .into_iter()
        .zip(names.get_ref())
        .map(|(q, name)| JointCoordinate {
            name,
            kind: q.kind,
            reference: q.reference,
            minimal: q.minimal,
        })
        .collect()
}

/// A universal joint: two turns about two distinct axes.
fn universal<'j>(
    c: &mut Checker<'_>,
    j: &'j RawUniversal,
    planar: Option<bool>,
) -> Option<(RawFrame, Vec<JointCoordinate<'j>>)> {
    let axes = match &j.axes {
        None => vec![fixed("x", &j.name), fixed("y", &j.name)],
        Some(list) => {
            let axes = list.get_ref();
            if axes.len() != 2 {
                c.error(
                    list.span(),
                    format!("a universal joint turns about 2 axes, found {}", axes.len()),
                    Some("e.g. `axes = [\"x\", \"y\"]`".into()),
                );
                return None;
            }
            if axes[0].get_ref() == axes[1].get_ref() {
                c.error(
                    axes[1].span(),
                    format!(
                        "the two axes of universal joint `{}` must differ",
                        j.name.get_ref()
                    ),
                    Some("two turns about one axis are one revolute joint".into()),
                );
                return None;
            }
            axes.clone()
        }
    };
    let shape = Shape {
        kind: "universal",
        list: "[θ₁, θ₂]",
        spatial_only: true,
        motions: axes.into_iter().map(Motion::Turn).collect(),
    };
    let free = RawFree {
        _type: IgnoredAny,
        name: j.name.clone(),
        parent: j.parent.clone(),
        at: j.at.clone(),
        coordinates: j.coordinates.clone(),
        reference: j.reference.clone(),
        minimal: j.minimal.clone(),
    };
    let (frame, coordinates) = compound(c, &free, shape, planar)?;
    Some((frame, rebind(coordinates, &j.coordinates)))
}

/// A compound joint: one frame with a slide or a turn per coordinate, in order.
fn compound<'j>(
    c: &mut Checker<'_>,
    j: &'j RawFree,
    shape: Shape,
    planar: Option<bool>,
) -> Option<(RawFrame, Vec<JointCoordinate<'j>>)> {
    let kind = shape.kind;
    if shape.spatial_only && planar == Some(true) {
        c.error(
            j.name.span(),
            format!(
                "joint `{}` is {kind}, which does not exist in a planar model",
                j.name.get_ref()
            ),
            Some("use `dimension = \"spatial\"`".into()),
        );
        return None;
    }
    let names = j.coordinates.get_ref();
    let count = shape.motions.len();
    if names.len() != count {
        c.error(
            j.coordinates.span(),
            format!(
                "a {kind} joint has {count} coordinates {}, found {}",
                shape.list,
                names.len()
            ),
            None,
        );
        return None;
    }
    let references = references(c, j, kind, count)?;
    let mut slides = Vec::new();
    let mut rotations = Vec::new();
    let mut coordinates = Vec::with_capacity(count);
    for ((motion, name), reference) in shape.motions.into_iter().zip(names).zip(references) {
        let kind = match motion {
            Motion::Slide(axis) => {
                slides.push((axis, name.clone()));
                "translational"
            }
            Motion::Turn(axis) => {
                rotations.push(Spanned::new(
                    name.span(),
                    RawRotation {
                        axis,
                        angle: Spanned::new(name.span(), RawValue::Text(name.get_ref().clone())),
                    },
                ));
                "rotational"
            }
        };
        coordinates.push(JointCoordinate {
            name,
            kind,
            reference,
            minimal: j.minimal.clone(),
        });
    }
    Some((
        frame(&j.name, &j.parent, &j.at, rotations, slides),
        coordinates,
    ))
}

/// The per-coordinate references of a joint with a coordinate list.
fn references(
    c: &mut Checker<'_>,
    j: &RawFree,
    kind: &str,
    count: usize,
) -> Option<Vec<Option<Value>>> {
    match &j.reference {
        None => Some(vec![None; count]),
        Some(value) => match value.get_ref() {
            RawValue::List(items) if items.len() == count => {
                Some(items.iter().cloned().map(Some).collect())
            }
            _ => {
                c.error(
                    value.span(),
                    format!("`reference` of a {kind} joint must be an array of {count} values"),
                    None,
                );
                None
            }
        },
    }
}

fn slides_len(spatial: bool) -> usize {
    if spatial { 3 } else { 2 }
}

/// Declare a joint's coordinate, or check it against its `[[coordinates]]` entry.
fn declare(
    c: &mut Checker<'_>,
    raw: &RawSpec,
    new: &mut Vec<RawCoordinate>,
    q: JointCoordinate<'_>,
) {
    if let Some(existing) = raw
        .coordinates
        .iter()
        .find(|e| e.name.get_ref() == q.name.get_ref())
    {
        if existing.kind.get_ref() != q.kind {
            c.error(
                q.name.span(),
                format!(
                    "coordinate `{}` is {}, but this joint needs a {} one",
                    q.name.get_ref(),
                    existing.kind.get_ref(),
                    q.kind
                ),
                None,
            );
        }
        if let Some(span) = q
            .reference
            .as_ref()
            .map(Spanned::span)
            .or(q.minimal.as_ref().map(Spanned::span))
        {
            c.error(
                span,
                format!(
                    "coordinate `{}` is declared in [[coordinates]]",
                    q.name.get_ref()
                ),
                Some("give its `reference` and `minimal` there".into()),
            );
        }
        return;
    }
    // A second joint using the same new coordinate is reported as a duplicate symbol later.
    new.push(RawCoordinate {
        name: q.name.clone(),
        kind: Spanned::new(q.name.span(), q.kind.to_owned()),
        reference: q.reference,
        minimal: q.minimal,
        prescribed: None,
        prescribed_velocity: None,
        prescribed_acceleration: None,
    });
}
