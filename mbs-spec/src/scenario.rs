//! Scenarios: what to do with a model, in TOML, checked against the model with every problem
//! located at file:line:col. A scenario gives the start (reference configuration or static
//! equilibrium, with coordinates overridden by name), a signal per input, the end time, the
//! output rate, the integrator and its tolerances, the loop-closure formulation, parameter
//! overrides and an optional summary window. The signals are evaluated by `mbs-runtime`
//! (`mbs_runtime::signals`); this module only reads and checks them.
//!
//! Scenarios live either in a file of their own or in a `[[scenarios]]` section of the spec
//! itself; the format is the same (a scenario file may hold nothing but `[[scenarios]]`).
//!
//! ```toml
//! [[scenarios]]
//! name = "bump"                 # required, unique
//! t_end = 2.0                   # s, required
//! rate = 1000.0                 # output samples per second (Hz), default 100
//! integrator = "auto"           # "auto" (default: dop853 at rtol ≤ 1e-8, dopri5 at looser
//!                               # ones, for stiff models and for closed loops in minimal
//!                               # coordinates; radau5 once the stiffness test fires)
//!                               # | "dopri5" | "dop853" | "radau5" | "rk4" | "sdirk3"
//! step = 1e-4                   # s, the fixed step of "rk4", "sdirk3" (default: 1/(10 rate))
//! rtol = 1e-10                  # relative tolerance (default 1e-8)
//! atol = 1e-12                  # absolute tolerance, state units (default 1e-10)
//! formulation = "partitioned"   # "partitioned" (default) | "multipliers"
//! repartition = true            # partitioned, closed loops, adaptive integrators: switch the
//!                               # minimal coordinates when the dependent block of the closing
//!                               # Jacobian degenerates (default true); false keeps the
//!                               # partition the run starts with (the spec's `minimal` flags)
//! start = "equilibrium"         # "reference" (default) | "equilibrium" (static, under u(0))
//! window = [1.0, 2.0]           # s, a second interval for the summary (optional)
//! parameters = { d_s = 1500.0 } # parameter overrides (spec units)
//!
//! [scenarios.initial]           # coordinates (m, rad), replacing the start values: the
//! z_s = 0.01                    # minimal ones fix the start; a dependent one given too must
//!                               # lie on the loop closure (within 1e-8), or the run refuses it
//!
//! [scenarios.initial_velocity]  # velocities (m/s, rad/s), default 0 (minimal) or from the
//! z_s = 0.0                     # velocity constraint (dependent; a given one is checked)
//!
//! [scenarios.inputs]            # one signal per input name; inputs not named are 0
//! F_road = { type = "bump", start = 0.1, duration = 0.2, height = 5000.0 }
//! ```
//!
//! Signals (times in s, values in the input's unit, N or N m):
//! - a number, or `{ type = "constant", value }`;
//! - `{ type = "step", time, value, before = 0 }`: `before` until `time`, then `value`;
//! - `{ type = "ramp", start, end, from = 0, to }`: `from` until `start`, linear to `to` at
//!   `end`, then held;
//! - `{ type = "sine", amplitude, frequency (Hz), phase = 0 (rad), offset = 0 }`:
//!   `offset + amplitude · sin(2π f t + phase)`;
//! - `{ type = "bump", start, duration, height }`: `height/2 · (1 − cos(2π (t − start)/duration))`
//!   during `[start, start + duration]`, zero outside;
//! - `{ type = "delay", delay, signal, before = 0 }`: `signal(t − delay)`, `before` until then;
//! - `{ type = "sum", terms = [signal, …] }`;
//! - `{ type = "table", points = [[t, value], …] }`: piecewise linear, times strictly
//!   increasing, held constant outside;
//! - `{ type = "csv", file, column, time_column = "t", scale = 1 }`: a time series from a CSV
//!   file (header row, comma-separated; the path relative to the scenario file), interpolated
//!   linearly and held outside;
//! - and on the signal of an input, `filter = { numerator = […], denominator = […] }`: the
//!   signal through the transfer function `num(s)/den(s)` (descending powers of `s`, proper),
//!   its states zero at t = 0.

// `!(x > 0.0)` is deliberate: it also rejects NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use std::ops::Range;
use std::path::{Path, PathBuf};

use serde::Deserialize;
use serde::de::IntoDeserializer;
use toml::Spanned;
use toml::de::{DeTable, DeValue};

use crate::diagnostic::{Diagnostic, Diagnostics};
use crate::model::Model;
use crate::names::closest;

/// The integration method of a scenario.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Integrator {
    /// Dormand–Prince 5(4) until its stiffness test fires, then Radau IIA 5 (both adaptive,
    /// dense output at the sample times); the default.
    Auto,
    /// Dormand–Prince 5(4), adaptive, with dense output at the sample times.
    DormandPrince,
    /// Dormand–Prince 8(5,3) (DOP853), adaptive, seventh-order dense output at the sample
    /// times: fewer steps than Dormand–Prince 5(4) at tight tolerances.
    Dop853,
    /// Radau IIA 5, adaptive, implicit (stiff couplings), dense output at the sample times.
    Radau5,
    /// Classical Runge–Kutta 4 with a fixed step.
    Rk4,
    /// L-stable SDIRK3, adaptive (stiff couplings).
    Sdirk3,
}

/// How the closed loops are handled.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Formulation {
    /// Coordinate partitioning in the minimal coordinates.
    Partitioned,
    /// Lagrange multipliers in the open-loop coordinates, with projection.
    Multipliers,
}

/// Where a run starts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Start {
    /// The reference configuration of the spec (then `initial` overrides).
    Reference,
    /// The static equilibrium under the inputs at t = 0 (then `initial` overrides).
    Equilibrium,
}

/// A transfer function `num(s)/den(s)`, coefficients in descending powers of `s`.
#[derive(Clone, Debug, PartialEq)]
pub struct TransferFunction {
    /// Numerator coefficients.
    pub numerator: Vec<f64>,
    /// Denominator coefficients (leading one non-zero).
    pub denominator: Vec<f64>,
}

/// A time signal (time in s, value in the unit of the input it drives).
#[derive(Clone, Debug, PartialEq)]
pub enum Signal {
    /// A constant value.
    Constant(f64),
    /// `before` until `time`, `value` from then on.
    Step {
        /// Switching time (s).
        time: f64,
        /// Value before the step.
        before: f64,
        /// Value from the step on.
        value: f64,
    },
    /// `from` until `start`, linear to `to` at `end`, then held.
    Ramp {
        /// Start of the ramp (s).
        start: f64,
        /// End of the ramp (s), after `start`.
        end: f64,
        /// Value before the ramp.
        from: f64,
        /// Value after the ramp.
        to: f64,
    },
    /// `offset + amplitude · sin(2π frequency t + phase)`.
    Sine {
        /// Amplitude.
        amplitude: f64,
        /// Frequency (Hz).
        frequency_hz: f64,
        /// Phase (rad).
        phase: f64,
        /// Offset.
        offset: f64,
    },
    /// `height/2 · (1 − cos(2π (t − start)/duration))` on `[start, start + duration]`, else 0.
    Bump {
        /// Start (s).
        start: f64,
        /// Duration (s), positive.
        duration: f64,
        /// Peak value.
        height: f64,
    },
    /// `signal(t − delay)` from `t = delay` on, `before` until then.
    Delay {
        /// The delay (s), non-negative.
        delay: f64,
        /// Value before the delayed signal starts.
        before: f64,
        /// The delayed signal.
        signal: Box<Signal>,
    },
    /// The sum of the terms.
    Sum(Vec<Signal>),
    /// Piecewise-linear interpolation of `(t, value)` points (times strictly increasing),
    /// held constant outside; also what a CSV time series becomes.
    Table(Vec<(f64, f64)>),
}

/// The signal driving one input.
#[derive(Clone, Debug, PartialEq)]
pub struct InputSignal {
    /// The input's name (a model input).
    pub input: String,
    /// The signal.
    pub signal: Signal,
    /// An optional transfer function the signal passes through.
    pub filter: Option<TransferFunction>,
}

/// A checked scenario.
#[derive(Clone, Debug, PartialEq)]
pub struct Scenario {
    /// Its name, unique among the scenarios of a file.
    pub name: String,
    /// End time (s); runs start at 0.
    pub t_end: f64,
    /// Output sample rate (Hz).
    pub rate_hz: f64,
    /// Integration method.
    pub integrator: Integrator,
    /// Fixed step of RK4 (s), if given.
    pub step: Option<f64>,
    /// Relative tolerance per state component.
    pub relative_tolerance: f64,
    /// Absolute tolerance per state component (state units).
    pub absolute_tolerance: f64,
    /// Loop-closure formulation.
    pub formulation: Formulation,
    /// Whether a partitioned run with closed loops and an adaptive integrator may switch its
    /// minimal coordinates during the run when the dependent block of the closing Jacobian
    /// degenerates (`mbs_runtime::repartition`); `false` keeps the partition the run starts
    /// with. Default `true`. The fixed-step integrators (`rk4`, `sdirk3`) and the multiplier
    /// formulation never re-partition.
    pub repartition: bool,
    /// The starting configuration.
    pub start: Start,
    /// Coordinates set by name (m, rad), in file order: minimal ones, and dependent ones that
    /// the run checks against the loop closure.
    pub initial_coordinates: Vec<(String, f64)>,
    /// Velocities set by name (m/s, rad/s), in file order (dependent ones checked likewise).
    pub initial_velocities: Vec<(String, f64)>,
    /// The input signals, in file order (inputs not listed are zero).
    pub inputs: Vec<InputSignal>,
    /// A time window `[from, to]` (s) for the summary, within `[0, t_end]`.
    pub window: Option<[f64; 2]>,
    /// Parameter overrides `(name, value)` in file order.
    pub parameters: Vec<(String, f64)>,
}

impl Scenario {
    /// A scenario with the defaults: from the reference configuration, all inputs zero,
    /// `t_end` seconds at 100 Hz, the automatic integrator choice at `rtol = 1e-8`,
    /// `atol = 1e-10`, partitioned.
    pub fn new(name: &str, t_end: f64) -> Scenario {
        Scenario {
            name: name.to_owned(),
            t_end,
            rate_hz: 100.0,
            integrator: Integrator::Auto,
            step: None,
            relative_tolerance: 1e-8,
            absolute_tolerance: 1e-10,
            formulation: Formulation::Partitioned,
            repartition: true,
            start: Start::Reference,
            initial_coordinates: Vec::new(),
            initial_velocities: Vec::new(),
            inputs: Vec::new(),
            window: None,
            parameters: Vec::new(),
        }
    }
}

/// Most output samples a scenario may ask for.
pub const MAX_SAMPLES: f64 = 1e7;

/// Read the scenarios of a file of its own (nothing but `[[scenarios]]` at the top level).
pub fn load_scenarios(path: &Path, model: &Model) -> Result<Vec<Scenario>, Diagnostics> {
    load(path, model, true)
}

/// Read the `[[scenarios]]` section of a spec file (other sections are the spec's and are
/// ignored here); no section gives no scenarios.
pub fn load_spec_scenarios(path: &Path, model: &Model) -> Result<Vec<Scenario>, Diagnostics> {
    load(path, model, false)
}

fn load(path: &Path, model: &Model, standalone: bool) -> Result<Vec<Scenario>, Diagnostics> {
    let file_name = path.display().to_string();
    let source = std::fs::read_to_string(path).map_err(|e| {
        Diagnostics::without_source(&file_name, format!("cannot read `{file_name}`: {e}"))
    })?;
    let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
    parse_scenarios(&source, &file_name, &base, model, standalone)
}

/// Parse and check scenarios given as text. `file_name` is used in the diagnostics, `base`
/// resolves the relative paths of CSV signals, `standalone` rejects top-level keys other than
/// `scenarios` (a scenario file) instead of ignoring them (a spec file).
pub fn parse_scenarios(
    source: &str,
    file_name: &str,
    base: &Path,
    model: &Model,
    standalone: bool,
) -> Result<Vec<Scenario>, Diagnostics> {
    let mut reader = Reader {
        source,
        file: file_name,
        base,
        model,
        diagnostics: Vec::new(),
    };
    let scenarios = reader.document(standalone);
    if reader.diagnostics.is_empty() {
        Ok(scenarios)
    } else {
        Err(Diagnostics::new(file_name, source, reader.diagnostics))
    }
}

type Value<'i> = Spanned<DeValue<'i>>;

struct Reader<'a> {
    source: &'a str,
    file: &'a str,
    base: &'a Path,
    model: &'a Model,
    diagnostics: Vec<Diagnostic>,
}

const SCENARIO_FIELDS: &[&str] = &[
    "name",
    "description",
    "t_end",
    "rate",
    "integrator",
    "step",
    "rtol",
    "atol",
    "formulation",
    "repartition",
    "start",
    "window",
    "parameters",
    "initial",
    "initial_velocity",
    "inputs",
];

const SIGNAL_TYPES: &[&str] = &[
    "constant", "step", "ramp", "sine", "bump", "delay", "sum", "table", "csv",
];

fn list(items: &[&str]) -> String {
    items
        .iter()
        .map(|s| format!("`{s}`"))
        .collect::<Vec<_>>()
        .join(", ")
}

impl Reader<'_> {
    fn error(&mut self, span: Range<usize>, message: impl Into<String>, hint: Option<String>) {
        self.diagnostics
            .push(Diagnostic::new(self.source, self.file, span, message, hint));
    }

    fn document(&mut self, standalone: bool) -> Vec<Scenario> {
        let (document, errors) = DeTable::parse_recoverable(self.source);
        if !errors.is_empty() {
            for error in errors {
                let span = error.span().unwrap_or(0..0);
                self.error(
                    span,
                    format!("TOML syntax: {}", error.message().trim_end()),
                    None,
                );
            }
            return Vec::new();
        }
        let mut scenarios = Vec::new();
        let mut entries: Vec<_> = document.get_ref().iter().collect();
        entries.sort_by_key(|(key, _)| key.span().start);
        let mut found = false;
        for (key, value) in entries {
            if key.get_ref().as_ref() != "scenarios" {
                if standalone {
                    self.error(
                        key.span(),
                        format!("unknown section `{}` in a scenario file", key.get_ref()),
                        Some("a scenario file holds only `[[scenarios]]` tables".into()),
                    );
                }
                continue;
            }
            found = true;
            let Some(array) = value.get_ref().as_array() else {
                self.error(
                    value.span(),
                    "`scenarios` must be an array of tables",
                    Some("write each scenario as a `[[scenarios]]` table".into()),
                );
                continue;
            };
            for item in array.iter() {
                if let Some(scenario) = self.scenario(item) {
                    if scenarios.iter().any(|s: &Scenario| s.name == scenario.name) {
                        let span = item
                            .get_ref()
                            .as_table()
                            .and_then(|t| t.get("name"))
                            .map_or(item.span(), |n| n.span());
                        self.error(
                            span,
                            format!("duplicate scenario name `{}`", scenario.name),
                            None,
                        );
                    }
                    scenarios.push(scenario);
                }
            }
        }
        if standalone && !found && self.diagnostics.is_empty() {
            self.error(
                0..0,
                "no scenarios in this file",
                Some("add a `[[scenarios]]` table with `name` and `t_end`".into()),
            );
        }
        scenarios
    }

    /// The table of `value`, or an error saying it must be one.
    fn table<'v, 'i>(&mut self, value: &'v Value<'i>, what: &str) -> Option<&'v DeTable<'i>> {
        let table = value.get_ref().as_table();
        if table.is_none() {
            self.error(
                value.span(),
                format!(
                    "{what} must be a table, found a {}",
                    value.get_ref().type_str()
                ),
                None,
            );
        }
        table
    }

    /// Report every key of `table` not in `fields`.
    fn unknown_fields(&mut self, table: &DeTable<'_>, fields: &[&str], what: &str) {
        for (key, _) in table.iter() {
            let name = key.get_ref().as_ref();
            if !fields.contains(&name) {
                let hint = closest(name, fields.iter().copied())
                    .map(|s| format!("did you mean `{s}`?"))
                    .unwrap_or_else(|| format!("the fields are {}", list(fields)));
                self.error(
                    key.span(),
                    format!("unknown field `{name}` in {what}"),
                    Some(hint),
                );
            }
        }
    }

    /// A finite number.
    fn number(&mut self, value: &Value<'_>, what: &str) -> Option<f64> {
        match f64::deserialize(value.clone().into_deserializer()) {
            Ok(v) if v.is_finite() => Some(v),
            Ok(_) => {
                self.error(value.span(), format!("{what} must be finite"), None);
                None
            }
            Err(_) => {
                self.error(
                    value.span(),
                    format!(
                        "{what} must be a number, found a {}",
                        value.get_ref().type_str()
                    ),
                    None,
                );
                None
            }
        }
    }

    /// An optional number field; `Some(None)` if absent, `None` after an error.
    fn field(&mut self, table: &DeTable<'_>, key: &str, what: &str) -> Option<Option<f64>> {
        match table.get(key) {
            None => Some(None),
            Some(v) => self.number(v, &format!("`{key}` of {what}")).map(Some),
        }
    }

    /// A required number field.
    fn required(
        &mut self,
        table: &DeTable<'_>,
        span: Range<usize>,
        key: &str,
        what: &str,
    ) -> Option<f64> {
        match table.get(key) {
            None => {
                self.error(span, format!("{what} needs `{key}`"), None);
                None
            }
            Some(v) => self.number(v, &format!("`{key}` of {what}")),
        }
    }

    fn string<'v>(&mut self, value: &'v Value<'_>, what: &str) -> Option<&'v str> {
        let s = value.get_ref().as_str();
        if s.is_none() {
            self.error(
                value.span(),
                format!(
                    "{what} must be a string, found a {}",
                    value.get_ref().type_str()
                ),
                None,
            );
        }
        s
    }

    /// One of `choices` for the string field `key`.
    fn choice<T: Copy>(
        &mut self,
        table: &DeTable<'_>,
        key: &str,
        choices: &[(&str, T)],
        default: T,
    ) -> Option<T> {
        let Some(value) = table.get(key) else {
            return Some(default);
        };
        let text = self.string(value, &format!("`{key}`"))?;
        if let Some((_, t)) = choices.iter().find(|(name, _)| *name == text) {
            return Some(*t);
        }
        let names: Vec<&str> = choices.iter().map(|(n, _)| *n).collect();
        let hint = closest(text, names.iter().copied())
            .map(|s| format!("did you mean `{s}`?"))
            .unwrap_or_else(|| format!("choose one of {}", list(&names)));
        self.error(value.span(), format!("unknown {key} `{text}`"), Some(hint));
        None
    }

    fn scenario(&mut self, item: &Value<'_>) -> Option<Scenario> {
        let table = self.table(item, "a scenario")?;
        let span = item.span();
        self.unknown_fields(table, SCENARIO_FIELDS, "a scenario");
        let before = self.diagnostics.len();
        let name = match table.get("name") {
            Some(v) => self.string(v, "the scenario `name`").map(str::to_owned),
            None => {
                self.error(span.clone(), "a scenario needs a `name`", None);
                None
            }
        };
        let what = format!("scenario `{}`", name.as_deref().unwrap_or("(unnamed)"));
        if let Some(v) = table.get("description") {
            self.string(v, "`description`");
        }
        let t_end = self.required(table, span.clone(), "t_end", &what);
        let rate = self.field(table, "rate", &what).flatten();
        let step = self.field(table, "step", &what).flatten();
        let rtol = self.field(table, "rtol", &what).flatten();
        let atol = self.field(table, "atol", &what).flatten();
        for (key, v) in [
            ("rate", rate),
            ("step", step),
            ("rtol", rtol),
            ("atol", atol),
        ] {
            if let Some(v) = v
                && !(v > 0.0)
            {
                let at = table.get(key).map_or(span.clone(), |x| x.span());
                self.error(at, format!("`{key}` must be positive, got {v}"), None);
            }
        }
        let integrator = self.choice(
            table,
            "integrator",
            &[
                ("auto", Integrator::Auto),
                ("dopri5", Integrator::DormandPrince),
                ("dop853", Integrator::Dop853),
                ("radau5", Integrator::Radau5),
                ("rk4", Integrator::Rk4),
                ("sdirk3", Integrator::Sdirk3),
            ],
            Integrator::Auto,
        );
        let formulation = self.choice(
            table,
            "formulation",
            &[
                ("partitioned", Formulation::Partitioned),
                ("multipliers", Formulation::Multipliers),
            ],
            Formulation::Partitioned,
        );
        let repartition = match table.get("repartition") {
            None => Some(true),
            Some(v) => match v.get_ref().as_bool() {
                Some(b) => Some(b),
                None => {
                    self.error(
                        v.span(),
                        format!(
                            "`repartition` must be true or false, found a {}",
                            v.get_ref().type_str()
                        ),
                        None,
                    );
                    None
                }
            },
        };
        let start = self.choice(
            table,
            "start",
            &[
                ("reference", Start::Reference),
                ("equilibrium", Start::Equilibrium),
            ],
            Start::Reference,
        );
        if let Some(t_end) = t_end {
            let at = table.get("t_end").map_or(span.clone(), |x| x.span());
            if !(t_end > 0.0) {
                self.error(at, format!("`t_end` must be positive, got {t_end} s"), None);
            } else if t_end * rate.unwrap_or(100.0) > MAX_SAMPLES {
                self.error(
                    at,
                    format!(
                        "{t_end} s at {} Hz would write {:.0} samples; at most 10^7",
                        rate.unwrap_or(100.0),
                        t_end * rate.unwrap_or(100.0)
                    ),
                    Some("lower `rate` or `t_end`".into()),
                );
            }
        }
        let window = table.get("window").and_then(|w| self.window(w, t_end));
        let all_coordinates: Vec<&str> = self
            .model
            .coordinates
            .iter()
            .map(|c| c.name.as_str())
            .collect();
        // Dependent coordinates may be given too: the run checks them against the closure.
        let initial_coordinates = self.named_values(
            table.get("initial"),
            "`initial`",
            &all_coordinates,
            &all_coordinates,
            "coordinate",
        );
        let initial_velocities = self.named_values(
            table.get("initial_velocity"),
            "`initial_velocity`",
            &all_coordinates,
            &all_coordinates,
            "coordinate",
        );
        let parameter_names: Vec<&str> = self
            .model
            .parameters
            .iter()
            .map(|p| p.name.as_str())
            .collect();
        let parameters = self.named_values(
            table.get("parameters"),
            "`parameters`",
            &parameter_names,
            &parameter_names,
            "parameter",
        );
        let inputs = table
            .get("inputs")
            .map(|v| self.inputs(v))
            .unwrap_or_default();
        if self.diagnostics.len() > before {
            return None;
        }
        let defaults = Scenario::new("", 1.0);
        Some(Scenario {
            name: name?,
            t_end: t_end?,
            rate_hz: rate.unwrap_or(defaults.rate_hz),
            integrator: integrator?,
            step,
            relative_tolerance: rtol.unwrap_or(defaults.relative_tolerance),
            absolute_tolerance: atol.unwrap_or(defaults.absolute_tolerance),
            formulation: formulation?,
            repartition: repartition?,
            start: start?,
            initial_coordinates,
            initial_velocities,
            inputs,
            window,
            parameters,
        })
    }

    fn window(&mut self, value: &Value<'_>, t_end: Option<f64>) -> Option<[f64; 2]> {
        let bad = |r: &mut Self| {
            r.error(
                value.span(),
                "`window` must be `[from, to]` in seconds with 0 ≤ from < to ≤ t_end",
                None,
            );
            None
        };
        let Some(array) = value.get_ref().as_array() else {
            return bad(self);
        };
        if array.len() != 2 {
            return bad(self);
        }
        let from = self.number(&array[0], "the window start")?;
        let to = self.number(&array[1], "the window end")?;
        if !(0.0 <= from && from < to && t_end.is_none_or(|t| to <= t)) {
            return bad(self);
        }
        Some([from, to])
    }

    /// `{ name = number, … }` with every name one of `allowed`; `known` names outside
    /// `allowed` get a more specific message.
    fn named_values(
        &mut self,
        value: Option<&Value<'_>>,
        what: &str,
        allowed: &[&str],
        known: &[&str],
        kind: &str,
    ) -> Vec<(String, f64)> {
        let Some(value) = value else {
            return Vec::new();
        };
        let Some(table) = self.table(value, what) else {
            return Vec::new();
        };
        let mut entries: Vec<_> = table.iter().collect();
        entries.sort_by_key(|(key, _)| key.span().start);
        let mut out = Vec::new();
        for (key, v) in entries {
            let name = key.get_ref().as_ref();
            if !allowed.contains(&name) {
                let hint = if known.contains(&name) {
                    Some(format!(
                        "`{name}` follows from the closing conditions; the {kind}s are {}",
                        list(allowed)
                    ))
                } else {
                    closest(name, allowed.iter().copied())
                        .map(|s| format!("did you mean `{s}`?"))
                        .or_else(|| Some(format!("the {kind}s are {}", list(allowed))))
                };
                let message = if known.contains(&name) {
                    format!("`{name}` is not a {kind}")
                } else {
                    format!("unknown {kind} `{name}` in {what}")
                };
                self.error(key.span(), message, hint);
                continue;
            }
            if let Some(x) = self.number(v, &format!("`{name}` in {what}")) {
                out.push((name.to_owned(), x));
            }
        }
        out
    }

    fn inputs(&mut self, value: &Value<'_>) -> Vec<InputSignal> {
        let Some(table) = self.table(value, "`inputs`") else {
            return Vec::new();
        };
        let names: Vec<&str> = self.model.inputs.iter().map(|u| u.name.as_str()).collect();
        let mut entries: Vec<_> = table.iter().collect();
        entries.sort_by_key(|(key, _)| key.span().start);
        let mut out = Vec::new();
        for (key, v) in entries {
            let name = key.get_ref().as_ref();
            if !names.contains(&name) {
                let hint = closest(name, names.iter().copied())
                    .map(|s| format!("did you mean `{s}`?"))
                    .unwrap_or_else(|| {
                        if names.is_empty() {
                            "the model has no inputs".to_owned()
                        } else {
                            format!("the inputs are {}", list(&names))
                        }
                    });
                self.error(key.span(), format!("unknown input `{name}`"), Some(hint));
                continue;
            }
            let filter = v
                .get_ref()
                .as_table()
                .and_then(|t| t.get("filter"))
                .map(|f| self.filter(f));
            let signal = self.signal(v, true);
            if let (Some(signal), Some(filter)) = (signal, filter.unwrap_or(Some(None))) {
                out.push(InputSignal {
                    input: name.to_owned(),
                    signal,
                    filter,
                });
            }
        }
        out
    }

    /// `Some(Some(tf))`, or `None` after an error.
    fn filter(&mut self, value: &Value<'_>) -> Option<Option<TransferFunction>> {
        let table = self.table(value, "`filter`")?;
        self.unknown_fields(table, &["numerator", "denominator"], "a filter");
        let numerator = self.coefficients(table, value.span(), "numerator")?;
        let denominator = self.coefficients(table, value.span(), "denominator")?;
        let degree = |c: &[f64]| c.iter().position(|&v| v != 0.0).map(|i| c.len() - 1 - i);
        let at = table.get("denominator").map_or(value.span(), |d| d.span());
        match (degree(&numerator), degree(&denominator)) {
            (_, None) => {
                self.error(at, "the filter's denominator is zero", None);
                None
            }
            (Some(n), Some(d)) if n > d => {
                self.error(
                    value.span(),
                    format!(
                        "the filter is improper: numerator degree {n} exceeds denominator degree {d}"
                    ),
                    Some("a realisable filter needs deg num ≤ deg den".into()),
                );
                None
            }
            _ => Some(Some(TransferFunction {
                numerator,
                denominator,
            })),
        }
    }

    fn coefficients(
        &mut self,
        table: &DeTable<'_>,
        span: Range<usize>,
        key: &str,
    ) -> Option<Vec<f64>> {
        let Some(value) = table.get(key) else {
            self.error(span, format!("a filter needs `{key}`"), None);
            return None;
        };
        let Some(array) = value.get_ref().as_array() else {
            self.error(
                value.span(),
                format!("`{key}` must be an array of coefficients in descending powers of s"),
                None,
            );
            return None;
        };
        if array.is_empty() {
            self.error(value.span(), format!("`{key}` is empty"), None);
            return None;
        }
        let mut out = Vec::new();
        for c in array.iter() {
            out.push(self.number(c, &format!("a coefficient of `{key}`"))?);
        }
        Some(out)
    }

    fn signal(&mut self, value: &Value<'_>, top: bool) -> Option<Signal> {
        if !value.get_ref().is_table() {
            return self.number(value, "a signal").map(Signal::Constant);
        }
        let table = value.get_ref().as_table()?;
        let span = value.span();
        let Some(kind) = table.get("type") else {
            self.error(
                span,
                "a signal needs a `type`",
                Some(format!("the signal types are {}", list(SIGNAL_TYPES))),
            );
            return None;
        };
        let kind_text = self.string(kind, "the signal `type`")?;
        let Some(&kind_name) = SIGNAL_TYPES.iter().find(|t| **t == kind_text) else {
            let hint = closest(kind_text, SIGNAL_TYPES.iter().copied())
                .map(|s| format!("did you mean `{s}`?"))
                .unwrap_or_else(|| format!("the signal types are {}", list(SIGNAL_TYPES)));
            self.error(
                kind.span(),
                format!("unknown signal type `{kind_text}`"),
                Some(hint),
            );
            return None;
        };
        let fields: &[&str] = match kind_name {
            "constant" => &["value"],
            "step" => &["time", "value", "before"],
            "ramp" => &["start", "end", "from", "to"],
            "sine" => &["amplitude", "frequency", "phase", "offset"],
            "bump" => &["start", "duration", "height"],
            "delay" => &["delay", "signal", "before"],
            "sum" => &["terms"],
            "table" => &["points"],
            _ => &["file", "column", "time_column", "scale"],
        };
        let mut allowed = vec!["type", "filter"];
        allowed.extend_from_slice(fields);
        if !top && let Some(f) = table.get("filter") {
            self.error(
                f.span(),
                "a filter is allowed only on the signal of an input, not inside a sum or delay",
                Some("filter the input's whole signal instead".into()),
            );
        }
        let what = format!("a `{kind_name}` signal");
        self.unknown_fields(table, &allowed, &what);
        let req = |r: &mut Self, key: &str| r.required(table, span.clone(), key, &what);
        let opt = |r: &mut Self, key: &str, default: f64| {
            r.field(table, key, &what).map(|v| v.unwrap_or(default))
        };
        match kind_name {
            "constant" => req(self, "value").map(Signal::Constant),
            "step" => {
                let (time, value, before) = (
                    req(self, "time"),
                    req(self, "value"),
                    opt(self, "before", 0.0),
                );
                Some(Signal::Step {
                    time: time?,
                    before: before?,
                    value: value?,
                })
            }
            "ramp" => {
                let (start, end) = (req(self, "start"), req(self, "end"));
                let (from, to) = (opt(self, "from", 0.0), req(self, "to"));
                let (start, end) = (start?, end?);
                if !(end > start) {
                    self.error(
                        span,
                        format!("a ramp must end after it starts (start {start} s, end {end} s)"),
                        None,
                    );
                    return None;
                }
                Some(Signal::Ramp {
                    start,
                    end,
                    from: from?,
                    to: to?,
                })
            }
            "sine" => {
                let (amplitude, frequency) = (req(self, "amplitude"), req(self, "frequency"));
                let (phase, offset) = (opt(self, "phase", 0.0), opt(self, "offset", 0.0));
                Some(Signal::Sine {
                    amplitude: amplitude?,
                    frequency_hz: frequency?,
                    phase: phase?,
                    offset: offset?,
                })
            }
            "bump" => {
                let (start, duration, height) = (
                    req(self, "start"),
                    req(self, "duration"),
                    req(self, "height"),
                );
                let duration = duration?;
                if !(duration > 0.0) {
                    let at = table.get("duration").map_or(span, |d| d.span());
                    self.error(
                        at,
                        format!("a bump's `duration` must be positive, got {duration} s"),
                        None,
                    );
                    return None;
                }
                Some(Signal::Bump {
                    start: start?,
                    duration,
                    height: height?,
                })
            }
            "delay" => {
                let (delay, before) = (req(self, "delay"), opt(self, "before", 0.0));
                let inner = match table.get("signal") {
                    Some(s) => self.signal(s, false),
                    None => {
                        self.error(span.clone(), "a `delay` signal needs `signal`", None);
                        None
                    }
                };
                let delay = delay?;
                if delay < 0.0 {
                    let at = table.get("delay").map_or(span, |d| d.span());
                    self.error(
                        at,
                        format!("a delay must not be negative, got {delay} s"),
                        None,
                    );
                    return None;
                }
                Some(Signal::Delay {
                    delay,
                    before: before?,
                    signal: Box::new(inner?),
                })
            }
            "sum" => {
                let Some(terms) = table.get("terms") else {
                    self.error(span, "a `sum` signal needs `terms`", None);
                    return None;
                };
                let Some(array) = terms.get_ref().as_array() else {
                    self.error(terms.span(), "`terms` must be an array of signals", None);
                    return None;
                };
                let parts: Vec<Option<Signal>> =
                    array.iter().map(|t| self.signal(t, false)).collect();
                parts
                    .into_iter()
                    .collect::<Option<Vec<_>>>()
                    .map(Signal::Sum)
            }
            "table" => {
                let Some(points) = table.get("points") else {
                    self.error(span, "a `table` signal needs `points`", None);
                    return None;
                };
                self.points(points).map(Signal::Table)
            }
            _ => self.csv(table, span),
        }
    }

    fn points(&mut self, value: &Value<'_>) -> Option<Vec<(f64, f64)>> {
        let message = "`points` must be an array of `[t, value]` pairs";
        let Some(array) = value.get_ref().as_array() else {
            self.error(value.span(), message, None);
            return None;
        };
        let mut out: Vec<(f64, f64)> = Vec::new();
        for p in array.iter() {
            let Some(pair) = p.get_ref().as_array().filter(|a| a.len() == 2) else {
                self.error(p.span(), message, None);
                return None;
            };
            let t = self.number(&pair[0], "a table time")?;
            let v = self.number(&pair[1], "a table value")?;
            if let Some(&(last, _)) = out.last()
                && !(t > last)
            {
                self.error(
                    pair[0].span(),
                    format!("table times must increase strictly: {t} s after {last} s"),
                    None,
                );
                return None;
            }
            out.push((t, v));
        }
        if out.is_empty() {
            self.error(value.span(), "a table needs at least one point", None);
            return None;
        }
        Some(out)
    }

    fn csv(&mut self, table: &DeTable<'_>, span: Range<usize>) -> Option<Signal> {
        let file = match table.get("file") {
            Some(f) => self.string(f, "`file`").map(|s| (s.to_owned(), f.span())),
            None => {
                self.error(span.clone(), "a `csv` signal needs `file`", None);
                None
            }
        };
        let column = match table.get("column") {
            Some(c) => self.string(c, "`column`").map(|s| (s.to_owned(), c.span())),
            None => {
                self.error(span.clone(), "a `csv` signal needs `column`", None);
                None
            }
        };
        let time_column = match table.get("time_column") {
            Some(c) => self
                .string(c, "`time_column`")
                .map(|s| (s.to_owned(), c.span())),
            None => Some(("t".to_owned(), span.clone())),
        };
        let scale = self
            .field(table, "scale", "a `csv` signal")
            .map(|s| s.unwrap_or(1.0));
        let ((file, file_span), (column, column_span)) = (file?, column?);
        let ((time_column, time_span), scale) = (time_column?, scale?);
        let path: PathBuf = self.base.join(&file);
        let text = match std::fs::read_to_string(&path) {
            Ok(text) => text,
            Err(e) => {
                self.error(
                    file_span,
                    format!("cannot read `{}`: {e}", path.display()),
                    None,
                );
                return None;
            }
        };
        match read_csv_series(&text, &time_column, &column, scale) {
            Ok(points) => Some(Signal::Table(points)),
            Err(CsvError::Column(name, available)) => {
                let at = if name == column {
                    column_span
                } else {
                    time_span
                };
                self.error(
                    at,
                    format!("`{}` has no column `{name}`", path.display()),
                    Some(format!("its columns are {}", available)),
                );
                None
            }
            Err(CsvError::Row(line, message)) => {
                self.error(
                    file_span,
                    format!("{}:{line}: {message}", path.display()),
                    None,
                );
                None
            }
        }
    }
}

enum CsvError {
    /// A column is missing: its name and the header's columns.
    Column(String, String),
    /// A row is malformed: its line number (1-based) and what is wrong.
    Row(usize, String),
}

/// `(t, scale · value)` from the columns `time` and `column` of a comma-separated file with
/// a header row. Hand-written rather than the `csv` crate: plain numeric tables only, and the
/// errors need the line numbers in our own diagnostics.
fn read_csv_series(
    text: &str,
    time: &str,
    column: &str,
    scale: f64,
) -> Result<Vec<(f64, f64)>, CsvError> {
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty());
    let Some((_, header)) = lines.next() else {
        return Err(CsvError::Row(1, "the file is empty".into()));
    };
    let names: Vec<&str> = header.split(',').map(str::trim).collect();
    let index = |name: &str| {
        names.iter().position(|n| *n == name).ok_or_else(|| {
            CsvError::Column(
                name.to_owned(),
                names
                    .iter()
                    .map(|n| format!("`{n}`"))
                    .collect::<Vec<_>>()
                    .join(", "),
            )
        })
    };
    let (ti, vi) = (index(time)?, index(column)?);
    let mut out: Vec<(f64, f64)> = Vec::new();
    for (number, line) in lines {
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        let cell = |i: usize| -> Result<f64, CsvError> {
            let text = cells.get(i).ok_or_else(|| {
                CsvError::Row(number + 1, format!("expected {} cells", names.len()))
            })?;
            text.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| {
                    CsvError::Row(number + 1, format!("`{text}` is not a finite number"))
                })
        };
        let (t, v) = (cell(ti)?, cell(vi)?);
        if let Some(&(last, _)) = out.last()
            && !(t > last)
        {
            return Err(CsvError::Row(
                number + 1,
                format!("times must increase strictly: {t} s after {last} s"),
            ));
        }
        out.push((t, scale * v));
    }
    if out.is_empty() {
        return Err(CsvError::Row(1, "the file has no data rows".into()));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    const SPEC: &str = r#"
[model]
name = "spring_mass"
dimension = "planar"
gravity = [0, "-g"]

[parameters]
g = 9.81
m = 2.0
k = 800.0

[[coordinates]]
name = "z"
kind = "translational"

[[inputs]]
name = "F"

[[frames]]
name = "carriage"
translation = [0, "z"]

[[bodies]]
name = "mass"
frame = "carriage"
mass = "m"
inertia = 0

[[points]]
name = "centre"
frame = "carriage"

[[loads]]
type = "force"
name = "push"
at = "centre"
components = [0, "F"]
"#;

    fn model() -> Model {
        crate::parse_str(SPEC, "s.toml").unwrap()
    }

    fn parse(text: &str) -> Result<Vec<Scenario>, Diagnostics> {
        parse_scenarios(text, "sc.toml", Path::new("."), &model(), true)
    }

    fn errors(text: &str) -> String {
        parse(text).unwrap_err().one_line()
    }

    #[test]
    fn the_integrator_defaults_to_auto_and_names_every_method() {
        let text =
            |integrator: &str| format!("[[scenarios]]\nname = \"a\"\nt_end = 1\n{integrator}");
        assert_eq!(parse(&text("")).unwrap()[0].integrator, Integrator::Auto);
        for (name, integrator) in [
            ("auto", Integrator::Auto),
            ("dopri5", Integrator::DormandPrince),
            ("dop853", Integrator::Dop853),
            ("radau5", Integrator::Radau5),
            ("rk4", Integrator::Rk4),
            ("sdirk3", Integrator::Sdirk3),
        ] {
            let line = format!("integrator = \"{name}\"\n");
            assert_eq!(parse(&text(&line)).unwrap()[0].integrator, integrator);
        }
    }

    #[test]
    fn repartition_defaults_to_true_and_takes_a_boolean() {
        let text = |line: &str| format!("[[scenarios]]\nname = \"a\"\nt_end = 1\n{line}");
        assert!(parse(&text("")).unwrap()[0].repartition);
        assert!(parse(&text("repartition = true\n")).unwrap()[0].repartition);
        assert!(!parse(&text("repartition = false\n")).unwrap()[0].repartition);
        let error = errors(&text("repartition = \"no\"\n"));
        assert!(
            error.contains("sc.toml:4:15") && error.contains("`repartition` must be true or false"),
            "{error}"
        );
    }

    #[test]
    fn a_full_scenario_reads_every_field() {
        let s = parse(
            r#"
[[scenarios]]
name = "run"
t_end = 2.5
rate = 50
integrator = "rk4"
step = 1e-3
rtol = 1e-9
atol = 1e-11
formulation = "multipliers"
start = "equilibrium"
window = [1, 2.5]
parameters = { k = 900 }
initial = { z = 0.1 }
initial_velocity = { z = -1 }

[scenarios.inputs]
F = { type = "delay", delay = 0.5, signal = { type = "table", points = [[0, 1], [1, 3]] }, filter = { numerator = [2], denominator = [1, 2] } }
"#,
        )
        .unwrap();
        let s = &s[0];
        assert_eq!((s.name.as_str(), s.t_end, s.rate_hz), ("run", 2.5, 50.0));
        assert_eq!((s.integrator, s.step), (Integrator::Rk4, Some(1e-3)));
        assert_eq!((s.relative_tolerance, s.absolute_tolerance), (1e-9, 1e-11));
        assert_eq!(
            (s.formulation, s.start),
            (Formulation::Multipliers, Start::Equilibrium)
        );
        assert_eq!(s.window, Some([1.0, 2.5]));
        assert_eq!(s.parameters, vec![("k".to_owned(), 900.0)]);
        assert_eq!(s.initial_coordinates, vec![("z".to_owned(), 0.1)]);
        assert_eq!(s.initial_velocities, vec![("z".to_owned(), -1.0)]);
        assert_eq!(
            s.inputs[0],
            InputSignal {
                input: "F".into(),
                signal: Signal::Delay {
                    delay: 0.5,
                    before: 0.0,
                    signal: Box::new(Signal::Table(vec![(0.0, 1.0), (1.0, 3.0)])),
                },
                filter: Some(TransferFunction {
                    numerator: vec![2.0],
                    denominator: vec![1.0, 2.0],
                }),
            }
        );
    }

    #[test]
    fn defaults_apply_and_a_number_is_a_constant() {
        let s = parse("[[scenarios]]\nname = \"a\"\nt_end = 1\ninputs = { F = 3 }\n").unwrap();
        let mut expected = Scenario::new("a", 1.0);
        expected.inputs.push(InputSignal {
            input: "F".into(),
            signal: Signal::Constant(3.0),
            filter: None,
        });
        assert_eq!(s, vec![expected]);
    }

    #[test]
    fn unknown_names_are_located_with_a_hint() {
        let text = "[[scenarios]]\nname = \"a\"\nt_end = 1\n[scenarios.inputs]\nFF = 3\n";
        let d = parse(text).unwrap_err();
        assert_eq!(d.one_line(), "sc.toml:5:1: error: unknown input `FF`");
        assert_eq!(
            d.iter().next().unwrap().hint.as_deref(),
            Some("did you mean `F`?")
        );
        assert_eq!(
            errors("[[scenarios]]\nname = \"a\"\nt_end = 1\ninitial = { zz = 1 }\n"),
            "sc.toml:4:13: error: unknown coordinate `zz` in `initial`"
        );
        assert_eq!(
            errors("[[scenarios]]\nname = \"a\"\nt_end = 1\nparameters = { kk = 1 }\n"),
            "sc.toml:4:16: error: unknown parameter `kk` in `parameters`"
        );
        assert_eq!(
            errors("[[scenarios]]\nname = \"a\"\nt_end = 1\nrtoll = 1\n"),
            "sc.toml:4:1: error: unknown field `rtoll` in a scenario"
        );
    }

    #[test]
    fn malformed_signals_are_located() {
        let case = |signal: &str| {
            errors(&format!(
                "[[scenarios]]\nname = \"a\"\nt_end = 1\n[scenarios.inputs]\nF = {signal}\n"
            ))
        };
        assert_eq!(
            case("{ type = \"sinus\", amplitude = 1, frequency = 1 }"),
            "sc.toml:5:14: error: unknown signal type `sinus`"
        );
        assert_eq!(
            case("{ type = \"sine\", amplitude = 1 }"),
            "sc.toml:5:5: error: a `sine` signal needs `frequency`"
        );
        assert_eq!(
            case("{ type = \"bump\", start = 0, duration = 0, height = 1 }"),
            "sc.toml:5:44: error: a bump's `duration` must be positive, got 0 s"
        );
        assert_eq!(
            case("{ type = \"table\", points = [[0, 1], [0, 2]] }"),
            "sc.toml:5:42: error: table times must increase strictly: 0 s after 0 s"
        );
        assert_eq!(
            case("{ type = \"sine\", amplitude = \"x\", frequency = 1 }"),
            "sc.toml:5:34: error: `amplitude` of a `sine` signal must be a number, found a string"
        );
        assert_eq!(
            case(
                "{ type = \"constant\", value = 1, filter = { numerator = [1, 0, 0], denominator = [1, 1] } }"
            ),
            "sc.toml:5:46: error: the filter is improper: numerator degree 2 exceeds denominator degree 1"
        );
        assert_eq!(
            case(
                "{ type = \"sum\", terms = [{ type = \"constant\", value = 1, filter = { numerator = [1], denominator = [1, 1] } }] }"
            ),
            "sc.toml:5:71: error: a filter is allowed only on the signal of an input, not inside a sum or delay"
        );
        assert_eq!(
            case("{ type = \"csv\", file = \"missing.csv\", column = \"F\" }"),
            "sc.toml:5:28: error: cannot read `./missing.csv`: No such file or directory (os error 2)"
        );
    }

    #[test]
    fn run_settings_are_checked() {
        assert_eq!(
            errors("[[scenarios]]\nname = \"a\"\nt_end = -1\n"),
            "sc.toml:3:9: error: `t_end` must be positive, got -1 s"
        );
        assert_eq!(
            errors("[[scenarios]]\nname = \"a\"\nt_end = 1\nintegrator = \"euler\"\n"),
            "sc.toml:4:14: error: unknown integrator `euler`"
        );
        assert_eq!(
            errors("[[scenarios]]\nname = \"a\"\nt_end = 1\nwindow = [0.5, 2]\n"),
            "sc.toml:4:10: error: `window` must be `[from, to]` in seconds with 0 ≤ from < to ≤ t_end"
        );
        assert_eq!(
            errors(
                "[[scenarios]]\nname = \"a\"\nt_end = 1\n[[scenarios]]\nname = \"a\"\nt_end = 2\n"
            ),
            "sc.toml:5:8: error: duplicate scenario name `a`"
        );
        assert_eq!(
            errors("x = 1\n"),
            "sc.toml:1:1: error: unknown section `x` in a scenario file"
        );
    }

    #[test]
    fn csv_series_are_read_and_checked() {
        let points = read_csv_series("t, F\n0, 1\n0.5, 2\n", "t", "F", 10.0)
            .ok()
            .unwrap();
        assert_eq!(points, vec![(0.0, 10.0), (0.5, 20.0)]);
        assert!(matches!(
            read_csv_series("t,F\n0,1\n0,2\n", "t", "F", 1.0),
            Err(CsvError::Row(3, _))
        ));
        assert!(matches!(
            read_csv_series("t,F\n0,x\n", "t", "F", 1.0),
            Err(CsvError::Row(2, _))
        ));
        assert!(matches!(
            read_csv_series("t,G\n0,1\n", "t", "F", 1.0),
            Err(CsvError::Column(name, _)) if name == "F"
        ));
    }

    #[test]
    fn a_spec_may_carry_its_scenarios() {
        let with =
            format!("{SPEC}\n[[scenarios]]\nname = \"push\"\nt_end = 1\ninputs = {{ F = 1 }}\n");
        let model = crate::parse_str(&with, "s.toml").unwrap();
        let s = parse_scenarios(&with, "s.toml", Path::new("."), &model, false).unwrap();
        assert_eq!(s[0].name, "push");
    }
}
