//! Reading the TOML document into [`RawSpec`]: TOML syntax errors (all of them, with
//! recovery), unknown sections, and the TOML-level shape of every element (missing and unknown
//! fields, wrong value types, unknown `type`s). Each element is deserialized on its own, so one
//! broken element does not hide the problems of the others.

use serde::Deserialize;
use serde::de::IntoDeserializer;
use toml::Spanned;
use toml::de::{DeTable, DeValue};

use crate::check::Checker;
use crate::joints::RawJoint;
use crate::raw::*;

/// The top-level sections a spec may have.
const SECTIONS: &[&str] = &[
    "model",
    "parameters",
    "coordinates",
    "inputs",
    "frames",
    "bodies",
    "points",
    "couplings",
    "loads",
    "closures",
    "outputs",
    "joints",
    "scenarios",
];

/// Parse `source` as TOML and read every section. Returns `None` if the TOML itself is
/// malformed (the syntax errors are in `checker`).
pub(crate) fn read(checker: &mut Checker<'_>) -> Option<RawSpec> {
    let source = checker.source;
    let (document, errors) = DeTable::parse_recoverable(source);
    if !errors.is_empty() {
        for error in errors {
            let span = error.span().unwrap_or(0..0);
            checker.error(
                span,
                format!("TOML syntax: {}", error.message().trim_end()),
                None,
            );
        }
        return None;
    }
    let mut spec = RawSpec::default();
    let mut entries: Vec<_> = document.get_ref().iter().collect();
    // Keys come sorted by name; process them in file order instead.
    entries.sort_by_key(|(key, _)| key.span().start);
    let mut has_model = false;
    for (key, value) in entries {
        let section = key.get_ref().as_ref();
        match section {
            "model" => {
                has_model = true;
                if let Some(model) = element::<RawModel>(checker, value, "model") {
                    spec.model = Some(model);
                }
            }
            "parameters" => read_parameters(checker, value, &mut spec),
            "inputs" => read_inputs(checker, value, &mut spec),
            // Read and checked by `scenario` (after the model is built).
            "scenarios" => {}
            _ => match SECTIONS.iter().find(|s| **s == section) {
                Some(_) => read_array(checker, section, value, &mut spec),
                None => {
                    let hint = crate::names::closest(section, SECTIONS.iter().copied())
                        .map(|s| format!("did you mean `{s}`?"))
                        .unwrap_or_else(|| format!("the sections are {}", list(SECTIONS)));
                    checker.error(
                        key.span(),
                        format!("unknown section `{section}`"),
                        Some(hint),
                    );
                }
            },
        }
    }
    if !has_model {
        checker.error(
            0..0,
            "missing section `[model]`",
            Some("start the spec with `[model]` giving `name`, `dimension` and `gravity`".into()),
        );
    }
    Some(spec)
}

/// `a`, `b`, `c` as a readable list.
pub(crate) fn list(items: &[&str]) -> String {
    items
        .iter()
        .map(|s| format!("`{s}`"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Deserialize one value into `T`, reporting a failure at its location.
fn element<'de, T: Deserialize<'de>>(
    checker: &mut Checker<'_>,
    value: &Spanned<DeValue<'de>>,
    what: &str,
) -> Option<T> {
    match T::deserialize(value.clone().into_deserializer()) {
        Ok(t) => Some(t),
        Err(error) => {
            let span = error.span().unwrap_or_else(|| value.span());
            let message = error.message().trim_end().trim_end_matches('.').to_owned();
            checker.error(span, format!("in {what}: {message}"), None);
            None
        }
    }
}

fn read_parameters(checker: &mut Checker<'_>, value: &Spanned<DeValue<'_>>, spec: &mut RawSpec) {
    let Some(table) = value.get_ref().as_table() else {
        checker.error(
            value.span(),
            "`parameters` must be a table",
            Some("write `[parameters]` followed by `name = value` lines".into()),
        );
        return;
    };
    let mut entries: Vec<_> = table.iter().collect();
    entries.sort_by_key(|(key, _)| key.span().start);
    for (key, value) in entries {
        let name = Spanned::new(key.span(), key.get_ref().to_string());
        if misplaced_section(checker, key.get_ref(), key.span(), value, spec) {
            continue;
        }
        let what = format!("parameter `{}`", name.get_ref());
        if value.get_ref().is_table() {
            // `name = { value = …, min = …, … }`: the value with a range annotation.
            if let Some(annotated) = element::<RawAnnotatedParameter>(checker, value, &what) {
                spec.parameters.push(RawParameter {
                    name,
                    value: annotated.value,
                    range: RawRange {
                        min: annotated.min,
                        min_exclusive: annotated.min_exclusive,
                        max: annotated.max,
                        max_exclusive: annotated.max_exclusive,
                        unit: annotated.unit,
                    },
                });
            } else {
                spec.broken.push(("symbol", key.get_ref().to_string()));
            }
        } else if let Some(raw) = element::<RawValue>(checker, value, &what) {
            spec.parameters.push(RawParameter {
                name,
                value: Spanned::new(value.span(), raw),
                range: RawRange::default(),
            });
        } else {
            spec.broken.push(("symbol", key.get_ref().to_string()));
        }
    }
}

/// A key under `[parameters]` named like a top-level section (`inputs = ["F"]` written
/// after the `[parameters]` header, where TOML puts it into that table): an error that says
/// so, and the value is read as the section that was probably meant (so its names do not
/// cascade into "unknown symbol" errors). Returns whether the key was such a section.
fn misplaced_section(
    checker: &mut Checker<'_>,
    key: &str,
    span: std::ops::Range<usize>,
    value: &Spanned<DeValue<'_>>,
    spec: &mut RawSpec,
) -> bool {
    if !SECTIONS.contains(&key) || value.get_ref().as_array().is_none() {
        return false;
    }
    checker.error(
        span,
        format!("`{key}` is written inside `[parameters]`, so it is read as a parameter"),
        Some(format!(
            "in TOML every key after a `[section]` header belongs to that section: move \
             `{key} = [...]` above the first header, or write it as `[[{key}]]` tables"
        )),
    );
    match key {
        "inputs" => read_inputs(checker, value, spec),
        _ => {
            if let Some(array) = value.get_ref().as_array() {
                for item in array.iter() {
                    mark_broken(spec, "symbol", item);
                    mark_broken(spec, "frame", item);
                    mark_broken(spec, "point", item);
                }
            }
        }
    }
    true
}

fn read_inputs(checker: &mut Checker<'_>, value: &Spanned<DeValue<'_>>, spec: &mut RawSpec) {
    let Some(array) = value.get_ref().as_array() else {
        checker.error(
            value.span(),
            "`inputs` must be an array",
            Some("write `inputs = [\"F\", \"T\"]` or `[[inputs]]` tables with a `name`".into()),
        );
        return;
    };
    for item in array.iter() {
        if let Some(name) = item.get_ref().as_str() {
            spec.inputs.push(Spanned::new(item.span(), name.to_owned()));
        } else if item.get_ref().is_table() {
            if let Some(input) = element::<RawInput>(checker, item, "input") {
                spec.inputs.push(input.name);
            } else {
                mark_broken(spec, "symbol", item);
            }
        } else {
            checker.error(
                item.span(),
                format!(
                    "an input must be a name string or a table, found a {}",
                    item.get_ref().type_str()
                ),
                None,
            );
        }
    }
}

/// Remember the name of an element that could not be read.
fn mark_broken(spec: &mut RawSpec, namespace: &'static str, item: &Spanned<DeValue<'_>>) {
    if let Some(name) = item
        .get_ref()
        .as_table()
        .and_then(|t| t.get("name"))
        .and_then(|n| n.get_ref().as_str())
    {
        spec.broken.push((namespace, name.to_owned()));
    }
}

fn read_array(
    checker: &mut Checker<'_>,
    section: &str,
    value: &Spanned<DeValue<'_>>,
    spec: &mut RawSpec,
) {
    let Some(array) = value.get_ref().as_array() else {
        checker.error(
            value.span(),
            format!("`{section}` must be an array of tables"),
            Some(format!("write each element as a `[[{section}]]` table")),
        );
        return;
    };
    for item in array.iter() {
        if !item.get_ref().is_table() {
            checker.error(
                item.span(),
                format!(
                    "each element of `{section}` must be a table, found a {}",
                    item.get_ref().type_str()
                ),
                Some(format!("write each element as a `[[{section}]]` table")),
            );
            continue;
        }
        let ok = match section {
            "coordinates" => {
                if spec.coordinates_span.is_none() {
                    spec.coordinates_span = Some(item.span());
                }
                element(checker, item, "coordinate")
                    .map(|c| spec.coordinates.push(c))
                    .is_some()
            }
            "frames" => element(checker, item, "frame")
                .map(|f| spec.frames.push(f))
                .is_some(),
            "bodies" => element(checker, item, "body")
                .map(|b| spec.bodies.push(b))
                .is_some(),
            "points" => element(checker, item, "point")
                .map(|p| spec.points.push(p))
                .is_some(),
            "outputs" => element(checker, item, "output")
                .map(|o| spec.outputs.push(o))
                .is_some(),
            "couplings" => match typed(
                checker,
                item,
                "coupling",
                &["point_to_point", "bushing", "rotational", "coordinate"],
            ) {
                Some("point_to_point") => element(checker, item, "coupling")
                    .map(|c| spec.couplings.push(RawCoupling::PointToPoint(c)))
                    .is_some(),
                Some("bushing") => element(checker, item, "coupling")
                    .map(|c| spec.couplings.push(RawCoupling::Bushing(c)))
                    .is_some(),
                Some("rotational") => element(checker, item, "coupling")
                    .map(|c| spec.couplings.push(RawCoupling::Rotational(c)))
                    .is_some(),
                Some(_) => element(checker, item, "coupling")
                    .map(|c| spec.couplings.push(RawCoupling::OnCoordinate(c)))
                    .is_some(),
                None => false,
            },
            "loads" => match typed(checker, item, "load", &["force", "torque"]) {
                Some("force") => element(checker, item, "load")
                    .map(|l| spec.loads.push(RawLoad::Force(l)))
                    .is_some(),
                Some(_) => element(checker, item, "load")
                    .map(|l| spec.loads.push(RawLoad::Torque(l)))
                    .is_some(),
                None => false,
            },
            "joints" => match typed(checker, item, "joint", crate::joints::JOINT_TYPES) {
                Some("revolute") => element(checker, item, "joint")
                    .map(|j| spec.joints.push(RawJoint::Revolute(j)))
                    .is_some(),
                Some("prismatic") => element(checker, item, "joint")
                    .map(|j| spec.joints.push(RawJoint::Prismatic(j)))
                    .is_some(),
                Some(t @ ("planar_free" | "spatial_free")) => element(checker, item, "joint")
                    .map(|j| spec.joints.push(RawJoint::Free(j, t == "spatial_free")))
                    .is_some(),
                Some("translation") => element(checker, item, "joint")
                    .map(|j| spec.joints.push(RawJoint::Translation(j)))
                    .is_some(),
                Some("spherical") => element(checker, item, "joint")
                    .map(|j| spec.joints.push(RawJoint::Spherical(j)))
                    .is_some(),
                Some("universal") => element(checker, item, "joint")
                    .map(|j| spec.joints.push(RawJoint::Universal(j)))
                    .is_some(),
                Some("cylindrical") => element(checker, item, "joint")
                    .map(|j| spec.joints.push(RawJoint::Cylindrical(j)))
                    .is_some(),
                Some(_) => element(checker, item, "joint")
                    .map(|j| spec.joints.push(RawJoint::Clamp(j)))
                    .is_some(),
                None => false,
            },
            _ => match typed(checker, item, "closure", &["point", "rotation", "distance"]) {
                Some("point") => element(checker, item, "closure")
                    .map(|c| spec.closures.push(RawClosure::Point(c)))
                    .is_some(),
                Some("distance") => element(checker, item, "closure")
                    .map(|c| spec.closures.push(RawClosure::Distance(c)))
                    .is_some(),
                Some(_) => element(checker, item, "closure")
                    .map(|c| spec.closures.push(RawClosure::Rotation(c)))
                    .is_some(),
                None => false,
            },
        };
        if !ok {
            let namespace = match section {
                "coordinates" => "symbol",
                "frames" => "frame",
                "points" => "point",
                "joints" => "frame",
                _ => "element",
            };
            mark_broken(spec, namespace, item);
        }
    }
}

/// The `type` of a typed element, if it is one of `types`; reports a missing or unknown type.
fn typed(
    checker: &mut Checker<'_>,
    item: &Spanned<DeValue<'_>>,
    what: &str,
    types: &'static [&'static str],
) -> Option<&'static str> {
    let table = item.get_ref().as_table()?;
    let Some(kind) = table.get("type") else {
        checker.error(
            item.span(),
            format!("in {what}: missing field `type`"),
            Some(format!("the {what} types are {}", list(types))),
        );
        return None;
    };
    let Some(text) = kind.get_ref().as_str() else {
        checker.error(
            kind.span(),
            format!("in {what}: `type` must be a string"),
            Some(format!("the {what} types are {}", list(types))),
        );
        return None;
    };
    match types.iter().find(|t| **t == text) {
        Some(t) => Some(t),
        None => {
            let hint = crate::names::closest(text, types.iter().copied())
                .map(|s| format!("did you mean `{s}`?"))
                .unwrap_or_else(|| format!("the {what} types are {}", list(types)));
            checker.error(
                kind.span(),
                format!("unknown {what} type `{text}`"),
                Some(hint),
            );
            None
        }
    }
}
