//! The `samplekit` command-line tool: an adapter over the core. It parses arguments, calls one
//! core function, writes files (atomically: temporary file + rename) and draws plots.
//! Errors print one line on stderr and exit with status 2.
//!
//! The binary (`src/main.rs`) and the Python package's `samplekit` command both call [`run`].

use crate::error::CliError;
mod analyze;
mod config;
mod demo;
mod error;
mod figure;
mod imageio;
mod input;
mod json;
mod output;
mod plot;
mod render;
mod report;
mod samples;
mod study;
mod templates;
mod theory;

use clap::{Args, Parser, Subcommand};
use samplekit::points::{self, Extensibility, GenerateRequest, PointSet};
use samplekit::Error;
use std::io::IsTerminal;
use std::path::PathBuf;

#[derive(Parser)]
#[command(
    name = "samplekit",
    version,
    about = "Sampling and reconstruction for image synthesis: sample patterns, metrics, samplers, filters"
)]
struct Cli {
    /// Worker threads, 1..=1024 (default: all cores). Results do not depend on it.
    #[arg(long, global = true)]
    threads: Option<i128>,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// The main job: an HTML report of patterns, metrics, samplers, filters and sampling theory
    Demo(demo::DemoArgs),
    /// The demo's HTML report for your own patterns, metrics, samplers, filters and scenes (TOML)
    Report(report::ReportArgs),
    /// A study: patterns × dims × sizes × seeds × integrands/metrics, locally or on Dask (TOML)
    Study(study::StudyArgs),
    /// Generate a point set: CSV to stdout, or .csv/.npy/.txt by the extension of -o
    Generate(GenerateArgs),
    /// List every pattern with its options, defaults and ranges
    Patterns,
    /// Measure a point set (a file or a generated pattern): discrepancies, distances, spectra
    Analyze(analyze::AnalyzeArgs),
    /// RMSE of integrating a test integrand against n, per pattern, with fitted slopes
    Convergence(analyze::ConvergenceArgs),
    /// A sampler's samples over an image: .npy output and a plot
    Samples(samples::SamplesArgs),
    /// List every sampler with its options
    Samplers,
    /// A tileable void-and-cluster blue-noise texture as .png or .npy
    Bluenoise(samples::BlueNoiseArgs),
    /// Render a test scene through a sampler, a filter and the film (PNG, EXR, error vs reference)
    Render(render::RenderArgs),
    /// Resize an image (.png 8/16-bit, .exr) with a reconstruction filter
    Resample(render::ResampleArgs),
    /// List every reconstruction filter with its parameters
    Filters,
    /// List every test scene with its options
    Scenes,
    /// List every metric with its options, defaults and cost
    Metrics,
    /// The instruction-set levels this CPU supports and the one in use (set by SAMPLEKIT_ISA)
    Isa,
    /// The sampling-theory lab: a signal through a shah comb, its spectrum, aliasing, reconstruction
    Theory(theory::TheoryArgs),
}

#[derive(Args)]
struct GenerateArgs {
    /// Pattern name (see `samplekit patterns`)
    pattern: String,
    /// Number of points (for poisson: the most wanted; default: the whole maximal set)
    #[arg(short = 'n', long = "n", allow_negative_numbers = true)]
    n: Option<i128>,
    /// Dimension
    #[arg(
        short = 'd',
        long = "d",
        default_value_t = 2,
        allow_negative_numbers = true
    )]
    d: i64,
    /// Seed of the randomization
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Randomization kind: none, shift, lms, permute, owen, owen-exact (by pattern)
    #[arg(long)]
    scramble: Option<String>,
    /// Pattern option as key=value (repeatable), e.g. --opt bits=64 --opt strata=4,8
    #[arg(long = "opt", value_name = "KEY=VALUE")]
    opts: Vec<String>,
    /// Index of the first point (sequences only)
    #[arg(long, default_value_t = 0)]
    start: u64,
    /// Output file: .csv, .npy or .txt
    #[arg(short = 'o', long)]
    output: Option<PathBuf>,
    /// Draw a scatter plot of two coordinates to this PNG
    #[arg(long)]
    plot: Option<PathBuf>,
    /// The two coordinates to plot, e.g. 0,1
    #[arg(long, default_value = "0,1")]
    axes: String,
    /// Largest output allowed, in bytes (suffixes K, M, G; default: half of the memory this
    /// process may use)
    #[arg(long)]
    memory_limit: Option<String>,
}

/// Runs the command line `args` (the program name first, as `std::env::args_os` gives it) and
/// returns the exit status: 0 on success, 2 for an error (printed as one line on stderr), 130
/// when interrupted. It owns the process while it runs: it installs the Ctrl-C handler (which
/// exits) and, with `--threads`, builds rayon's global pool. (Its length is the one match
/// over the subcommands, one arm each, kept together so every command is seen in one place.)
pub fn run<I, T>(args: I) -> u8
where
    I: IntoIterator<Item = T>,
    T: Into<std::ffi::OsString> + Clone,
{
    let cli = match parse_args(args) {
        Ok(c) => c,
        Err(e) => {
            use clap::error::ErrorKind;
            if matches!(
                e.kind(),
                ErrorKind::DisplayHelp
                    | ErrorKind::DisplayVersion
                    | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
            ) {
                let _ = e.print();
                return 0;
            }
            eprintln!("samplekit: {}", one_line(&e));
            return 2;
        }
    };
    // Ctrl-C, SIGTERM, SIGHUP: remove the temporary files of the writes in progress (a report's
    // staging directory too), then exit with 130 as a shell would.
    let _ = ctrlc::set_handler(|| {
        INTERRUPTED.store(true, std::sync::atomic::Ordering::SeqCst);
        samplekit::files::remove_in_flight();
        eprintln!("samplekit: interrupted");
        std::process::exit(130);
    });
    if let Some(t) = cli.threads {
        let built = samplekit::check_threads("--threads", t)
            .map_err(|e| e.to_string())
            .and_then(|t| {
                rayon::ThreadPoolBuilder::new()
                    .num_threads(t)
                    .build_global()
                    .map_err(|e| format!("cannot start {t} threads: {e}"))
            });
        if let Err(e) = built {
            eprintln!("samplekit: {e}");
            return 2;
        }
    }
    if let Err(e) = samplekit::simd::isa() {
        eprintln!("samplekit: {e}");
        return 2;
    }
    let result = match cli.command {
        Command::Isa => {
            let names: Vec<&str> = samplekit::simd::available()
                .iter()
                .map(|l| l.name())
                .collect();
            // isa() was checked above
            let used = samplekit::simd::isa()
                .map(|l| l.name())
                .unwrap_or("portable");
            say(&format!("in use: {used}\navailable: {}\n", names.join(" ")));
            Ok(())
        }
        Command::Demo(a) => demo::demo(a),
        Command::Report(a) => report::report(a),
        Command::Study(a) => study::study(a),
        Command::Generate(a) => generate(a),
        Command::Patterns => {
            say(&list_patterns());
            Ok(())
        }
        Command::Analyze(a) => analyze::analyze(a),
        Command::Convergence(a) => analyze::convergence(a),
        Command::Samples(a) => samples::samples(a),
        Command::Samplers => {
            say(&list_samplers());
            Ok(())
        }
        Command::Bluenoise(a) => samples::bluenoise(a),
        Command::Render(a) => render::render(a),
        Command::Theory(a) => theory::theory(a),
        Command::Resample(a) => render::resample(a),
        Command::Filters => {
            let items = samplekit::filter::filters()
                .iter()
                .map(|f| (f.name, f.summary, f.options));
            say(&listing("--filter-opt ", items));
            Ok(())
        }
        Command::Scenes => {
            let items = samplekit::scene::listing();
            say(&listing("--scene-opt ", items));
            Ok(())
        }
        Command::Metrics => {
            say(&list_metrics());
            Ok(())
        }
    };
    match result {
        // a write that failed because the interrupt handler removed its temporary file: the
        // handler is exiting with 130
        _ if INTERRUPTED.load(std::sync::atomic::Ordering::SeqCst) => loop {
            std::thread::park();
        },
        Ok(()) => 0,
        Err(msg) => {
            eprintln!("samplekit: {msg}");
            2
        }
    }
}

/// Set by the Ctrl-C handler before it removes the temporary files and exits.
static INTERRUPTED: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// clap's error as one line: its first line, with the suggestion for a misspelt flag,
/// subcommand or value, and a range message for a negative number given to an unsigned option.
fn one_line(e: &clap::Error) -> String {
    use clap::error::{ContextKind, ContextValue, ErrorKind};
    let text = e.to_string();
    let first = text
        .lines()
        .next()
        .unwrap_or("invalid arguments")
        .trim_start_matches("error: ")
        .to_string();
    let context = |kind| match e.get(kind) {
        Some(ContextValue::String(s)) => Some(s.clone()),
        Some(ContextValue::Strings(v)) => v.first().cloned(),
        _ => None,
    };
    if e.kind() == ErrorKind::ValueValidation {
        if let (Some(arg), Some(value)) = (
            context(ContextKind::InvalidArg),
            context(ContextKind::InvalidValue),
        ) {
            let flag = arg.split_whitespace().next().unwrap_or(&arg).to_string();
            let negative = value.starts_with('-') && value[1..].chars().all(|c| c.is_ascii_digit());
            return if negative {
                format!("{flag} = {value} is out of range: at least 0")
            } else {
                // every value this CLI parses with clap is a number
                format!("{flag} = {value} is not valid: not a number of the expected kind")
            };
        }
    }
    if e.kind() == ErrorKind::MissingRequiredArgument {
        if let Some(ContextValue::Strings(missing)) = e.get(ContextKind::InvalidArg) {
            return format!("{}: {}", first.trim_end_matches(':'), missing.join(", "));
        }
    }
    for kind in [
        ContextKind::SuggestedArg,
        ContextKind::SuggestedSubcommand,
        ContextKind::SuggestedValue,
    ] {
        if let Some(s) = context(kind) {
            return format!("{first}; did you mean '{s}'?");
        }
    }
    first
}

/// Parses the command line. Every option that takes a value accepts a negative number as that
/// value (`--seed -1`), so the range check that follows can name it; clap's own message for a
/// misspelt flag keeps its suggestion.
fn parse_args<I, T>(args: I) -> Result<Cli, clap::Error>
where
    I: IntoIterator<Item = T>,
    T: Into<std::ffi::OsString> + Clone,
{
    use clap::{CommandFactory, FromArgMatches};
    fn negatives(cmd: clap::Command) -> clap::Command {
        cmd.mut_args(|a| {
            if !a.get_action().takes_values() || a.is_positional() {
                a
            } else if matches!(a.get_id().as_str(), "size" | "resolution" | "pixel") {
                // pairs such as -4x4 are not numbers: taken as values, their message names them
                a.allow_hyphen_values(true)
            } else {
                a.allow_negative_numbers(true)
            }
        })
        .mut_subcommands(negatives)
    }
    let matches = negatives(Cli::command()).try_get_matches_from(args)?;
    Cli::from_arg_matches(&matches)
}

/// Prints to stdout; a closed pipe (`| head`) ends the output quietly.
pub fn say(text: &str) {
    use std::io::Write;
    let _ = std::io::stdout().lock().write_all(text.as_bytes());
}

/// Every sampler: kind, summary and options.
fn list_samplers() -> String {
    let mut text = String::new();
    for s in samplekit::sampler::samplers() {
        let kind = if s.global { "global" } else { "pixel" };
        let p2 = if s.power_of_two {
            ", spp a power of two"
        } else {
            ""
        };
        text += &format!("{}  ({kind}{p2})\n    {}\n", s.name, s.summary);
        text += &list_options("--opt ", s.options);
        text.push('\n');
    }
    text
}

/// Every metric: summary, cost and options.
fn list_metrics() -> String {
    let mut text = String::new();
    for m in samplekit::metrics::registry::metrics() {
        text += &format!("{}\n    {}\n    cost: {}\n", m.name, m.summary, m.cost);
        text += &list_options(&format!("--metric-opt {}.", m.name), m.options);
        text.push('\n');
    }
    text
}

fn list_patterns() -> String {
    let mut s = String::new();
    for p in points::patterns() {
        let kind = if p.extensibility == Extensibility::Sequence {
            "sequence"
        } else {
            "set"
        };
        s += &format!(
            "{}  ({kind}, d <= {})\n    {}\n    counts: {}\n",
            p.name, p.max_dim, p.summary, p.counts
        );
        s += &list_options("--opt ", p.options);
        s.push('\n');
    }
    s
}

/// Name, summary and one line per option of each item.
fn listing<'a>(
    flag: &str,
    items: impl Iterator<Item = (&'a str, &'a str, &'a [samplekit::OptionSpec])>,
) -> String {
    let mut text = String::new();
    for (name, summary, options) in items {
        text += &format!("{name}\n    {summary}\n");
        text += &list_options(flag, options);
        text.push('\n');
    }
    text
}

/// One line per option: flag, type, default, range, help.
fn list_options(flag: &str, options: &[samplekit::OptionSpec]) -> String {
    let mut s = String::new();
    for o in options {
        let def = if o.default.is_empty() {
            "unset"
        } else {
            o.default
        };
        s += &format!(
            "    {flag}{}=<{}>  default {def}; {}; {}\n",
            o.name,
            o.kind.describe(),
            o.range,
            o.help
        );
    }
    s
}

/// `--max-seconds`: a number of seconds > 0.
pub fn check_max_seconds(max: f64) -> Result<(), CliError> {
    if max.is_nan() || max <= 0.0 {
        return Err(Error::range("--max-seconds", max, "> 0").into());
    }
    Ok(())
}

/// Refuses work whose estimate (`seconds`, on one core) exceeds `--max-seconds`, naming
/// `what` and both numbers.
pub fn within_max_seconds(what: &str, seconds: f64, max: f64) -> Result<(), CliError> {
    if seconds > max {
        return Err(format!(
            "{what} is estimated at {seconds:.3e} s of work on one core, more than --max-seconds = {max}; raise --max-seconds to run it"
        )
        .into());
    }
    Ok(())
}

/// `--memory-limit`'s bytes, or the core's default (half of the memory this process may use).
pub fn memory_limit(arg: &Option<String>) -> Result<u64, CliError> {
    arg.as_deref()
        .map_or(Ok(points::default_memory_limit()), parse_bytes)
}

pub fn parse_bytes(text: &str) -> Result<u64, CliError> {
    let t = text.trim();
    let (num, mul) = match t.chars().last().map(|c| c.to_ascii_uppercase()) {
        Some('K') => (&t[..t.len() - 1], 1u64 << 10),
        Some('M') => (&t[..t.len() - 1], 1 << 20),
        Some('G') => (&t[..t.len() - 1], 1 << 30),
        _ => (t, 1),
    };
    num.trim()
        .parse::<u64>()
        .ok()
        .and_then(|v| v.checked_mul(mul))
        .ok_or_else(|| format!("--memory-limit = {text} is not a byte count (an integer with an optional K, M or G suffix)").into())
}

/// A Poisson disk set, with a spinner on a terminal once the run has taken a second: the gap
/// filling's level, its live cells and the points so far (a line per level instead when
/// `forced` and stderr is not a terminal).
fn poisson_with_progress(req: &GenerateRequest, forced: bool) -> samplekit::Result<PointSet> {
    use std::sync::atomic::{AtomicBool, Ordering};
    let terminal = std::io::stderr().is_terminal();
    let start = std::time::Instant::now();
    let pb = indicatif::ProgressBar::hidden();
    let on = AtomicBool::new(false);
    let set = points::poisson_disk::run_progress(req, &samplekit::cancel::NEVER, &|p| {
        let text = format!(
            "poisson disk, d = {}: filling gaps, level {} ({} cells left), {} points",
            req.d, p.level, p.live_cells, p.points
        );
        if !terminal {
            if forced {
                eprintln!("samplekit: {text}");
            }
            return;
        }
        if !on.load(Ordering::Relaxed) && (forced || start.elapsed().as_secs_f64() >= 1.0) {
            on.store(true, Ordering::Relaxed);
            pb.set_draw_target(indicatif::ProgressDrawTarget::stderr());
            pb.enable_steady_tick(std::time::Duration::from_millis(100));
        }
        pb.set_message(text);
    });
    pb.finish_and_clear();
    set
}

fn generate(a: GenerateArgs) -> Result<(), CliError> {
    let info = points::pattern(&a.pattern)?;
    let d = usize::try_from(a.d)
        .map_err(|_| Error::range("d", a.d, format!("1..={}", info.max_dim)).to_string())?;
    let n: u64 = match a.n {
        Some(v) if v < 0 || v > u64::MAX as i128 => {
            return Err(Error::range("n", v, "0..=2^64-1").into());
        }
        Some(v) => v as u64,
        None if info.name == "poisson" => u64::MAX,
        None => return Err("-n N is required for this pattern".into()),
    };
    let options = analyze::pattern_options(info, &a.scramble, &a.opts)?;
    let axes: Vec<usize> = a
        .axes
        .split(',')
        .map(|t| t.trim().parse::<usize>())
        .collect::<Result<_, _>>()
        .map_err(|_| format!("--axes = {} is not two coordinates such as 0,1", a.axes))?;
    if a.plot.is_some() && (axes.len() != 2 || axes.iter().any(|&x| x >= d)) {
        return Err(format!("--axes = {} must name two coordinates in 0..{d}", a.axes).into());
    }
    if let Some(path) = &a.output {
        output::format_of(path)?;
    }
    if let Some(path) = &a.plot {
        if path
            .extension()
            .and_then(|e| e.to_str())
            .map(|e| e.to_ascii_lowercase())
            != Some("png".into())
        {
            return Err(format!("--plot {} must end in .png", path.display()).into());
        }
    }
    let req = GenerateRequest {
        pattern: info.name.to_string(),
        n,
        d,
        seed: a.seed,
        start: a.start,
        options,
        memory_limit: memory_limit(&a.memory_limit)?,
    };
    // SAMPLEKIT_PROGRESS=always forces the progress display (used by the tests).
    let forced = std::env::var("SAMPLEKIT_PROGRESS").is_ok_and(|v| v == "always");
    let set = if info.name == "poisson" {
        poisson_with_progress(&req, forced)
    } else {
        let big =
            forced || (std::io::stderr().is_terminal() && (n as u128) * (d as u128) > 1 << 22);
        let blocked = info.extensibility == Extensibility::Sequence && info.name != "pmj02";
        let pb = big.then(|| {
            if blocked {
                indicatif::ProgressBar::new(n)
            } else {
                let pb = indicatif::ProgressBar::new_spinner();
                pb.set_message(format!("generating {} points of {}", n, info.name));
                pb.enable_steady_tick(std::time::Duration::from_millis(100));
                pb
            }
        });
        let set = points::generate_with(&req, &samplekit::cancel::NEVER, &|done| {
            if let Some(pb) = &pb {
                pb.set_position(done);
            }
        });
        if let Some(pb) = pb {
            pb.finish_and_clear();
        }
        set
    };
    let set = set?;
    if info.name == "sobol" && n > 0 && !n.is_power_of_two() {
        eprintln!("samplekit: warning: the balance properties of Sobol' points require n to be a power of 2 (n = {n})");
    }
    match &a.output {
        Some(path) => output::write(path, &set)?,
        None if a.plot.is_none() => output::write_stdout(&set)?,
        None => {}
    }
    if let Some(path) = &a.plot {
        let title = format!(
            "{} (n = {}, d = {}, seed = {})",
            info.name, set.n, set.d, a.seed
        );
        plot::scatter(path, &set, axes[0], axes[1], &title)?;
    }
    Ok(())
}
