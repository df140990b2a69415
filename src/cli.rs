//! The `whirl` command line, public so that a plugin crate's binary is whirl's with its plugins
//! in it:
//!
//! ```ignore
//! use my_plugins as _; // links the crate, and with it its typetag and schema registrations
//!
//! fn main() -> std::process::ExitCode {
//!     whirl::cli::main()
//! }
//! ```
//!
//! ## Linking a plugin crate
//!
//! Plugins register at link time (`typetag` and [`whirl_core::register_plugin!`] go through
//! the `inventory` crate: one static per plugin, collected when the program starts). rustc links
//! a dependency only when the binary's code names it: a plugin crate that is only listed in
//! `Cargo.toml` is left out, and with it its plugins (`unknown type "jeffcott"; registered:
//! rigid_rotor`). `use my_plugins as _;` names it, so rustc links it, and rustc keeps every
//! registration static of a linked crate (they are `#[used]`). Checked on Linux with the default
//! linker, release and debug, with and without fat LTO and 16 codegen units: without the line
//! the registry is empty, with it (or with a call such as `my_plugins::link()`) it is complete.
//! whirl's own crates are named by `whirl` itself.
//!
//! Commands:
//!
//! - `whirl` (no arguments): reproduce the paper's Tables 2 and 3, print them beside the printed
//!   values, write them (and the Campbell diagram) to `./whirl-out`.
//! - `whirl run CONFIG.toml [--out DIR]`: run every analysis of a config.
//! - `whirl run CONFIG.toml --report`: the same, and `report.html` (one self-contained HTML
//!   report of the run, [`crate::report`]) with the other files.
//! - `whirl report OUT_DIR [--output FILE]`: the HTML report of a finished run.
//! - `whirl check CONFIG.toml`: parse and validate a config without running it.
//! - `whirl crosscheck CONFIG.toml [--out DIR]`: only the rapier cross-check of a config's model.
//! - `whirl plugins [--markdown]`: list every plugin type and its fields.
//! - `whirl schema`: the JSON Schema of a config file (for editors such as Taplo).
//!
//! `--max-output-mb MB` (any command, default 2000): the memory and output one analysis may
//! take; a config whose estimated sizes exceed it is refused before it runs.
//!
//! Errors are one line on stderr (`error: ...`) and exit code 1; usage errors exit with 2.
//! A run with an incomplete analysis (a continuation stopped by `max_points`) writes its files
//! (`summary.json` says `"complete": false`), prints one `error:` line per such analysis and
//! exits with 3, unless `--allow-incomplete` is given. SIGINT and SIGTERM remove the output not
//! yet committed and exit with 130 and 143.

use crate::analyses::Context;
use clap::{Parser, Subcommand};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "whirl",
    version,
    about = "Rotor dynamics from a TOML config. Without a command: reproduce the paper's Tables 2 and 3."
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
    /// Output directory of the built-in reproduction (no command).
    #[arg(long, value_name = "DIR", default_value = "whirl-out")]
    out: PathBuf,
    /// Largest in-memory result and output of one analysis (MB): a config whose estimated
    /// samples, points or continuation would take more is refused before it runs.
    #[arg(long, global = true, value_name = "MB", default_value_t = whirl_core::budget::DEFAULT_MAX_OUTPUT_MB)]
    max_output_mb: u64,
}

#[derive(Subcommand)]
enum Command {
    /// Run every analysis in CONFIG; write <name>.csv, plots and summary.json into DIR.
    Run {
        /// The config file (TOML).
        config: PathBuf,
        /// Output directory (created if missing; see the README on what a run guarantees there).
        #[arg(long, value_name = "DIR", default_value = "whirl-out")]
        out: PathBuf,
        /// Skip the SVG and PNG plots.
        #[arg(long)]
        no_plots: bool,
        /// Exit 0 even when an analysis is incomplete (a continuation stopped by max_points);
        /// without it such a run still writes its files but exits with 3.
        #[arg(long)]
        allow_incomplete: bool,
        /// Report vibration amplitudes peak to peak (twice zero-to-peak) where an analysis
        /// offers it (unbalance_response: columns `..._pkpk_m`).
        #[arg(long)]
        peak_to_peak: bool,
        /// Also write report.html, one self-contained HTML report of the run (docs/report.md),
        /// committed with the other files.
        #[arg(long)]
        report: bool,
    },
    /// Write the HTML report of the run in OUT_DIR (its summary.json and plots) to
    /// OUT_DIR/report.html: one self-contained file (docs/report.md).
    Report {
        /// An output directory of `whirl run`.
        out_dir: PathBuf,
        /// Write the report here instead (its links to the run's files are relative to it).
        #[arg(long, value_name = "FILE")]
        output: Option<PathBuf>,
    },
    /// Parse and validate CONFIG (model, excitations, every analysis) without running it.
    Check {
        /// The config file (TOML).
        config: PathBuf,
    },
    /// Cross-check the config's model against a rapier rigid-body simulation (its
    /// rapier_crosscheck table if present, else the defaults) and print the table.
    Crosscheck {
        /// The config file (TOML).
        config: PathBuf,
        /// Output directory.
        #[arg(long, value_name = "DIR", default_value = "whirl-out")]
        out: PathBuf,
        /// Skip the SVG and PNG plots.
        #[arg(long)]
        no_plots: bool,
    },
    /// List every registered model, bearing law, excitation, solver and analysis with its fields.
    Plugins {
        /// Print the field tables as Markdown (as in docs/config-reference.md).
        #[arg(long)]
        markdown: bool,
    },
    /// Print the JSON Schema (draft-07) of a config file: every registered plugin and its
    /// fields, for editors (Taplo, Even Better TOML) to complete and check configs.
    Schema,
    /// Reproduce the paper's Tables 2 and 3 (what `whirl` without a command does).
    Tables {
        /// Output directory.
        #[arg(long, value_name = "DIR", default_value = "whirl-out")]
        out: PathBuf,
    },
}

/// Writes to stdout. A closed stdout (`whirl plugins | head`) ends the printing quietly: the
/// run's files are already committed, and `println!` would panic on the broken pipe. Any other
/// write error is reported once on stderr.
fn say(text: std::fmt::Arguments<'_>) {
    use std::io::Write;
    use std::sync::atomic::{AtomicBool, Ordering};
    static CLOSED: AtomicBool = AtomicBool::new(false);
    if CLOSED.load(Ordering::Relaxed) {
        return;
    }
    let mut out = std::io::stdout().lock();
    if let Err(e) = out.write_fmt(text).and_then(|()| out.flush()) {
        CLOSED.store(true, Ordering::Relaxed);
        if e.kind() != std::io::ErrorKind::BrokenPipe {
            eprintln!("warning: cannot write to stdout: {e}");
        }
    }
}

/// Exit code of a run that wrote its files with an analysis incomplete.
const EXIT_INCOMPLETE: u8 = 3;

/// The `whirl` command: parses the arguments, runs the command, prints and returns its exit
/// code. A plugin crate's binary calls it from its own `main` (see the module doc).
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    if let Err(e) = crate::output::remove_uncommitted_on_signal() {
        eprintln!("error: cannot install the SIGINT/SIGTERM handler: {e}");
        return ExitCode::FAILURE;
    }
    let mut incomplete = false;
    let budget = whirl_core::Budget::from_mb(cli.max_output_mb);
    let context = |plots: bool| Context {
        progress: true,
        plots,
        budget,
        peak_to_peak: false,
    };
    let result = match cli.command {
        None => tables(&cli.out, &context(true)),
        Some(Command::Tables { out }) => tables(&out, &context(true)),
        Some(Command::Run {
            config,
            out,
            no_plots,
            allow_incomplete,
            peak_to_peak,
            report,
        }) => run(
            &config,
            &out,
            &Context {
                peak_to_peak,
                ..context(!no_plots)
            },
            report,
        )
        .map(|report| {
            for l in &report.incomplete {
                let l = l.split_whitespace().collect::<Vec<_>>().join(" ");
                if allow_incomplete {
                    eprintln!("warning: {l} (allowed by --allow-incomplete)");
                } else {
                    eprintln!(
                        "error: {l}; the files are written (summary.json says \"complete\": false); pass --allow-incomplete to accept it"
                    );
                    incomplete = true;
                }
            }
        }),
        Some(Command::Report { out_dir, output }) => {
            crate::report::report_dir(&out_dir, output.as_deref())
                .map(|p| say(format_args!("wrote {}\n", p.display())))
        }
        Some(Command::Check { config }) => {
            crate::run::check_file(&config, &budget).map(|l| say(format_args!("{l}\n")))
        }
        Some(Command::Crosscheck {
            config,
            out,
            no_plots,
        }) => crate::run::crosscheck_file(&config, &out, &context(!no_plots))
            .map(|r| print_report(&r, &out)),
        Some(Command::Plugins { markdown }) => {
            if markdown {
                say(format_args!("{}", crate::plugins::markdown()));
            } else {
                say(format_args!("{}", crate::plugins::listing()));
            }
            Ok(())
        }
        Some(Command::Schema) => {
            say(format_args!("{}", crate::plugins::schema_text()));
            Ok(())
        }
    };
    match result {
        Ok(()) if incomplete => ExitCode::from(EXIT_INCOMPLETE),
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            let msg = e
                .to_string()
                .split_whitespace()
                .collect::<Vec<_>>()
                .join(" ");
            eprintln!("error: {msg}");
            ExitCode::FAILURE
        }
    }
}

fn run(
    config: &Path,
    out: &Path,
    ctx: &Context,
    html_report: bool,
) -> whirl_core::Result<crate::RunReport> {
    let report = crate::run::run_file_with(config, out, ctx, html_report)?;
    print_report(&report, out);
    Ok(report)
}

fn print_report(report: &crate::RunReport, out: &Path) {
    for l in &report.lines {
        say(format_args!("{l}\n"));
    }
    for w in &report.warnings {
        eprintln!("warning: {w}");
    }
    say(format_args!(
        "wrote {} files to {}: {}\n",
        report.written.len(),
        out.display(),
        report
            .files
            .iter()
            .map(|f| f.name.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    ));
}

fn tables(out: &Path, ctx: &Context) -> whirl_core::Result<()> {
    let mut r = crate::reproduce::reproduce(ctx)?;
    crate::run::write(&mut r.report, out)?;
    say(format_args!("{}", r.text));
    say(format_args!(
        "\nwrote {} to {} (the Campbell diagram: {}/campbell.png)\n",
        r.report
            .files
            .iter()
            .map(|f| f.name.as_str())
            .collect::<Vec<_>>()
            .join(", "),
        out.display(),
        out.display()
    ));
    Ok(())
}
