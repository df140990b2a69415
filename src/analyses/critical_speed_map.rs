//! `type = "critical_speed_map"`: the undamped critical speed map, synchronous forward critical
//! speeds against a bearing stiffness, log-log, with the bearings' own stiffness overlaid.
//!
//! For each stiffness `k` (log-spaced over `stiffness_n_per_m`) the rotor with every bearing
//! replaced by an isotropic undamped spring `k` ([`whirl_core::Rotor::with_isotropic_bearings`])
//! gives its synchronous critical speeds directly from `K u = Omega^2 (M - i G1) u`
//! ([`whirl_core::analysis::critical_map`]); the forward ones are the map's curves (unbalance
//! excites forward synchronous whirl), the backward ones are counted in `summary.json`. The
//! bearings' direct stiffnesses ([`whirl_core::Rotor::bearing_coefficients`], `k_xx` and `k_yy`,
//! evaluated at each plotted speed) are drawn over it: where a bearing line crosses a curve is
//! roughly where that critical speed of the real rotor lies.
//!
//! Outputs: `<name>.csv` with `bearing_stiffness_n_per_m, critical_1_rpm..critical_N_rpm`
//! (forward, ascending; empty where a stiffness has fewer); `<name>.svg`/`.png`.

use super::{AnalysisOutput, Context};
use crate::output::{num, Csv};
use crate::plot::{self, Figure, Legend, Panel, Series};
use serde::{Deserialize, Serialize};
use serde_json::json;
use whirl_core::analysis::campbell::Whirl;
use whirl_core::analysis::critical_map::synchronous_critical_speeds;
use whirl_core::{units, Error, Model, Result};

/// Undamped critical speed map: forward synchronous critical speeds against an isotropic bearing
/// stiffness (log-log), the bearings' actual stiffness overlaid. Writes <name>.csv
/// (bearing_stiffness_n_per_m, critical_1_rpm..critical_N_rpm) and the map.
#[derive(Clone, Debug, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct CriticalSpeedMap {
    /// names the output files and the summary entry
    pub name: String,
    /// [k_min, k_max], the bearing stiffness range, 0 < k_min < k_max
    #[schemars(extend("x-unit" = "N/m"))]
    pub stiffness_n_per_m: [f64; 2],
    /// number of stiffness values, log-spaced (2 to 10000)
    #[serde(default = "default_points")]
    #[schemars(extend("x-default" = 60))]
    pub points: usize,
    /// the number of forward critical speeds reported per stiffness, lowest first (1 to 20)
    #[serde(default = "default_modes")]
    #[schemars(extend("x-default" = 4))]
    pub modes: usize,
}

fn default_points() -> usize {
    60
}

fn default_modes() -> usize {
    4
}

impl CriticalSpeedMap {
    fn stiffnesses(&self) -> Vec<f64> {
        let [a, b] = self.stiffness_n_per_m;
        let n = self.points.max(2);
        (0..n)
            .map(|i| a * (b / a).powf(i as f64 / (n - 1) as f64))
            .collect()
    }
}

/// The forward and backward synchronous critical speeds (rpm, ascending) of `model` with its
/// bearings replaced by isotropic springs `k`.
fn criticals_at(model: &dyn Model, k: f64) -> Result<(Vec<f64>, Vec<f64>)> {
    let field = "stiffness_n_per_m";
    let m = model
        .rotor()
        .and_then(|r| r.with_isotropic_bearings(k))
        .ok_or_else(|| {
            Error::not_applicable(
                field,
                "this model cannot replace its bearings by isotropic springs",
            )
        })?;
    let crit = synchronous_critical_speeds(m.as_ref())?;
    let rpm = |w: Whirl| -> Vec<f64> {
        crit.iter()
            .filter(|c| c.whirl == w)
            .map(|c| units::rad_s_to_rpm(c.speed))
            .collect()
    };
    Ok((rpm(Whirl::Forward), rpm(Whirl::Backward)))
}

whirl_core::register_plugin!(Analysis, "critical_speed_map", CriticalSpeedMap);

#[typetag::serde(name = "critical_speed_map")]
impl super::Analysis for CriticalSpeedMap {
    fn name(&self) -> &str {
        &self.name
    }

    fn output_files(&self, ctx: &Context) -> Vec<String> {
        super::files_of(&self.name, &[""], &[""], ctx)
    }

    /// A rotor that can take isotropic bearings; the range and counts.
    fn validate(&self, field: &str, model: &dyn Model) -> Result<()> {
        let f = format!("{field}.stiffness_n_per_m");
        let [a, b] = self.stiffness_n_per_m;
        whirl_core::error::require_finite(&f, &[a, b])?;
        if !(a > 0.0 && b > a) {
            return Err(Error::invalid(
                f,
                format!("[{a}, {b}]: give [k_min, k_max] with 0 < k_min < k_max"),
            ));
        }
        if !(2..=10_000).contains(&self.points) {
            return Err(Error::invalid(
                format!("{field}.points"),
                format!("{}: give 2 to 10000", self.points),
            ));
        }
        if !(1..=20).contains(&self.modes) {
            return Err(Error::invalid(
                format!("{field}.modes"),
                format!("{}: give 1 to 20", self.modes),
            ));
        }
        let Some(rotor) = model.rotor() else {
            return Err(Error::not_applicable(
                field,
                "a critical speed map needs a rotor model; this model does not spin",
            ));
        };
        if rotor.with_isotropic_bearings(a).is_none() {
            return Err(Error::not_applicable(
                field,
                "this rotor model cannot replace its bearings by isotropic springs (Rotor::with_isotropic_bearings)",
            ));
        }
        Ok(())
    }

    /// Per stiffness, `modes` numbers in the CSV and a plot point each.
    fn check_budget(
        &self,
        field: &str,
        _model: &dyn Model,
        budget: &whirl_core::Budget,
    ) -> Result<()> {
        budget.check(
            &format!("{field}.points"),
            "stiffness values",
            self.points as f64,
            (self.modes as u64 + 1) * (whirl_core::budget::CSV_BYTES_PER_NUMBER + 64),
        )
    }

    fn run(&self, model: &dyn Model, ctx: &Context) -> Result<AnalysisOutput> {
        let ks = self.stiffnesses();
        let n = self.modes;
        let mut table = Vec::with_capacity(ks.len());
        let mut backward_counts = Vec::with_capacity(ks.len());
        for &k in &ks {
            let (fwd, bwd) = criticals_at(model, k)?;
            table.push(fwd.into_iter().take(n).collect::<Vec<f64>>());
            backward_counts.push(bwd.len());
        }
        let mut out = AnalysisOutput::default();
        let mut header = vec!["bearing_stiffness_n_per_m".to_string()];
        header.extend((1..=n).map(|i| format!("critical_{i}_rpm")));
        let mut csv = Csv::new(&header);
        for (k, row) in ks.iter().zip(&table) {
            let mut r = vec![num(*k)];
            r.extend((0..n).map(|i| row.get(i).map_or(String::new(), |v| num(*v))));
            csv.row(r);
        }
        out.file(format!("{}.csv", self.name), csv.into_bytes());

        // The bearings' own stiffnesses, and the map's critical speeds at each of them.
        let rotor = model.rotor().expect("validated: a rotor");
        let bearings = rotor.bearing_coefficients();
        let mut bearing_json = Vec::new();
        for b in &bearings {
            let mut e =
                json!({ "name": b.name, "k_xx_n_per_m": b.k_xx(), "k_yy_n_per_m": b.k_yy() });
            for (key, k) in [
                ("critical_rpm_at_k_xx", b.k_xx()),
                ("critical_rpm_at_k_yy", b.k_yy()),
            ] {
                if k > 0.0 && k.is_finite() {
                    let (fwd, _) = criticals_at(model, k)?;
                    e[key] = json!(fwd.into_iter().take(n).collect::<Vec<f64>>());
                }
            }
            bearing_json.push(e);
        }
        out.set("stiffness_n_per_m", &ks)?;
        out.set("forward_critical_speeds_rpm", &table)?;
        out.summary.insert(
            "backward_criticals_per_stiffness".into(),
            json!(backward_counts),
        );
        out.summary.insert("bearings".into(), json!(bearing_json));
        out.summary.insert(
            "method".into(),
            json!("synchronous whirl K u = Omega^2 (M - i G1) u of the rotor on isotropic undamped bearings k; forward modes"),
        );
        let first = |i: usize| {
            table[i]
                .first()
                .map_or("none".to_string(), |v| format!("{v:.1} rpm"))
        };
        out.report.push(format!(
            "{} stiffnesses {} to {} N/m: lowest forward critical {} to {}",
            ks.len(),
            num(ks[0]),
            num(ks[ks.len() - 1]),
            first(0),
            first(ks.len() - 1)
        ));
        for b in &bearing_json {
            if let Some(v) = b.get("critical_rpm_at_k_xx") {
                out.report.push(format!(
                    "bearing {}: k_xx = {} N/m, forward criticals there {} rpm",
                    b["name"].as_str().unwrap_or(""),
                    num(b["k_xx_n_per_m"].as_f64().unwrap_or(0.0)),
                    v
                ));
            }
        }
        if ctx.plots {
            out.plot(&self.name, &self.figure(model, &ks, &table)?)?;
        }
        Ok(out)
    }
}

impl CriticalSpeedMap {
    /// The map: each forward critical speed a line (log-log), each bearing's `k_xx` and `k_yy`
    /// against speed dashed.
    fn figure(&self, model: &dyn Model, ks: &[f64], table: &[Vec<f64>]) -> Result<Figure> {
        let mut p = Panel::new(
            format!(
                "Undamped critical speed map \"{}\" (forward, synchronous)",
                self.name
            ),
            "bearing stiffness (N/m)",
            "critical speed (rpm)",
        );
        p.log_x = true;
        p.log_y = true;
        p.legend = Legend::Outside;
        let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
        for i in 0..self.modes {
            let pts: Vec<(f64, f64)> = ks
                .iter()
                .zip(table)
                .filter_map(|(k, row)| row.get(i).map(|v| (*k, *v)))
                .collect();
            for (_, v) in &pts {
                lo = lo.min(*v);
                hi = hi.max(*v);
            }
            if !pts.is_empty() {
                p.series.push(
                    Series::line(Some(format!("critical {}", i + 1)), pts, plot::color(i)).width(2),
                );
            }
        }
        if lo.is_finite() && hi > 0.0 {
            let (lo, hi) = (lo / 2.0, hi * 2.0);
            p.y_range = Some((lo, hi));
            p.x_range = Some((ks[0], ks[ks.len() - 1]));
            // Each bearing's stiffness against speed (a vertical line for a constant one).
            let speeds: Vec<f64> = (0..=40)
                .map(|i| lo * (hi / lo).powf(i as f64 / 40.0))
                .collect();
            let base = model.rotor().expect("validated: a rotor");
            let names: Vec<String> = base
                .bearing_coefficients()
                .iter()
                .map(|b| b.name.clone())
                .collect();
            for (bi, name) in names.iter().enumerate() {
                for (dir, pick) in [("k_xx", 0usize), ("k_yy", 1)] {
                    let mut pts = Vec::new();
                    for &rpm in &speeds {
                        let m = model.at_speed(units::rpm_to_rad_s(rpm));
                        if let Some(b) = m
                            .rotor()
                            .map(|r| r.bearing_coefficients())
                            .and_then(|v| v.into_iter().nth(bi))
                        {
                            let k = if pick == 0 { b.k_xx() } else { b.k_yy() };
                            pts.push((k, rpm));
                        }
                    }
                    let mut s = Series::line(
                        Some(format!("{name} {dir}")),
                        pts,
                        plot::color(self.modes + 2 * bi + pick),
                    )
                    .dashed();
                    s.width = 2;
                    p.series.push(s);
                }
            }
        }
        Ok(Figure::single(p, (1000, 700)))
    }
}
