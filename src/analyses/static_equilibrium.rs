//! `type = "static_equilibrium"`: the rotor at rest under gravity and the constant loads,
//! `K q + f_nl(q, 0) = F_s`, solved by Newton with load continuation
//! ([`whirl_core::analysis::static_equilibrium`]; docs/static-equilibrium.md).
//!
//! Outputs: `<name>.csv`, one row: q at equilibrium per DOF (`x_m`, `theta_x_rad`, ...);
//! `<name>_points.csv`, per output point `point, x_m, y_m` (its static deflection);
//! `<name>_bearings.csv`, per bearing its deflection `delta_x_m, delta_y_m, delta_z_m`, its
//! force on the rotor `force_x_N, force_y_N, force_z_N` and its tangent stiffness `k_xx_N_per_m`
//! .. `k_zz_N_per_m` (local axes; the stiffness the linear analyses use with
//! `operating_point = "static_equilibrium"`); `<name>_shaft.csv`, the deflected shaft line
//! `z_m, x_m, y_m` per node of an FE rotor (no rows for a model without a shaft line);
//! `<name>.svg`/`.png`: the deflected shaft line (x and y against z), or, without a shaft
//! line, each output point's static position in the x-y plane.

use super::{AnalysisOutput, Context};
use crate::columns::dof_column;
use crate::output::{num, Csv};
use crate::plot::{self, Annotation, Figure, Legend, Marker, Panel, Series};
use serde::{Deserialize, Serialize};
use serde_json::json;
use whirl_core::analysis::static_equilibrium::{static_equilibrium, validate_params, StaticParams};
use whirl_core::{units, Model, Result};

/// Static equilibrium under gravity and the constant loads (Newton with the exact tangent, line
/// search and load continuation): q per DOF, the output points' deflections, the bearing
/// reactions and tangent stiffnesses, the deflected shaft line. Writes <name>.csv (q),
/// <name>_points.csv, <name>_bearings.csv, <name>_shaft.csv and the shaft-line plot.
#[derive(Clone, Debug, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct StaticEquilibrium {
    /// names the output files and the summary entry
    pub name: String,
    /// rotor speed at which the bearings' coefficients are taken (the static equations hold no
    /// gyroscopic term)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("x-unit" = "rpm", "x-default" = "the model's speed_rpm"))]
    pub speed_rpm: Option<f64>,
    /// converged when |R|_inf <= tolerance max(|F_s|_inf, |K q|_inf, |f_nl|_inf), in (0, 1)
    #[serde(default = "default_tolerance")]
    #[schemars(extend("x-default" = 1e-10))]
    pub tolerance: f64,
    /// Newton iterations per load step (1 to 10000)
    #[serde(default = "default_iterations")]
    #[schemars(extend("x-default" = 50))]
    pub max_iterations: usize,
    /// load steps tried in all, accepted and halved (1 to 100000); the first tries the whole load
    #[serde(default = "default_load_steps")]
    #[schemars(extend("x-default" = 64))]
    pub max_load_steps: usize,
}

fn default_tolerance() -> f64 {
    StaticParams::default().tolerance
}
fn default_iterations() -> usize {
    StaticParams::default().max_iterations
}
fn default_load_steps() -> usize {
    StaticParams::default().max_load_steps
}

impl StaticEquilibrium {
    fn params(&self) -> StaticParams {
        StaticParams {
            tolerance: self.tolerance,
            max_iterations: self.max_iterations,
            max_load_steps: self.max_load_steps,
        }
    }
}

whirl_core::register_plugin!(Analysis, "static_equilibrium", StaticEquilibrium);

#[typetag::serde(name = "static_equilibrium")]
impl super::Analysis for StaticEquilibrium {
    fn name(&self) -> &str {
        &self.name
    }

    fn output_files(&self, ctx: &Context) -> Vec<String> {
        super::files_of(
            &self.name,
            &["", "_points", "_bearings", "_shaft"],
            &[""],
            ctx,
        )
    }

    fn validate(&self, field: &str, model: &dyn Model) -> Result<()> {
        validate_params(field, &self.params())?;
        if let Some(rpm) = self.speed_rpm {
            let f = format!("{field}.speed_rpm");
            whirl_core::error::require_finite(&f, &[rpm])?;
            whirl_core::require_rotor(model, &f, units::rpm_to_rad_s(rpm))?;
        }
        Ok(())
    }

    /// The solve holds a few n x n matrices; the output is a few rows per DOF, point, bearing
    /// and node (about 40 bytes a number).
    fn check_budget(
        &self,
        field: &str,
        model: &dyn Model,
        budget: &whirl_core::Budget,
    ) -> Result<()> {
        let n = model.ndof() as f64;
        budget.check(
            &format!("{field}.name"),
            "DOFs",
            n,
            (8 * 6) * n as u64 + 400,
        )
    }

    fn run(&self, model: &dyn Model, ctx: &Context) -> Result<AnalysisOutput> {
        let at;
        let model: &dyn Model = match self.speed_rpm {
            Some(rpm) => {
                at = model.at_speed(units::rpm_to_rad_s(rpm));
                at.as_ref()
            }
            None => model,
        };
        let eq = static_equilibrium(model, &self.params())?;
        let q = &eq.q;
        let mut out = AnalysisOutput {
            notes: eq.notes.clone(),
            ..Default::default()
        };
        let names = model.dof_names();
        let header: Vec<String> = names.iter().map(|n| dof_column(n)).collect();
        let mut csv = Csv::new(&header);
        csv.numbers(q);
        out.file(format!("{}.csv", self.name), csv.into_bytes());

        let points = whirl_core::reported_points(model);
        let dot = |r: &[f64]| r.iter().zip(q).map(|(a, b)| a * b).sum::<f64>();
        let mut pcsv = Csv::new(&["point", "x_m", "y_m"]);
        let mut pos = Vec::new();
        for p in &points {
            let (x, y) = (dot(&p.x_row), dot(&p.y_row));
            pcsv.row([p.name.clone(), num(x), num(y)]);
            pos.push((p.name.clone(), x, y));
        }
        out.file(format!("{}_points.csv", self.name), pcsv.into_bytes());

        let reactions = model
            .rotor()
            .map(|r| r.bearing_reactions(q))
            .unwrap_or_default();
        let axes = ["x", "y", "z"];
        let mut header = vec!["bearing".to_string()];
        header.extend(axes.iter().map(|a| format!("delta_{a}_m")));
        header.extend(axes.iter().map(|a| format!("force_{a}_N")));
        for a in axes {
            for b in axes {
                header.push(format!("k_{a}{b}_N_per_m"));
            }
        }
        let mut bcsv = Csv::new(&header);
        for r in &reactions {
            let mut row = vec![r.name.clone()];
            row.extend(r.deflection.iter().map(|v| num(*v)));
            row.extend(r.force.iter().map(|v| num(*v)));
            row.extend(r.tangent_stiffness.iter().flatten().map(|v| num(*v)));
            bcsv.row(row);
        }
        out.file(format!("{}_bearings.csv", self.name), bcsv.into_bytes());

        let line = model.rotor().map(|r| r.shaft_line()).unwrap_or_default();
        let mut scsv = Csv::new(&["z_m", "x_m", "y_m"]);
        let shaft: Vec<(f64, f64, f64)> = line.iter().map(|s| (s.z, q[s.x], q[s.y])).collect();
        for (z, x, y) in &shaft {
            scsv.numbers(&[*z, *x, *y]);
        }
        out.file(format!("{}_shaft.csv", self.name), scsv.into_bytes());

        // Summary.
        out.set("iterations", &eq.iterations)?;
        out.set("load_steps", &eq.load_steps)?;
        out.set("rejected_load_steps", &eq.rejected_load_steps)?;
        out.set("residual", &eq.residual)?;
        out.set("relative_residual", &eq.relative_residual)?;
        out.set("speed_rpm", &units::rad_s_to_rpm(model.speed()))?;
        let qmap: serde_json::Map<String, serde_json::Value> = names
            .iter()
            .zip(q)
            .map(|(n, v)| (dof_column(n), json!(v)))
            .collect();
        out.summary.insert("q".into(), json!(qmap));
        let pmap: Vec<serde_json::Value> = pos
            .iter()
            .map(|(n, x, y)| json!({ "point": n, "x_m": x, "y_m": y }))
            .collect();
        out.set("points", &pmap)?;
        let bmap: Vec<serde_json::Value> = reactions
            .iter()
            .map(|r| {
                json!({
                    "bearing": r.name,
                    "deflection_m": r.deflection,
                    "force_N": r.force,
                    "tangent_stiffness_N_per_m": r.tangent_stiffness,
                })
            })
            .collect();
        out.set("bearings", &bmap)?;
        let mut load = vec![0.0; model.ndof()];
        model.static_load_into(&mut load);
        if load.iter().all(|v| *v == 0.0) {
            out.warnings.push(
                "the model has no static load (no gravity, no constant force): the equilibrium \
                 is q = 0 unless the nonlinear forces are preloaded"
                    .into(),
            );
        }
        out.report.push(format!(
            "static equilibrium in {} Newton iterations ({} load steps, {} halved), residual {:.2e} (relative {:.1e})",
            eq.iterations, eq.load_steps, eq.rejected_load_steps, eq.residual, eq.relative_residual
        ));
        for (n, x, y) in &pos {
            out.report
                .push(format!("  {n}: x = {} m, y = {} m", num(*x), num(*y)));
        }
        for r in &reactions {
            out.report.push(format!(
                "  bearing {}: force on the rotor ({}, {}, {}) N, tangent k_xx {:.4e}, k_yy {:.4e} N/m",
                r.name,
                num(r.force[0]),
                num(r.force[1]),
                num(r.force[2]),
                r.tangent_stiffness[0][0],
                r.tangent_stiffness[1][1]
            ));
        }

        if ctx.plots {
            let fig = if shaft.is_empty() {
                let mut p = Panel::new(
                    format!("{}: static deflection of each point", self.name),
                    "output point",
                    "static deflection (m)",
                );
                p.legend = Legend::LowerRight;
                p.x_range = Some((0.5, pos.len() as f64 + 0.5));
                let at = |f: &dyn Fn(&(String, f64, f64)) -> f64| -> Vec<(f64, f64)> {
                    pos.iter()
                        .enumerate()
                        .map(|(i, p)| ((i + 1) as f64, f(p)))
                        .collect()
                };
                p.series.push(Series::scatter(
                    Some("x".to_string()),
                    at(&|p| p.1),
                    plot::color(0),
                    Marker::Cross,
                ));
                p.series.push(Series::scatter(
                    Some("y".to_string()),
                    at(&|p| p.2),
                    plot::color(1),
                    Marker::Circle,
                ));
                for (i, (n, _, y)) in pos.iter().enumerate() {
                    p.annotations.push(Annotation::new(
                        ((i + 1) as f64, *y),
                        n.clone(),
                        plot::color(1),
                    ));
                }
                Figure::single(p, (640, 480))
            } else {
                let mut p = Panel::new(
                    format!("{}: deflected shaft line", self.name),
                    "axial position z (m)",
                    "deflection (m)",
                );
                p.legend = Legend::LowerRight;
                p.series.push(Series::line(
                    Some("x".to_string()),
                    shaft.iter().map(|s| (s.0, s.1)).collect(),
                    plot::color(0),
                ));
                p.series.push(Series::line(
                    Some("y".to_string()),
                    shaft.iter().map(|s| (s.0, s.2)).collect(),
                    plot::color(1),
                ));
                let bearing_nodes: Vec<(f64, f64)> = reactions
                    .iter()
                    .filter_map(|r| {
                        let pt = points.iter().find(|p| p.name == r.name)?;
                        let st = line.iter().find(|s| pt.y_row[s.y] == 1.0)?;
                        Some((st.z, q[st.y]))
                    })
                    .collect();
                if !bearing_nodes.is_empty() {
                    p.series.push(Series::scatter(
                        Some("bearings (y)".to_string()),
                        bearing_nodes,
                        plot::color(2),
                        Marker::Triangle,
                    ));
                }
                Figure::single(p, (760, 480))
            };
            out.plot(&self.name, &fig)?;
        }
        Ok(out)
    }
}
