//! `samplekit study CONFIG.toml [-o results.csv] [--scheduler ADDRESS]`: a study (the core's
//! `study` module) run on the local cores, or on a Dask cluster through the Python package.
//!
//! Chunks are stored as they finish, one part file each (written to a temporary file and
//! renamed) in `OUT.parts/`, beside a `study.txt` that names the study; running the same
//! study with the same output again runs only the missing chunks. When every chunk is there
//! the rows are merged in task order into OUT and the summary is written to
//! `STEM.summary.csv` beside it (`results.summary.csv` for `results.csv`) and printed.

use crate::config::Source;
use crate::error::CliError;
use clap::Args;
use samplekit::study::{self, Item, Parts, Spec};
use std::path::{Path, PathBuf};

#[derive(Args)]
pub struct StudyArgs {
    /// The study (TOML; the README lists its keys)
    pub config: PathBuf,
    /// Results: .csv here, or .parquet (through the Python package, with pyarrow)
    #[arg(short = 'o', long, default_value = "results.csv")]
    pub output: PathBuf,
    /// A Dask scheduler (tcp://host:port): run the chunks there, through `python -m
    /// samplekit.studies` (SAMPLEKIT_PYTHON names the interpreter; default python3)
    #[arg(long)]
    pub scheduler: Option<String>,
    /// Also write an HTML report of the results (log-log plots per measure, the summary) here
    #[arg(long)]
    pub report: Option<PathBuf>,
    /// Refuse, before anything runs, a study whose estimated time on one core (its metrics'
    /// costs, `samplekit metrics`; docs/estimates.md) exceeds this
    #[arg(long, default_value_t = 3600.0)]
    pub max_seconds: f64,
}

/// A TOML value as a study description item.
fn item(v: &toml::Value) -> Result<Item, CliError> {
    Ok(match v {
        toml::Value::Integer(i) => Item::Int(*i),
        toml::Value::Float(x) => Item::Float(*x),
        toml::Value::Boolean(b) => Item::Bool(*b),
        toml::Value::String(s) => Item::Str(s.clone()),
        toml::Value::Array(a) => Item::List(a.iter().map(item).collect::<Result<_, _>>()?),
        toml::Value::Table(t) => Item::Table(
            t.iter()
                .map(|(k, v)| Ok((k.clone(), item(v)?)))
                .collect::<Result<_, CliError>>()?,
        ),
        toml::Value::Datetime(d) => return Err(format!("a date ({d}) is not a study value").into()),
    })
}

/// The byte offset of the line where top-level `key` is set, if it is.
fn key_offset(text: &str, key: &str) -> Option<usize> {
    let mut at = 0;
    for line in text.split_inclusive('\n') {
        let t = line.trim_start();
        if let Some(rest) = t.strip_prefix(key) {
            if rest.trim_start().starts_with('=') {
                return Some(at);
            }
        }
        at += line.len();
    }
    None
}

/// Reads and validates a study (the core's one validator); errors name the key and its line.
pub fn parse(file: &str, text: &str) -> Result<Spec, CliError> {
    let src = Source {
        file: file.to_string(),
        text,
    };
    let table: toml::Table = crate::config::parse(&src, text)?;
    let items = table
        .iter()
        .map(|(k, v)| Ok((k.clone(), item(v).map_err(|e| format!("{file}: {k}: {e}"))?)))
        .collect::<Result<Vec<_>, CliError>>()?;
    Spec::from_items(&items).map_err(|e| match key_offset(text, &e.key) {
        Some(at) if !e.key.is_empty() => src.at(at..at, &e.error),
        _ => format!("{file}: {}", e.error).into(),
    })
}

pub fn summary_path(out: &Path) -> PathBuf {
    let stem = out
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("results");
    out.with_file_name(format!("{stem}.summary.csv"))
}

pub fn study(a: StudyArgs) -> Result<(), CliError> {
    let text = std::fs::read_to_string(&a.config)
        .map_err(|e| format!("cannot read {}: {e}", a.config.display()))?;
    let spec = parse(&a.config.display().to_string(), &text)?;
    crate::check_max_seconds(a.max_seconds)?;
    let what = format!("{}: the study", a.config.display());
    crate::within_max_seconds(&what, spec.estimated_seconds(), a.max_seconds)?;
    let ext = a
        .output
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    if !matches!(ext.as_str(), "csv" | "parquet") {
        return Err(format!(
            "-o {} has an unknown extension: use .csv or .parquet",
            a.output.display()
        )
        .into());
    }
    if a.scheduler.is_some() || ext == "parquet" {
        through_python(&a)?;
        // the Python driver stored the chunks in the same layout: read them for the report
        if let Some(dir) = &a.report {
            let parts = Parts::open(&spec, &a.output)?;
            let loaded = parts.load(&spec)?;
            for line in &loaded.discarded {
                eprintln!("samplekit: warning: {line}");
            }
            let all = loaded.chunks.into_iter().flatten();
            let merged = study::merge(&spec, all.flatten().collect())?;
            crate::demo::study_page(dir, &a.config.display().to_string(), &text, &merged.summary)?;
        }
        return Ok(());
    }
    let parts = Parts::open(&spec, &a.output)?;
    let loaded = parts.load(&spec)?;
    for line in &loaded.discarded {
        eprintln!("samplekit: warning: {line}");
    }
    let mut done = loaded.chunks;
    let todo: Vec<u64> = (0..spec.chunk_count())
        .filter(|&k| done[k as usize].is_none())
        .collect();
    eprintln!(
        "samplekit study: {} tasks in {} chunks; {} stored, {} to run",
        spec.task_count(),
        spec.chunk_count(),
        spec.chunk_count() as usize - todo.len(),
        todo.len()
    );
    let pb = crate::render::progress_bar(todo.len() as u64);
    let start = std::time::Instant::now();
    let clock = || start.elapsed().as_secs_f64();
    for &k in &todo {
        let rows = study::run_chunk(&spec, k, &clock)?;
        parts.save(&spec, k, &rows)?;
        done[k as usize] = Some(rows);
        if let Some(pb) = &pb {
            pb.inc(1);
        }
    }
    if let Some(pb) = pb {
        pb.finish_and_clear();
    }
    let merged = study::merge(&spec, done.into_iter().flatten().flatten().collect())?;
    if merged.missing > 0 {
        return Err(format!("{} tasks have no row after every chunk ran", merged.missing).into());
    }
    crate::output::atomic_write(&a.output, |w| {
        std::io::Write::write_all(w, merged.csv.as_bytes())
    })?;
    let (rows, summary) = (&merged.rows, &merged.summary);
    let sum_path = summary_path(&a.output);
    let csv = study::summary_csv(summary);
    crate::output::atomic_write(&sum_path, |w| std::io::Write::write_all(w, csv.as_bytes()))?;
    let failed = rows.iter().filter(|r| r.failure.is_some()).count();
    let mut report = format!(
        "wrote {} ({} rows, {failed} failed) and {}\n",
        a.output.display(),
        rows.len(),
        sum_path.display()
    );
    let mut last = String::new();
    for s in summary {
        let key = format!("{} d={} {}", s.pattern, s.d, s.measure);
        if key != last {
            report += &format!(
                "{key}: {} ∝ n^{:.3} (95% CI [{:.3}, {:.3}])\n",
                s.statistic, s.slope, s.slope_low, s.slope_high
            );
            last = key;
        }
    }
    crate::say(&report);
    if let Some(dir) = &a.report {
        crate::demo::study_page(dir, &a.config.display().to_string(), &text, summary)?;
    }
    Ok(())
}

fn through_python(a: &StudyArgs) -> Result<(), CliError> {
    let python = std::env::var("SAMPLEKIT_PYTHON").unwrap_or_else(|_| "python3".into());
    // the Dask and Parquet paths are the Python package's documented entry point
    // (`python -m samplekit.studies`): check that this interpreter has it before handing over
    let probe = std::process::Command::new(&python)
        .args(["-c", "import samplekit.studies"])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .status();
    if !probe.is_ok_and(|s| s.success()) {
        let what = if a.scheduler.is_some() {
            "--scheduler"
        } else {
            "a .parquet output"
        };
        return Err(format!(
            "{what} runs through the samplekit Python package, which {python} cannot import: pip install samplekit[dask] there, or name another interpreter with SAMPLEKIT_PYTHON"
        ).into());
    }
    // `main` called directly: `-m samplekit.studies` would run the module a second time (the
    // package imports it), which Python warns about on every run
    let mut cmd = std::process::Command::new(&python);
    cmd.args([
        "-c",
        "import sys, samplekit.studies as s; sys.exit(s.main(sys.argv[1:]))",
    ])
    .arg(&a.config)
    .arg("-o")
    .arg(&a.output);
    if let Some(s) = &a.scheduler {
        cmd.args(["--scheduler", s]);
    }
    let status = cmd.status().map_err(|e| {
        format!("cannot start {python} for samplekit.studies (pip install samplekit[dask]): {e}")
    })?;
    if !status.success() {
        // the Python driver has printed its one-line error
        std::process::exit(status.code().unwrap_or(2));
    }
    Ok(())
}
