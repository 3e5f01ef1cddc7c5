//! `mbs sweep SPEC --scenario S --set NAME=START:STOP:N … [--sample NAME=DIST …] --metric M …`:
//! run one scenario over a parameter grid (the Cartesian product of the `--set` ranges, `N`
//! points from `START` to `STOP` inclusive) and, with `--samples K`, `K` Monte-Carlo draws per
//! grid point of the `--sample` parameters (`uniform:LOW:HIGH` or `normal:MEAN:SD`, seeded by
//! `--seed`; draw `i` uses its own ChaCha stream, so a point's values do not depend on which
//! machine or shard runs it). Points run in parallel on the local cores (rayon); `--shard K/N`
//! runs the points whose index is `K − 1` modulo `N`, for batch schedulers (a Slurm job array,
//! a Kubernetes indexed Job, GNU parallel), and `mbs sweep merge` joins the shards' CSV files
//! into the table the unsharded run writes.
//!
//! Metrics: `peak:SERIES`, `rms:SERIES`, `time_of_peak:SERIES` over the run, and
//! `window_peak:SERIES`, `window_rms:SERIES` over the scenario's window; `SERIES` is an output
//! component (`body_acceleration_z`) or an output's magnitude (`|body_acceleration|`). The
//! table has one row per point: `index`, the parameters, the metrics, and `error` (empty, or
//! why the point failed; its metrics are then empty).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use clap::{Args, Subcommand};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use crate::output::{CliError, stdout, write_file};
use crate::scenarios::{load_model, select};
use crate::simulate::{run_one, summarise};

/// `mbs sweep`.
#[derive(Debug, Clone, Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct SweepArgs {
    /// `merge`: join shard files.
    #[command(subcommand)]
    pub merge: Option<SweepCommand>,
    /// The spec file (TOML).
    pub spec: Option<PathBuf>,
    /// A scenario file with one scenario, or the name of one of the spec's `[[scenarios]]`.
    #[arg(long)]
    pub scenario: Option<String>,
    /// A grid axis `NAME=START:STOP:N` (N points, both ends included); repeatable.
    #[arg(long = "set", value_name = "NAME=START:STOP:N", value_parser = parse_axis)]
    pub axes: Vec<Axis>,
    /// A random parameter `NAME=uniform:LOW:HIGH` or `NAME=normal:MEAN:SD`; repeatable.
    #[arg(long = "sample", value_name = "NAME=DIST", value_parser = parse_random)]
    pub random: Vec<Random>,
    /// Monte-Carlo draws per grid point (default 1 if any `--sample` is given).
    #[arg(long)]
    pub samples: Option<usize>,
    /// Seed of the draws.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// A metric (see the module docs); repeatable, at least one.
    #[arg(long = "metric", value_name = "KIND:SERIES")]
    pub metrics: Vec<String>,
    /// Run only shard `K` of `N` (1-based).
    #[arg(long, value_name = "K/N", value_parser = parse_shard)]
    pub shard: Option<(usize, usize)>,
    /// Write the table here (`.csv` or `.json`); default: CSV on stdout.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// `mbs sweep merge`.
#[derive(Debug, Clone, Subcommand)]
pub enum SweepCommand {
    /// Join the CSV files of the shards of one sweep into one table, ordered by point.
    Merge {
        /// The shard files.
        #[arg(required = true)]
        files: Vec<PathBuf>,
        /// The merged file (`.csv` or `.json`); default: CSV on stdout.
        #[arg(long)]
        out: Option<PathBuf>,
    },
}

/// One grid axis.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    /// Parameter name.
    pub name: String,
    /// The values, in order.
    pub values: Vec<f64>,
}

/// A random parameter's distribution.
#[derive(Debug, Clone, PartialEq)]
pub enum Distribution {
    /// Uniform on `[low, high)`.
    Uniform(f64, f64),
    /// Normal with mean and standard deviation.
    Normal(f64, f64),
}

/// One random parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct Random {
    /// Parameter name.
    pub name: String,
    /// Its distribution.
    pub distribution: Distribution,
}

fn numbers(text: &str, what: &str) -> Result<Vec<f64>, String> {
    text.split(':')
        .map(|v| {
            v.trim()
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| format!("`{v}` in `{what}` is not a finite number"))
        })
        .collect()
}

/// Parse `NAME=START:STOP:N`.
pub fn parse_axis(text: &str) -> Result<Axis, String> {
    let (name, range) = text
        .split_once('=')
        .ok_or_else(|| format!("expected NAME=START:STOP:N, got `{text}`"))?;
    let parts: Vec<&str> = range.split(':').collect();
    let values = match parts.as_slice() {
        [single] => numbers(single, text)?,
        [start, stop, n] => {
            let (start, stop) = (numbers(start, text)?[0], numbers(stop, text)?[0]);
            let n: usize = n
                .trim()
                .parse()
                .ok()
                .filter(|&n| n >= 1)
                .ok_or_else(|| format!("`{n}` in `{text}` must be a count ≥ 1"))?;
            if n == 1 {
                vec![start]
            } else {
                (0..n)
                    .map(|i| start + (stop - start) * i as f64 / (n - 1) as f64)
                    .collect()
            }
        }
        _ => {
            return Err(format!(
                "expected NAME=START:STOP:N or NAME=VALUE, got `{text}`"
            ));
        }
    };
    Ok(Axis {
        name: name.trim().to_owned(),
        values,
    })
}

/// Parse `NAME=uniform:LOW:HIGH` or `NAME=normal:MEAN:SD`.
pub fn parse_random(text: &str) -> Result<Random, String> {
    let (name, spec) = text.split_once('=').ok_or_else(|| {
        format!("expected NAME=uniform:LOW:HIGH or NAME=normal:MEAN:SD, got `{text}`")
    })?;
    let (kind, rest) = spec
        .split_once(':')
        .ok_or_else(|| format!("`{text}`: give the distribution, e.g. uniform:1:2"))?;
    let v = numbers(rest, text)?;
    let distribution = match (kind, v.as_slice()) {
        ("uniform", &[low, high]) if low < high => Distribution::Uniform(low, high),
        ("normal", &[mean, sd]) if sd >= 0.0 => Distribution::Normal(mean, sd),
        ("uniform", _) => return Err(format!("`{text}`: uniform needs LOW:HIGH with LOW < HIGH")),
        ("normal", _) => return Err(format!("`{text}`: normal needs MEAN:SD with SD ≥ 0")),
        _ => {
            return Err(format!(
                "`{text}`: unknown distribution `{kind}` (uniform, normal)"
            ));
        }
    };
    Ok(Random {
        name: name.trim().to_owned(),
        distribution,
    })
}

/// Parse `K/N` with `1 ≤ K ≤ N`.
pub fn parse_shard(text: &str) -> Result<(usize, usize), String> {
    let bad = || format!("expected K/N with 1 ≤ K ≤ N, got `{text}`");
    let (k, n) = text.split_once('/').ok_or_else(bad)?;
    let (k, n): (usize, usize) = (
        k.trim().parse().map_err(|_| bad())?,
        n.trim().parse().map_err(|_| bad())?,
    );
    if k >= 1 && k <= n {
        Ok((k, n))
    } else {
        Err(bad())
    }
}

/// The parameter values of point `index` (grid point `index / samples`, draw `index % samples`).
pub fn point(args: &SweepArgs, samples: usize, index: usize) -> Vec<f64> {
    let mut grid = index / samples;
    let mut values = vec![0.0; args.axes.len()];
    // The last axis varies fastest.
    for (slot, axis) in values.iter_mut().zip(&args.axes).rev() {
        *slot = axis.values[grid % axis.values.len()];
        grid /= axis.values.len();
    }
    let mut rng = ChaCha8Rng::seed_from_u64(args.seed);
    rng.set_stream(index as u64);
    for r in &args.random {
        values.push(match r.distribution {
            Distribution::Uniform(low, high) => rng.random_range(low..high),
            // Box–Muller by hand: one formula, not worth the rand_distr dependency.
            Distribution::Normal(mean, sd) => {
                let u1: f64 = 1.0 - rng.random::<f64>(); // (0, 1]: ln is finite
                let u2: f64 = rng.random();
                mean + sd * (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
            }
        });
    }
    values
}

fn metric_value(metric: &str, summaries: &[crate::summary::SeriesSummary]) -> Result<f64, String> {
    let (kind, series) = metric
        .split_once(':')
        .ok_or_else(|| format!("metric `{metric}`: expected KIND:SERIES"))?;
    let s = summaries.iter().find(|s| s.name == series).ok_or_else(|| {
        let names: Vec<&str> = summaries.iter().map(|s| s.name.as_str()).collect();
        format!(
            "metric `{metric}`: unknown series `{series}`; the series are {}",
            names.join(", ")
        )
    })?;
    let pick = |stats: &Option<crate::summary::Statistics>, what: &str| {
        stats
            .as_ref()
            .ok_or_else(|| format!("metric `{metric}`: no samples {what}"))
            .cloned()
    };
    Ok(match kind {
        "peak" => pick(&s.run, "in the run")?.peak,
        "rms" => pick(&s.run, "in the run")?.rms,
        "time_of_peak" => pick(&s.run, "in the run")?.time_of_peak,
        "window_peak" => pick(&s.window, "in the scenario's window (has it one?)")?.peak,
        "window_rms" => pick(&s.window, "in the scenario's window (has it one?)")?.rms,
        _ => {
            return Err(format!(
                "metric `{metric}`: unknown kind `{kind}` (peak, rms, time_of_peak, window_peak, window_rms)"
            ));
        }
    })
}

/// One row of the table.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// Point index.
    pub index: usize,
    /// Parameter values.
    pub parameters: Vec<f64>,
    /// Metric values (empty after an error).
    pub metrics: Vec<f64>,
    /// Why the point failed, or empty.
    pub error: String,
}

fn header(args: &SweepArgs) -> Vec<String> {
    let mut h = vec!["index".to_owned()];
    h.extend(args.axes.iter().map(|a| a.name.clone()));
    h.extend(args.random.iter().map(|r| r.name.clone()));
    h.extend(args.metrics.iter().cloned());
    h.push("error".to_owned());
    h
}

fn csv(header: &[String], rows: &[Row]) -> String {
    let mut text = header.join(",") + "\n";
    for r in rows {
        let _ = write!(text, "{}", r.index);
        for v in r.parameters.iter().chain(&r.metrics) {
            text.push(',');
            mbs_runtime::csv::push_number(&mut text, *v);
        }
        if r.metrics.is_empty() {
            for _ in 0..header.len() - 2 - r.parameters.len() {
                text.push(',');
            }
        }
        // Errors are one line without commas in the table.
        let _ = writeln!(text, ",{}", r.error.replace([',', '\n'], ";"));
    }
    text
}

fn json(header: &[String], rows: &[Row]) -> Result<String, CliError> {
    let records: Vec<serde_json::Value> = rows
        .iter()
        .map(|r| {
            let mut map = serde_json::Map::new();
            map.insert("index".into(), r.index.into());
            let values = r.parameters.iter().chain(&r.metrics);
            for (name, v) in header[1..].iter().zip(values) {
                map.insert(name.clone(), (*v).into());
            }
            if !r.error.is_empty() {
                map.insert("error".into(), r.error.clone().into());
            }
            serde_json::Value::Object(map)
        })
        .collect();
    serde_json::to_string_pretty(&records)
        .map(|s| s + "\n")
        .map_err(|e| CliError::Failed(format!("cannot encode JSON: {e}")))
}

fn write_table(out: Option<&Path>, header: &[String], rows: &[Row]) -> Result<(), CliError> {
    match out {
        None => stdout(&csv(header, rows)),
        Some(path) if path.extension().is_some_and(|e| e == "json") => {
            write_file(path, json(header, rows)?.as_bytes())
        }
        Some(path) => write_file(path, csv(header, rows).as_bytes()),
    }
}

/// `mbs sweep`.
pub fn sweep(args: &SweepArgs) -> Result<(), CliError> {
    if let Some(SweepCommand::Merge { files, out }) = &args.merge {
        return merge(files, out.as_deref());
    }
    let spec_path = args.spec.as_ref().ok_or_else(|| {
        CliError::Usage("mbs sweep needs SPEC (or `mbs sweep merge FILES`)".into())
    })?;
    if args.metrics.is_empty() {
        return Err(CliError::Usage(
            "give at least one --metric KIND:SERIES".into(),
        ));
    }
    if args.samples.is_some() && args.random.is_empty() {
        return Err(CliError::Usage(
            "--samples needs at least one --sample NAME=DIST".into(),
        ));
    }
    let (spec, model) = load_model(spec_path)?;
    let names: Vec<&str> = (0..mbs_runtime::ModelNames::parameter_count(&model))
        .map(|i| mbs_runtime::ModelNames::parameter_name(&model, i))
        .collect();
    for name in args
        .axes
        .iter()
        .map(|a| &a.name)
        .chain(args.random.iter().map(|r| &r.name))
    {
        if !names.contains(&name.as_str()) {
            return Err(CliError::Usage(format!(
                "unknown parameter `{name}`; the parameters are {}",
                names.join(", ")
            )));
        }
    }
    let mut chosen = select(spec_path, &spec, args.scenario.as_deref())?;
    if chosen.len() != 1 {
        return Err(CliError::Usage(format!(
            "the sweep needs one scenario, {} are selected; name one with --scenario",
            chosen.len()
        )));
    }
    let scenario = chosen.remove(0);
    let samples = if args.random.is_empty() {
        1
    } else {
        args.samples.unwrap_or(1).max(1)
    };
    let grid: usize = args.axes.iter().map(|a| a.values.len()).product();
    let total = grid * samples;
    let (k, n) = args.shard.unwrap_or((1, 1));
    let indices: Vec<usize> = (0..total).filter(|i| i % n == k - 1).collect();
    let mut rows: Vec<Row> = indices
        .par_iter()
        .map(|&index| {
            let parameters = point(args, samples, index);
            let sets: Vec<(String, f64)> = args
                .axes
                .iter()
                .map(|a| a.name.clone())
                .chain(args.random.iter().map(|r| r.name.clone()))
                .zip(parameters.iter().copied())
                .collect();
            let result = run_one(&model, &scenario, &sets, false).and_then(|(model, run, _)| {
                let summaries = summarise(&spec, &model, &run, &scenario);
                args.metrics
                    .iter()
                    .map(|m| metric_value(m, &summaries))
                    .collect::<Result<Vec<f64>, String>>()
                    .map_err(CliError::Usage)
            });
            match result {
                Ok(metrics) => Ok(Row {
                    index,
                    parameters,
                    metrics,
                    error: String::new(),
                }),
                // A bad metric is the user's mistake for every point: stop.
                Err(CliError::Usage(m)) => Err(CliError::Usage(m)),
                Err(e) => Ok(Row {
                    index,
                    parameters,
                    metrics: Vec::new(),
                    error: e.to_string(),
                }),
            }
        })
        .collect::<Result<Vec<Row>, CliError>>()?;
    rows.sort_by_key(|r| r.index);
    write_table(args.out.as_deref(), &header(args), &rows)
}

/// `mbs sweep merge`: the shards' rows in point order; the headers must agree, no point may
/// appear twice, and the indices must run from 0 without gaps.
pub fn merge(files: &[PathBuf], out: Option<&Path>) -> Result<(), CliError> {
    let mut header: Option<Vec<String>> = None;
    let mut lines: Vec<(usize, String)> = Vec::new();
    for file in files {
        let text = std::fs::read_to_string(file)
            .map_err(|e| CliError::Failed(format!("cannot read `{}`: {e}", file.display())))?;
        let mut it = text.lines();
        let h: Vec<String> = it
            .next()
            .ok_or_else(|| CliError::Failed(format!("`{}` is empty", file.display())))?
            .split(',')
            .map(str::to_owned)
            .collect();
        if h.first().map(String::as_str) != Some("index") {
            return Err(CliError::Failed(format!(
                "`{}` is not a sweep table (its header does not start with `index`)",
                file.display()
            )));
        }
        match &header {
            None => header = Some(h),
            Some(first) if *first != h => {
                return Err(CliError::Failed(format!(
                    "`{}` has another header than `{}`: not a shard of the same sweep",
                    file.display(),
                    files[0].display()
                )));
            }
            Some(_) => {}
        }
        for (number, line) in it.enumerate() {
            let index = line
                .split(',')
                .next()
                .and_then(|i| i.parse::<usize>().ok())
                .ok_or_else(|| {
                    CliError::Failed(format!("{}:{}: no point index", file.display(), number + 2))
                })?;
            lines.push((index, line.to_owned()));
        }
    }
    lines.sort_by_key(|l| l.0);
    for (expected, (index, _)) in lines.iter().enumerate() {
        if *index != expected {
            return Err(CliError::Failed(if *index < expected {
                format!("point {index} appears twice")
            } else {
                format!("point {expected} is missing (a shard not given?)")
            }));
        }
    }
    let header = header.unwrap_or_default();
    let mut text = header.join(",") + "\n";
    for (_, line) in &lines {
        text.push_str(line);
        text.push('\n');
    }
    match out {
        None => stdout(&text),
        Some(path) if path.extension().is_some_and(|e| e == "json") => Err(CliError::Usage(
            "mbs sweep merge writes CSV; give --out FILE.csv".into(),
        )),
        Some(path) => write_file(path, text.as_bytes()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axes_draws_and_shards_parse() {
        assert_eq!(parse_axis("k=1:2:3").unwrap().values, vec![1.0, 1.5, 2.0]);
        assert_eq!(parse_axis("k=4").unwrap().values, vec![4.0]);
        assert!(parse_axis("k=1:2:0").unwrap_err().contains("count"));
        assert_eq!(
            parse_random("d=normal:1:0.1").unwrap().distribution,
            Distribution::Normal(1.0, 0.1)
        );
        assert!(parse_random("d=uniform:2:1").is_err());
        assert!(
            parse_random("d=cauchy:0:1")
                .unwrap_err()
                .contains("unknown distribution")
        );
        assert_eq!(parse_shard("2/3"), Ok((2, 3)));
        assert!(parse_shard("4/3").is_err() && parse_shard("0/3").is_err());
    }

    #[test]
    fn points_enumerate_the_grid_and_draw_reproducibly() {
        let mut args = SweepArgs {
            merge: None,
            spec: None,
            scenario: None,
            axes: vec![
                parse_axis("a=0:1:2").unwrap(),
                parse_axis("b=10:30:3").unwrap(),
            ],
            random: vec![parse_random("c=uniform:5:6").unwrap()],
            samples: Some(2),
            seed: 7,
            metrics: vec![],
            shard: None,
            out: None,
        };
        // 2 × 3 grid points × 2 draws; the last axis fastest.
        let p = |i| point(&args, 2, i);
        assert_eq!(&p(0)[..2], &[0.0, 10.0]);
        assert_eq!(&p(2)[..2], &[0.0, 20.0]);
        assert_eq!(&p(6)[..2], &[1.0, 10.0]);
        assert_eq!(&p(11)[..2], &[1.0, 30.0]);
        assert_ne!(p(0)[2], p(1)[2]);
        assert!((5.0..6.0).contains(&p(3)[2]));
        assert_eq!(p(3), p(3));
        let drawn = p(3)[2];
        args.seed = 8;
        assert_ne!(point(&args, 2, 3)[2], drawn);
    }
}
