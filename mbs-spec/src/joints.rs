//! Joint shorthands (`[[joints]]`): the paper's Table 1 elements — revolute, prismatic, planar
//! free, spatial free and rigid clamping — written as such and expanded into a frame plus the
//! coordinates it moves by. A joint's coordinates are declared by the joint unless they are
//! already listed in `[[coordinates]]` (which then fixes their order in `y^b`).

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
    Clamp(RawClamp),
}

/// The joint types, for messages.
pub(crate) const JOINT_TYPES: &[&str] = &[
    "revolute",
    "prismatic",
    "planar_free",
    "spatial_free",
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
pub(crate) fn expand(c: &mut Checker<'_>, raw: &mut RawSpec) {
    let joints = std::mem::take(&mut raw.joints);
    let mut new_coordinates = Vec::new();
    let planar = raw
        .model
        .as_ref()
        .map(|m| m.dimension.get_ref() == "planar");
    for joint in &joints {
        let (frame, coordinates) = match joint {
            RawJoint::Revolute(j) => {
                let axis = j
                    .axis
                    .clone()
                    .unwrap_or_else(|| Spanned::new(j.name.span(), "y".to_owned()));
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
                let Some(expanded) = free(c, j, *spatial, planar) else {
                    raw.broken.push(("frame", j.name.get_ref().clone()));
                    continue;
                };
                expanded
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
    });
}
