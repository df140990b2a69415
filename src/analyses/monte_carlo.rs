//! `type = "monte_carlo"`: time responses of the model under `samples` sample paths of one
//! random excitation (its `seed` moved to `first_seed`, `first_seed + 1`, ...), run in parallel,
//! each reduced to the RMS over the recorded window and the peak of every response channel;
//! then their statistics (docs/random.md).
//!
//! The numerics are [`whirl_core::analysis::random::monte_carlo`] (the `time_response` of
//! [`whirl_core::solver::time_response`] per seed, the model rebuilt from its config with the
//! reseeded excitation) and [`whirl_core::analysis::random::Statistics`]. Channels: each output
//! point's x and y (RMS) and radius `sqrt(x^2 + y^2)` (peak), and for a rotor whose bearings are
//! output points each bearing's load (`k delta + c delta'`; RMS per direction, peak of the
//! radial load). For a linear model the RMS of each coordinate from the response PSD of the
//! random excitation alone ([`whirl_core::analysis::random::response_psd`]) is put beside the
//! Monte Carlo estimate with its standard error, which checks one against the other.
//!
//! Outputs: `<name>.csv`, one row per seed (`seed`, `rms_x_<point>_m`, `rms_y_<point>_m`,
//! `peak_<point>_m`, `rms_fx_<bearing>_N`, `rms_fy_<bearing>_N`, `peak_f_<bearing>_N`), the
//! plot `<name>` (the empirical distribution of each point's peak with p50, p90, p99) and in
//! `summary.json` per channel the mean, standard deviation, standard error, p50, p90, p99.

use super::{AnalysisOutput, Context};
use crate::config::Config;
use crate::output::{num, Csv};
use crate::plot::{self, Figure, Legend, Marker, Panel, Series};
use serde::{Deserialize, Serialize};
use serde_json::json;
use whirl_core::analysis::random::{monte_carlo, response_psd, rms_estimate, Channel, Statistics};
use whirl_core::solver::time_response::{InitialState, TimeResponseParams};
use whirl_core::solver::Solver;
use whirl_core::{Budget, Error, Model, Result};

/// Monte Carlo over the seeds of one random excitation: samples time responses (seeds first_seed,
/// first_seed + 1, ...) in parallel, each reduced to the RMS over [output_from, t_end] and the
/// peak of every output point coordinate and bearing load; their mean, standard
/// deviation and p50/p90/p99. For a linear model the PSD RMS is put beside the estimate.
/// Writes <name>.csv (one row per seed: seed, rms_x_<point>_m, rms_y_<point>_m, peak_<point>_m,
/// rms_fx_<bearing>_N, rms_fy_<bearing>_N, peak_f_<bearing>_N) and the plot of the peaks'
/// distribution.
#[derive(Clone, Debug, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct MonteCarlo {
    /// names the output files and the summary entry
    pub name: String,
    /// index into [[excitations]] (0 is the first) of the random excitation whose seed moves
    /// (the others stay as they are)
    pub excitation: usize,
    /// number of sample paths, 2 to 10000
    pub samples: usize,
    /// the first seed; sample i has seed first_seed + i
    #[serde(default)]
    #[schemars(extend("x-default" = "0"))]
    pub first_seed: u64,
    /// end of each integration, > 0
    #[schemars(extend("x-unit" = "s"))]
    pub t_end: f64,
    /// start of the recorded (stationary) window: let the start-up transient decay first
    #[serde(default)]
    #[schemars(extend("x-unit" = "s"))]
    pub output_from: f64,
    /// output grid step of each record, > 0; resolve the highest frequency of the band
    #[schemars(extend("x-unit" = "s"))]
    pub output_step: f64,
    /// { type = "rest" } or { type = "state", q = [..], qd = [..] }
    #[serde(default)]
    #[schemars(extend("x-default" = "{ type = \"rest\" }"))]
    pub initial_state: InitialState,
    /// the integrator, an inline table with its `type` (see Solvers)
    pub solver: Box<dyn Solver>,
}

const MAX_SAMPLES: usize = 10_000;

impl MonteCarlo {
    fn params(&self) -> TimeResponseParams {
        TimeResponseParams {
            t_end: self.t_end,
            output_from: self.output_from,
            output_step: self.output_step,
            initial_state: self.initial_state.clone(),
            solver: self.solver.clone(),
            peaks: Default::default(),
            verdict: Default::default(),
            speeds_rpm: None,
            reduction: None,
        }
    }

    fn check(&self, field: &str, model: &dyn Model) -> Result<()> {
        super::random_response::random_excitation(
            model,
            self.excitation,
            &format!("{field}.excitation"),
        )?;
        if !(2..=MAX_SAMPLES).contains(&self.samples) {
            return Err(Error::invalid(
                format!("{field}.samples"),
                format!("must be 2 to {MAX_SAMPLES}, got {}", self.samples),
            ));
        }
        if self.first_seed.checked_add(self.samples as u64).is_none() {
            return Err(Error::invalid(
                format!("{field}.first_seed"),
                "first_seed + samples overflows a 64-bit seed",
            ));
        }
        if matches!(self.initial_state, InitialState::LinearSteadyState) {
            return Err(Error::invalid(
                format!("{field}.initial_state"),
                "a random excitation has no harmonic steady state: use { type = \"rest\" } and output_from",
            ));
        }
        self.params().validate_for(field, model)?;
        if self.output_from >= self.t_end {
            return Err(Error::invalid(
                format!("{field}.output_from"),
                "must be below t_end: the record is the window [output_from, t_end]",
            ));
        }
        Ok(())
    }
}

whirl_core::register_plugin!(Analysis, "monte_carlo", MonteCarlo);

/// The Monte Carlo channels: per point x, y (RMS) and the radius (peak); per bearing
/// loads fx, fy (RMS) and the radial load (peak). `(channel, unit, kind)`, kind `rms` or
/// `peak`.
fn mc_channels(model: &dyn Model) -> Vec<(Channel, &'static str, &'static str)> {
    let base = super::random_response::channels(model);
    let mut out = Vec::new();
    let mut i = 0;
    while i < base.len() {
        let (c, u) = &base[i];
        let pair = base
            .get(i + 1)
            .filter(|(d, _)| d.name[1..] == c.name[1..] && c.name.starts_with('x'))
            .or_else(|| {
                base.get(i + 1)
                    .filter(|(d, _)| d.name[2..] == c.name[2..] && c.name.starts_with("fx"))
            });
        out.push((c.clone(), *u, "rms"));
        match pair {
            Some((d, _)) => {
                out.push((d.clone(), *u, "rms"));
                let stem = if c.name.starts_with("fx") {
                    format!("f_{}", &c.name[3..])
                } else {
                    c.name[2..].to_string()
                };
                out.push((
                    Channel {
                        name: stem,
                        rows: vec![c.rows[0].clone(), d.rows[0].clone()],
                        velocity_rows: [&c.velocity_rows, &d.velocity_rows]
                            .iter()
                            .filter_map(|v| v.first().cloned())
                            .collect(),
                    },
                    u,
                    "peak",
                ));
                i += 2;
            }
            None => {
                out.push((
                    Channel {
                        name: c.name[2..].to_string(),
                        rows: c.rows.clone(),
                        velocity_rows: c.velocity_rows.clone(),
                    },
                    u,
                    "peak",
                ));
                i += 1;
            }
        }
    }
    out
}

fn column(name: &str, unit: &str, kind: &str) -> String {
    let u = match unit {
        "m" => "m",
        "rad" => "rad",
        "N" => "N",
        _ => "m",
    };
    format!("{kind}_{name}_{u}")
}

#[typetag::serde(name = "monte_carlo")]
impl super::Analysis for MonteCarlo {
    fn name(&self) -> &str {
        &self.name
    }

    fn output_files(&self, ctx: &Context) -> Vec<String> {
        super::files_of(&self.name, &[""], &[""], ctx)
    }

    fn validate(&self, field: &str, model: &dyn Model) -> Result<()> {
        self.check(field, model)
    }

    /// The records in flight (one per worker thread, each a time response's history and
    /// spectrum, [`TimeResponseParams::check_budget`]) and the per-seed table.
    fn check_budget(&self, field: &str, model: &dyn Model, budget: &Budget) -> Result<()> {
        let threads = rayon::current_num_threads().min(self.samples).max(1) as u64;
        let share = Budget {
            max_bytes: budget.max_bytes / threads,
        };
        self.params().check_budget(field, model, &share)?;
        let c = mc_channels(model).len() as u64 + 1;
        budget.check(
            &format!("{field}.samples"),
            "samples",
            self.samples as f64,
            c * (8 + whirl_core::budget::CSV_BYTES_PER_NUMBER),
        )
    }

    fn run(&self, model: &dyn Model, _ctx: &Context) -> Result<AnalysisOutput> {
        Err(Error::not_applicable(
            &self.name,
            format!(
                "monte_carlo rebuilds the model for each seed: run it from a config (the model alone is {} DOFs)",
                model.ndof()
            ),
        ))
    }

    fn run_in(&self, config: &Config, model: &dyn Model, ctx: &Context) -> Result<AnalysisOutput> {
        self.check(&self.name, model)?;
        let chans = mc_channels(model);
        let list: Vec<Channel> = chans.iter().map(|c| c.0.clone()).collect();
        let seeds: Vec<u64> = (0..self.samples as u64)
            .map(|i| self.first_seed + i)
            .collect();
        let excitations = &config.excitations;
        let index = self.excitation;
        let build = |seed: u64| -> Result<Box<dyn Model>> {
            let mut ex = excitations.clone();
            ex[index] = ex[index].with_seed(seed).ok_or_else(|| {
                Error::invalid(
                    whirl_core::excitation_field(index).to_string(),
                    "has no seed to move",
                )
            })?;
            whirl_core::build_model(config.model.as_ref(), &ex)
        };
        let threads = rayon::current_num_threads().min(self.samples).max(1) as u64;
        let share = Budget {
            max_bytes: ctx.budget.max_bytes / threads,
        };
        let results = monte_carlo(&build, &seeds, &self.params(), &list, &share)?;

        let mut out = AnalysisOutput::default();
        let mut header = vec!["seed".to_string()];
        header.extend(chans.iter().map(|(c, u, k)| column(&c.name, u, k)));
        let mut csv = Csv::new(&header);
        let mut row = Vec::with_capacity(header.len());
        let values = |k: usize| -> Vec<f64> {
            results
                .iter()
                .map(|r| {
                    if chans[k].2 == "rms" {
                        r.rms[k]
                    } else {
                        r.peak[k]
                    }
                })
                .collect()
        };
        for r in &results {
            row.clear();
            row.push(r.seed as f64);
            for (k, c) in chans.iter().enumerate() {
                row.push(if c.2 == "rms" { r.rms[k] } else { r.peak[k] });
            }
            csv.numbers(&row);
        }
        out.file(format!("{}.csv", self.name), csv.into_bytes());

        // The PSD RMS of each coordinate, for a linear model.
        let e = model.excitations()[self.excitation].as_ref();
        let psd_rms: Option<Vec<Option<f64>>> = (model.is_linear()).then(|| {
            let (lo, hi, _, _) = e.spectral_band().unwrap_or_default();
            let omega: Vec<f64> = (0..=8000)
                .map(|i| lo + (hi - lo) * i as f64 / 8000.0)
                .collect();
            let single: Vec<Channel> = chans
                .iter()
                .filter(|c| c.2 == "rms")
                .map(|c| c.0.clone())
                .collect();
            let r = response_psd(
                model,
                e,
                &super::random_response::unit_harmonic,
                &single,
                &omega,
            )
            .ok();
            let mut it = r.map(|r| r.rms.into_iter());
            chans
                .iter()
                .map(|c| {
                    if c.2 == "rms" {
                        it.as_mut().and_then(|i| i.next())
                    } else {
                        None
                    }
                })
                .collect()
        });
        let mut stats = serde_json::Map::new();
        for (k, (c, u, kind)) in chans.iter().enumerate() {
            let v = values(k);
            let s = Statistics::of(&v);
            let mut entry = json!({ "kind": kind, "unit": u, "statistics": s });
            if *kind == "rms" {
                let (est, se) = rms_estimate(&v);
                entry["rms_estimate"] = json!(est);
                entry["rms_standard_error"] = json!(se);
                if let Some(Some(p)) = psd_rms.as_ref().map(|x| x[k]) {
                    entry["rms_psd"] = json!(p);
                    if se > 0.0 {
                        entry["difference_in_standard_errors"] = json!((est - p) / se);
                    }
                }
            }
            stats.insert(column(&c.name, u, kind), entry);
        }
        out.set("channels", &stats)?;
        out.set("samples", &json!(self.samples))?;
        out.set(
            "seeds",
            &json!({ "first": self.first_seed, "last": seeds[seeds.len() - 1] }),
        )?;
        out.set("excitation_description", &json!(e.describe()))?;
        out.set(
            "record_s",
            &json!({ "from": self.output_from, "to": self.t_end, "step": self.output_step }),
        )?;
        out.notes.push(format!(
            "RMS over [{}, {}] s per seed; estimate sqrt(mean(rms^2)) with its standard error (delta method); peaks are the largest sampled |value| (output grid {} s); bearing loads are k delta + c delta'",
            num(self.output_from),
            num(self.t_end),
            num(self.output_step)
        ));
        if model.is_linear() {
            out.notes.push("rms_psd: the RMS from the response PSD of the random excitation alone (random_response), for comparison; it omits deterministic loads (unbalance)".into());
        }
        out.report.push(format!(
            "{} samples (seeds {} to {}), record {} to {} s",
            self.samples,
            self.first_seed,
            seeds[seeds.len() - 1],
            num(self.output_from),
            num(self.t_end)
        ));
        for (k, (c, u, kind)) in chans.iter().enumerate() {
            let v = values(k);
            let s = Statistics::of(&v);
            let line = if *kind == "rms" {
                let (est, se) = rms_estimate(&v);
                let psd = psd_rms
                    .as_ref()
                    .and_then(|x| x[k])
                    .map_or(String::new(), |p| format!(" (PSD: {p:.4e})"));
                format!("{} rms {est:.4e} +- {se:.2e} {u}{psd}", c.name)
            } else {
                format!(
                    "{} peak mean {:.4e}, std {:.3e}, p50 {:.4e}, p90 {:.4e}, p99 {:.4e} {u}",
                    c.name, s.mean, s.std, s.p50, s.p90, s.p99
                )
            };
            out.report.push(line);
        }
        if ctx.plots {
            let mut panels = Vec::new();
            for unit in ["m", "rad", "N"] {
                let of: Vec<usize> = (0..chans.len())
                    .filter(|k| chans[*k].2 == "peak" && chans[*k].1 == unit)
                    .collect();
                if of.is_empty() {
                    continue;
                }
                let what = if unit == "N" {
                    "bearing radial load"
                } else {
                    "peak radius (relative to the base)"
                };
                let mut p = Panel::new(
                    format!("distribution of the {what} over {} seeds", self.samples),
                    format!("peak ({unit})"),
                    "cumulative fraction of seeds",
                );
                p.legend = Legend::Outside;
                for (j, k) in of.iter().enumerate() {
                    let mut v = values(*k);
                    v.sort_by(|a, b| a.total_cmp(b));
                    let n = v.len() as f64;
                    let cdf: Vec<(f64, f64)> = v
                        .iter()
                        .enumerate()
                        .map(|(i, x)| (*x, (i as f64 + 0.5) / n))
                        .collect();
                    p.series.push(
                        Series::line(Some(chans[*k].0.name.clone()), cdf.clone(), plot::color(j))
                            .width(2),
                    );
                    let s = Statistics::of(&v);
                    let marks = vec![(s.p50, 0.5), (s.p90, 0.9), (s.p99, 0.99)];
                    p.series.push(Series::scatter(
                        (j == 0).then(|| "p50, p90, p99".to_string()),
                        marks,
                        plot::color(j),
                        Marker::Triangle,
                    ));
                }
                panels.push(p);
            }
            let fig = Figure::column(
                Some(format!(
                    "Monte Carlo \"{}\" over the seeds of excitations[{}]",
                    self.name, self.excitation
                )),
                panels,
                (1100, 400),
            );
            out.plot(&self.name, &fig)?;
        }
        Ok(out)
    }
}
