//! `samplekit study CONFIG.toml [-o results.csv] [--scheduler ADDRESS]`: a study (the core's
//! `study` module) run on the local cores, or on a Dask cluster through the Python package.
//!
//! Chunks are stored as they finish, one part file each (written to a temporary file and
//! renamed) in `OUT.parts/`, beside a `study.txt` that names the study; running the same
//! study with the same output again runs only the missing chunks. When every chunk is there
//! the rows are merged in task order into OUT and the summary is written to
//! `STEM.summary.csv` beside it (`results.summary.csv` for `results.csv`) and printed.

use crate::config::{choice, int_in, Source, S};
use clap::Args;
use samplekit::study::{self, Spec};
use samplekit::{points, Choice};
use serde::Deserialize;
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
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Config {
    patterns: Vec<S<toml::Value>>,
    dims: Option<S<toml::Value>>,
    log2_n: Option<S<Vec<i64>>>,
    n: Option<S<Vec<i64>>>,
    seeds: Option<S<toml::Value>>,
    integrands: Option<S<Vec<String>>>,
    metrics: Option<S<Vec<String>>>,
    chunk_size: Option<S<i64>>,
}

/// An integer or a list of integers.
fn int_list(src: &Source, key: &str, v: &S<toml::Value>, lo: i64) -> Result<Vec<i64>, String> {
    let bad = || {
        src.at(
            v.span(),
            format!("{key} must be an integer or a list of integers (each at least {lo})"),
        )
    };
    let list = match v.get_ref() {
        toml::Value::Integer(i) => vec![*i],
        toml::Value::Array(a) => a
            .iter()
            .map(|x| x.as_integer())
            .collect::<Option<Vec<i64>>>()
            .ok_or_else(bad)?,
        _ => return Err(bad()),
    };
    if list.iter().any(|&x| x < lo) {
        return Err(bad());
    }
    Ok(list)
}

/// Reads and validates a study; errors name the key and its line.
pub fn parse(file: &str, text: &str) -> Result<Spec, String> {
    let src = Source {
        file: file.to_string(),
        text,
    };
    let cfg: Config = crate::config::parse(&src, text)?;
    let patterns: Vec<Choice> = cfg
        .patterns
        .iter()
        .map(|e| {
            choice(&src, "pattern", e, |n| {
                points::pattern(n).map(|i| (i.name, i.options))
            })
        })
        .collect::<Result<_, _>>()?;
    let dims = match &cfg.dims {
        None => vec![2],
        Some(v) => int_list(&src, "dims", v, 1)?
            .into_iter()
            .map(|d| d as usize)
            .collect(),
    };
    let sizes: Vec<u64> = match (&cfg.log2_n, &cfg.n) {
        (Some(_), Some(n)) => {
            return Err(src.at(n.span(), "give log2_n = [a, b] or n = [...], not both"))
        }
        (None, None) => {
            return Err(format!(
                "{file}: a study needs log2_n = [a, b] or n = [...]"
            ))
        }
        (Some(v), None) => match v.get_ref()[..] {
            [a, b] if 0 <= a && a <= b && b <= 24 => (a..=b).map(|m| 1u64 << m).collect(),
            _ => {
                return Err(src.at(
                    v.span(),
                    format!(
                        "log2_n = {:?} is out of range: [a, b] with 0 <= a <= b <= 24",
                        v.get_ref()
                    ),
                ))
            }
        },
        (None, Some(v)) => {
            if v.get_ref().iter().any(|&n| n < 1) {
                return Err(src.at(v.span(), "n: every size must be at least 1"));
            }
            v.get_ref().iter().map(|&n| n as u64).collect()
        }
    };
    let seeds: Vec<u64> = match &cfg.seeds {
        None => (0..16).collect(),
        Some(v) => match v.get_ref() {
            toml::Value::Integer(k) if (1..=100_000).contains(k) => (0..*k as u64).collect(),
            toml::Value::Integer(k) => {
                return Err(src.at(
                    v.span(),
                    format!("seeds = {k} is out of range: a count 1..=100000 or a list"),
                ))
            }
            _ => int_list(&src, "seeds", v, 0)?
                .into_iter()
                .map(|s| s as u64)
                .collect(),
        },
    };
    let spec = Spec {
        patterns,
        dims,
        sizes,
        seeds,
        integrands: cfg
            .integrands
            .as_ref()
            .map(|v| v.get_ref().clone())
            .unwrap_or_default(),
        metrics: cfg
            .metrics
            .as_ref()
            .map(|v| v.get_ref().clone())
            .unwrap_or_default(),
        chunk_size: int_in(&src, "chunk_size", &cfg.chunk_size, 0, 0, 1 << 20)? as usize,
    };
    spec.validate().map_err(|e| {
        let msg = e.to_string();
        // the line of the key the message is about
        let spans = [
            ("metric", cfg.metrics.as_ref().map(|v| v.span())),
            ("integrand", cfg.integrands.as_ref().map(|v| v.span())),
            ("dims", cfg.dims.as_ref().map(|v| v.span())),
            ("d ", cfg.dims.as_ref().map(|v| v.span())),
            ("n ×", cfg.dims.as_ref().map(|v| v.span())),
            ("seeds", cfg.seeds.as_ref().map(|v| v.span())),
            (
                "n",
                cfg.n.as_ref().or(cfg.log2_n.as_ref()).map(|v| v.span()),
            ),
            ("pattern", cfg.patterns.first().map(|v| v.span())),
        ];
        let lower = msg.to_lowercase();
        spans
            .iter()
            .find(|(key, span)| {
                span.is_some() && (lower.starts_with(key) || lower.contains(&format!(" {key}")))
            })
            .and_then(|(_, span)| span.clone())
            .map_or_else(|| format!("{file}: {msg}"), |span| src.at(span, &msg))
    })?;
    Ok(spec)
}

fn read_parts(spec: &Spec, parts: &Path) -> Result<Vec<Option<String>>, String> {
    let mut done = vec![None; spec.chunk_count() as usize];
    for (k, slot) in done.iter_mut().enumerate() {
        let path = parts.join(format!("chunk-{k:06}.csv"));
        if let Ok(text) = std::fs::read_to_string(&path) {
            study::parse_rows(spec, &text).map_err(|e| format!("{}: {e}", path.display()))?;
            *slot = Some(text);
        }
    }
    Ok(done)
}

/// The parts directory of `out`, made (or checked) for `spec`.
fn parts_dir(spec: &Spec, out: &Path) -> Result<PathBuf, String> {
    let mut name = out.file_name().unwrap_or_default().to_os_string();
    name.push(".parts");
    let parts = out.with_file_name(name);
    std::fs::create_dir_all(&parts)
        .map_err(|e| format!("cannot create {}: {e}", parts.display()))?;
    let stamp = parts.join("study.txt");
    let describe = spec.describe() + "\n";
    match std::fs::read_to_string(&stamp) {
        Ok(text) if text == describe => {}
        Ok(_) => {
            return Err(format!(
                "{} holds the chunks of another study: remove it or choose another -o",
                parts.display()
            ))
        }
        Err(_) => crate::output::atomic_write(&stamp, |w| {
            std::io::Write::write_all(w, describe.as_bytes())
        })?,
    }
    Ok(parts)
}

pub fn summary_path(out: &Path) -> PathBuf {
    let stem = out
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("results");
    out.with_file_name(format!("{stem}.summary.csv"))
}

pub fn study(a: StudyArgs) -> Result<(), String> {
    let text = std::fs::read_to_string(&a.config)
        .map_err(|e| format!("cannot read {}: {e}", a.config.display()))?;
    let spec = parse(&a.config.display().to_string(), &text)?;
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
        ));
    }
    if a.scheduler.is_some() || ext == "parquet" {
        through_python(&a)?;
        // the Python driver stored the chunks in the same layout: read them for the report
        if let Some(dir) = &a.report {
            let parts = parts_dir(&spec, &a.output)?;
            let all: String = read_parts(&spec, &parts)?.into_iter().flatten().collect();
            let merged = study::merge(&spec, &all).map_err(|e| e.to_string())?;
            crate::demo::study_page(dir, &a.config.display().to_string(), &text, &merged.summary)?;
        }
        return Ok(());
    }
    let parts = parts_dir(&spec, &a.output)?;
    let mut done = read_parts(&spec, &parts)?;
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
    for &k in &todo {
        let rows = study::run_chunk(&spec, k).map_err(|e| e.to_string())?;
        let path = parts.join(format!("chunk-{k:06}.csv"));
        crate::output::atomic_write(&path, |w| std::io::Write::write_all(w, rows.as_bytes()))?;
        done[k as usize] = Some(rows);
        if let Some(pb) = &pb {
            pb.inc(1);
        }
    }
    if let Some(pb) = pb {
        pb.finish_and_clear();
    }
    let all: String = done.into_iter().flatten().collect();
    let merged = study::merge(&spec, &all).map_err(|e| e.to_string())?;
    if merged.missing > 0 {
        return Err(format!(
            "{} tasks have no row after every chunk ran",
            merged.missing
        ));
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

fn through_python(a: &StudyArgs) -> Result<(), String> {
    let python = std::env::var("SAMPLEKIT_PYTHON").unwrap_or_else(|_| "python3".into());
    let mut cmd = std::process::Command::new(&python);
    cmd.args(["-m", "samplekit.studies"])
        .arg(&a.config)
        .arg("-o")
        .arg(&a.output);
    if let Some(s) = &a.scheduler {
        cmd.args(["--scheduler", s]);
    }
    let status = cmd.status().map_err(|e| {
        format!("cannot start {python} -m samplekit.studies (pip install samplekit[dask]): {e}")
    })?;
    if !status.success() {
        // the Python driver has printed its one-line error
        std::process::exit(status.code().unwrap_or(2));
    }
    Ok(())
}
