//! The `whirl` command.
//!
//! - `whirl` (no arguments): reproduce the paper's Tables 2 and 3, print them beside the printed
//!   values, write them (and the Campbell diagram) to `./whirl-out`.
//! - `whirl run CONFIG.toml [--out DIR]`: run every analysis of a config.
//! - `whirl check CONFIG.toml`: parse and validate a config without running it.
//! - `whirl crosscheck CONFIG.toml [--out DIR]`: only the rapier cross-check of a config's model.
//! - `whirl plugins [--markdown]`: list every plugin type and its fields.
//!
//! Errors are one line on stderr (`error: ...`) and exit code 1; usage errors exit with 2.

use clap::{Parser, Subcommand};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use whirl::analyses::Context;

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
}

#[derive(Subcommand)]
enum Command {
    /// Run every analysis in CONFIG; write <name>.csv, plots and summary.json into DIR.
    Run {
        /// The config file (TOML).
        config: PathBuf,
        /// Output directory (created if missing; existing files of the same name are replaced).
        #[arg(long, value_name = "DIR", default_value = "whirl-out")]
        out: PathBuf,
        /// Skip the SVG and PNG plots.
        #[arg(long)]
        no_plots: bool,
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
    /// Reproduce the paper's Tables 2 and 3 (what `whirl` without a command does).
    Tables {
        /// Output directory.
        #[arg(long, value_name = "DIR", default_value = "whirl-out")]
        out: PathBuf,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        None => tables(&cli.out),
        Some(Command::Tables { out }) => tables(&out),
        Some(Command::Run {
            config,
            out,
            no_plots,
        }) => run(&config, &out, !no_plots),
        Some(Command::Check { config }) => whirl::run::check_file(&config).map(|l| println!("{l}")),
        Some(Command::Crosscheck {
            config,
            out,
            no_plots,
        }) => whirl::run::crosscheck_file(&config, &out, &context(!no_plots))
            .map(|r| print_report(&r, &out)),
        Some(Command::Plugins { markdown }) => {
            if markdown {
                print!("{}", whirl::plugins::markdown());
            } else {
                print!("{}", whirl::plugins::listing());
            }
            Ok(())
        }
    };
    match result {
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

fn context(plots: bool) -> Context {
    Context {
        progress: true,
        plots,
    }
}

fn run(config: &Path, out: &Path, plots: bool) -> whirl_core::Result<()> {
    let report = whirl::run_file(config, out, &context(plots))?;
    print_report(&report, out);
    Ok(())
}

fn print_report(report: &whirl::RunReport, out: &Path) {
    for l in &report.lines {
        println!("{l}");
    }
    for w in &report.warnings {
        eprintln!("warning: {w}");
    }
    println!(
        "wrote {} files to {}: {}",
        report.written.len(),
        out.display(),
        report
            .files
            .iter()
            .map(|f| f.name.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    );
}

fn tables(out: &Path) -> whirl_core::Result<()> {
    let mut r = whirl::reproduce::reproduce(&context(true))?;
    whirl::run::write(&mut r.report, out)?;
    print!("{}", r.text);
    println!(
        "\nwrote {} to {} (the Campbell diagram: {}/campbell.png)",
        r.report
            .files
            .iter()
            .map(|f| f.name.as_str())
            .collect::<Vec<_>>()
            .join(", "),
        out.display(),
        out.display()
    );
    Ok(())
}
