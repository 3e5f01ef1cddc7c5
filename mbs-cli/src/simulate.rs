//! `mbs simulate SPEC [--scenario FILE|NAME] [--out DIR] [--json] [--set NAME=VALUE]`: run
//! scenarios on the generic solver (no compile step) and write, per scenario, into `DIR`:
//! `<scenario>.csv` (header of names and units: time, minimal coordinates and velocities,
//! inputs, outputs), `<scenario>_<output>.{png,svg}` (one figure per spec output) and
//! `<scenario>_summary.json` (per output component and output magnitude: peak, time of peak,
//! RMS over the run and the window). Every file is written under a temporary name and renamed.
//!
//! A closed-loop model run partitioned with an adaptive integrator switches its minimal
//! coordinates where the dependent block of the closing Jacobian degenerates (scenario key
//! `repartition`, default `true`; `mbs_runtime::run`): the summary then prints one line per
//! switch (time, old → new minimal coordinates, the pivot figure before and after) and their
//! count, and the JSON has `"repartitions"`. The CSV columns stay the spec's minimal
//! coordinates throughout. Without a switch nothing of it is printed or written.

use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::time::Instant;

use indicatif::{ProgressBar, ProgressStyle};
use mbs_plot::{Figure, write_png_and_svg};
use mbs_runtime::names::Units;
use mbs_runtime::run::{Run, apply_parameters, simulate_scenario};
use mbs_runtime::{GenericModel, ModelNames, write_csv};
use mbs_spec::scenario::Scenario;
use mbs_spec::{Dimension, Model};
use serde::Serialize;

use crate::output::{CliError, commit, create_dir, stdout, temporary_path, write_file};
use crate::scenarios::{apply_sets, load_model, select};
use crate::summary::SeriesSummary;

/// Options of `mbs simulate`.
#[derive(Debug, Clone)]
pub struct SimulateOptions {
    /// The spec file.
    pub spec: PathBuf,
    /// `--scenario FILE|NAME`.
    pub scenario: Option<String>,
    /// Output directory.
    pub out: PathBuf,
    /// Print the summaries as JSON on stdout.
    pub json: bool,
    /// Parameter overrides, applied after the scenario's own.
    pub sets: Vec<(String, f64)>,
    /// Skip the figures.
    pub no_plots: bool,
}

/// The summary of one scenario run (`<scenario>_summary.json`).
#[derive(Debug, Clone, Serialize)]
pub struct RunSummary {
    /// Scenario name.
    pub scenario: String,
    /// End time (s).
    pub t_end: f64,
    /// Samples written.
    pub samples: usize,
    /// The summary window (s), if any.
    pub window: Option<[f64; 2]>,
    /// Accepted steps (the adaptive integrators, all of them together).
    pub accepted_steps: Option<usize>,
    /// The integrators that ran, in order, with the interval each covered.
    pub integrators: Vec<IntegratorSpan>,
    /// Why these integrators ran (the choice asked for, or where the stiffness test fired).
    pub integration: String,
    /// Every switch of the minimal coordinates during the run (absent from the JSON if none).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub repartitions: Vec<RepartitionSummary>,
    /// Wall-clock time of the run (s).
    pub wall_s: f64,
    /// Per output component, then per output magnitude.
    pub outputs: Vec<SeriesSummary>,
    /// The files written.
    pub files: Vec<String>,
}

/// One integrator's share of a run.
#[derive(Debug, Clone, Serialize)]
pub struct IntegratorSpan {
    /// `dopri5`, `dop853`, `radau5`, `rk4` or `sdirk3`.
    pub method: String,
    /// Start of the interval it covered (s).
    pub from: f64,
    /// End of the interval (s).
    pub to: f64,
    /// Accepted steps (adaptive integrators).
    pub accepted_steps: Option<usize>,
}

/// One switch of the minimal coordinates (`mbs_runtime::Repartition`).
#[derive(Debug, Clone, Serialize)]
pub struct RepartitionSummary {
    /// When (s).
    pub time: f64,
    /// The minimal coordinates before, by spec name.
    pub from: Vec<String>,
    /// The minimal coordinates after, by spec name.
    pub to: Vec<String>,
    /// The pivot figure of the old dependent block there (below the threshold).
    pub pivot_figure_before: f64,
    /// The pivot figure of the new dependent block there.
    pub pivot_figure_after: f64,
    /// The line the summary prints.
    pub text: String,
}

/// The re-partitions of a run, for the summary.
pub fn repartitions(run: &Run) -> Vec<RepartitionSummary> {
    run.repartitions
        .iter()
        .map(|r| RepartitionSummary {
            time: r.time,
            from: r.old_names.clone(),
            to: r.new_names.clone(),
            pivot_figure_before: r.pivot_ratio_before,
            pivot_figure_after: r.pivot_ratio_after,
            text: r.to_string(),
        })
        .collect()
}

/// The integrators of a run and why they ran: the stretches before the last re-partition
/// (named by the method asked for), then the integrators of the last stretch.
pub fn integrators(run: &Run, scenario: &Scenario) -> (Vec<IntegratorSpan>, String) {
    match &run.integration {
        Some(report) => (
            run.stretches
                .iter()
                .map(|s| IntegratorSpan {
                    method: s.method.name().to_owned(),
                    from: s.from,
                    to: s.to,
                    accepted_steps: Some(s.accepted_steps),
                })
                .chain(report.runs.iter().map(|r| IntegratorSpan {
                    method: r.method.name().to_owned(),
                    from: r.from,
                    to: r.to,
                    accepted_steps: Some(r.statistics.accepted),
                }))
                .collect(),
            report.reason.clone(),
        ),
        None => {
            let name = mbs_runtime::integrator_name(scenario.integrator);
            (
                vec![IntegratorSpan {
                    method: name.to_owned(),
                    from: 0.0,
                    to: scenario.t_end,
                    accepted_steps: None,
                }],
                format!("{name} asked for (fixed steps)"),
            )
        }
    }
}

/// Components per spec output.
pub fn components(model: &Model) -> usize {
    match model.dimension {
        Dimension::Planar => 2,
        Dimension::Spatial => 3,
    }
}

/// Run `scenario` on a copy of `prototype` (a generic model with the spec's own parameter
/// values) with the scenario's and the command line's parameters set. The copy shares no
/// buffers with the prototype and costs a fraction of compiling the plan again.
pub fn run_one(
    prototype: &GenericModel,
    scenario: &Scenario,
    sets: &[(String, f64)],
    show_progress: bool,
) -> Result<(GenericModel, Run, f64), CliError> {
    let mut model = prototype.clone();
    apply_parameters(&mut model, scenario)?;
    apply_sets(&mut model, sets)?;
    let bar = (show_progress && scenario.t_end > 30.0).then(|| {
        let bar = ProgressBar::new((scenario.t_end * scenario.rate_hz).floor() as u64 + 1);
        bar.set_style(
            ProgressStyle::with_template("{bar:40} {pos}/{len} samples, {elapsed} ({eta} left)")
                .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        bar
    });
    let started = Instant::now();
    let run = simulate_scenario(&model, scenario, |_| {
        if let Some(bar) = &bar {
            bar.inc(1);
        }
    })
    .map_err(|e| {
        // The library's advice names its Rust API; a scenario's way out is its own key, for a
        // degenerated partition and for loops closed across a singular configuration of it.
        let partition_trouble = e.degenerate_partition().is_some()
            || matches!(e, mbs_runtime::RuntimeError::ClosureBranchChanged { .. });
        let hint = if partition_trouble && !scenario.repartition {
            "; in this scenario: drop `repartition = false` (re-partitioning during the run is \
             the default), or set `formulation = \"multipliers\"`"
        } else {
            ""
        };
        CliError::Failed(format!("scenario `{}`: {e}{hint}", scenario.name))
    })?;
    if let Some(bar) = bar {
        bar.finish_and_clear();
    }
    Ok((model, run, started.elapsed().as_secs_f64()))
}

/// The summaries of every output component and every output's magnitude.
pub fn summarise(
    spec: &Model,
    model: &GenericModel,
    run: &Run,
    scenario: &Scenario,
) -> Vec<SeriesSummary> {
    let units = Units::of(spec);
    let per = components(spec);
    let mut out = Vec::new();
    for k in 0..run.output_count {
        out.push(SeriesSummary::new(
            model.output_name(k),
            units.outputs.get(k).copied().unwrap_or("-"),
            &run.output_series(k),
            scenario.t_end,
            scenario.window,
        ));
    }
    for (o, output) in spec.outputs.iter().enumerate() {
        let magnitude: Vec<(f64, f64)> = (0..run.len())
            .map(|i| {
                let sq: f64 = (0..per).map(|c| run.output(i, o * per + c).powi(2)).sum();
                (run.times[i], sq.sqrt())
            })
            .collect();
        out.push(SeriesSummary::new(
            &format!("|{}|", output.name),
            units.outputs.get(o * per).copied().unwrap_or("-"),
            &magnitude,
            scenario.t_end,
            scenario.window,
        ));
    }
    out
}

fn write_run_csv(
    path: &Path,
    model: &GenericModel,
    units: &Units,
    run: &Run,
) -> Result<(), CliError> {
    let temporary = temporary_path(path);
    let fail = |e: std::io::Error| {
        std::fs::remove_file(&temporary).ok();
        CliError::Failed(format!("cannot write `{}`: {e}", path.display()))
    };
    let file = std::fs::File::create(&temporary).map_err(fail)?;
    let mut writer = BufWriter::new(file);
    write_csv(model, units, run, &mut writer).map_err(fail)?;
    writer
        .into_inner()
        .map_err(|e| fail(e.into_error()))?
        .sync_all()
        .map_err(fail)?;
    commit(&temporary, path)
}

/// `mbs simulate`.
pub fn simulate(options: &SimulateOptions) -> Result<(), CliError> {
    let (spec, prototype) = load_model(&options.spec)?;
    let scenarios = select(&options.spec, &spec, options.scenario.as_deref())?;
    create_dir(&options.out)?;
    let units = Units::of(&spec);
    let per = components(&spec);
    let mut summaries = Vec::new();
    for scenario in &scenarios {
        let (model, run, wall_s) = run_one(&prototype, scenario, &options.sets, !options.json)?;
        let mut files = Vec::new();
        let csv = options.out.join(format!("{}.csv", scenario.name));
        write_run_csv(&csv, &model, &units, &run)?;
        files.push(csv.display().to_string());
        if !options.no_plots {
            for (o, output) in spec.outputs.iter().enumerate() {
                let series = (0..per)
                    .map(|c| {
                        let k = o * per + c;
                        (model.output_name(k).to_owned(), run.output_series(k))
                    })
                    .collect();
                let unit = units.outputs.get(o * per).copied().unwrap_or("-");
                let title = format!("{}: {}", scenario.name, output.name);
                let y_label = format!("{} [{unit}]", output.name);
                let figure = Figure {
                    title: &title,
                    y_label: &y_label,
                    series,
                };
                let stem = format!("{}_{}", scenario.name, output.name);
                for path in write_png_and_svg(&figure, &options.out, &stem)
                    .map_err(|e| CliError::Failed(e.to_string()))?
                {
                    files.push(path.display().to_string());
                }
            }
        }
        let summary_path = options.out.join(format!("{}_summary.json", scenario.name));
        files.push(summary_path.display().to_string());
        let (integrators, integration) = integrators(&run, scenario);
        let summary = RunSummary {
            scenario: scenario.name.clone(),
            t_end: scenario.t_end,
            samples: run.len(),
            window: scenario.window,
            accepted_steps: run.statistics.map(|s| s.accepted),
            integrators,
            integration,
            repartitions: repartitions(&run),
            wall_s,
            outputs: summarise(&spec, &model, &run, scenario),
            files,
        };
        let json = serde_json::to_string_pretty(&summary)
            .map_err(|e| CliError::Failed(format!("cannot encode the summary: {e}")))?;
        write_file(&summary_path, format!("{json}\n").as_bytes())?;
        summaries.push(summary);
    }
    if options.json {
        let json = serde_json::to_string_pretty(&summaries)
            .map_err(|e| CliError::Failed(format!("cannot encode the summary: {e}")))?;
        stdout(&format!("{json}\n"))
    } else {
        stdout(&report(&summaries))
    }
}

/// A time (s) to the microsecond, without trailing zeros.
fn short(t: f64) -> String {
    let text = format!("{t:.6}");
    text.trim_end_matches('0').trim_end_matches('.').to_owned()
}

/// The human-readable table of the summaries.
fn report(summaries: &[RunSummary]) -> String {
    let mut text = String::new();
    for s in summaries {
        let _ = writeln!(
            text,
            "scenario {}: {} samples over 0–{} s in {:.3} s",
            s.scenario, s.samples, s.t_end, s.wall_s
        );
        let spans: Vec<String> = s
            .integrators
            .iter()
            .map(|r| {
                let steps = r
                    .accepted_steps
                    .map(|n| format!(", {n} steps"))
                    .unwrap_or_default();
                format!("{} {}–{} s{steps}", r.method, short(r.from), short(r.to))
            })
            .collect();
        let _ = writeln!(
            text,
            "integrators: {} ({})",
            spans.join(", then "),
            s.integration
        );
        if !s.repartitions.is_empty() {
            let _ = writeln!(
                text,
                "re-partitions: {} (the dependent block of the closing Jacobian degenerated)",
                s.repartitions.len()
            );
            for r in &s.repartitions {
                let _ = writeln!(text, "  re-partitioned at {}", r.text);
            }
        }
        let _ = writeln!(
            text,
            "{:<32} {:>14} {:>10} {:>14}{}",
            "output",
            "peak",
            "at [s]",
            "rms",
            s.window
                .map(|[a, b]| format!(" {:>14} {:>14}", format!("peak {a}–{b} s"), "rms window"))
                .unwrap_or_default()
        );
        for o in &s.outputs {
            let Some(run) = &o.run else { continue };
            let name = format!("{} [{}]", o.name, o.unit);
            let _ = writeln!(
                text,
                "{name:<32} {:>14.6e} {:>10.4} {:>14.6e}{}",
                run.peak,
                run.time_of_peak,
                run.rms,
                o.window
                    .as_ref()
                    .map(|w| format!(" {:>14.6e} {:>14.6e}", w.peak, w.rms))
                    .unwrap_or_default()
            );
        }
        for f in &s.files {
            let _ = writeln!(text, "wrote {f}");
        }
    }
    text
}

use std::fmt::Write as _;
