//! Force excitations applied to any model: [`Forced`] wraps a [`Model`] and adds, for each
//! force excitation of the config ([`crate::ForceExcitation`]),
//!
//! ```text
//! F(t) += f(t) b
//! ```
//!
//! with `b` the unit vector of the named DOF or the named output point's `x` or `y` row (the
//! generalised force of a point force by virtual work: `f . d(x_row q)/dq = f x_row`). The
//! model itself needs no code for it: [`crate::model::build_model`] wraps it when the config
//! has force excitations and leaves it alone otherwise. Every capability of the wrapped model
//! passes through (a rotor stays a rotor, [`Rotor::at_spin_speed`] keeps the forces); the force
//! excitations add their own named parameters, `excitations[i].amplitude` and the like.

use crate::model::{unknown_parameter, LoadList, OutputPoint, Parameter, Rotor, WhirlPair};
use crate::{excitation_field, Error, Excitation, ForceTarget, HarmonicLoad, Model, Result};
use faer::MatMut;

/// One force excitation resolved against the model: `F += f(t) row`.
#[derive(Clone, Debug)]
struct Applied {
    /// Index in the config's excitations.
    index: usize,
    /// The generalised-force direction `b` (length ndof).
    row: Vec<f64>,
}

/// A model with force excitations (see the module doc).
#[derive(Clone, Debug)]
pub struct Forced {
    inner: Box<dyn Model>,
    /// Every excitation of the config, in config order (base motion ones included: the
    /// wrapped model uses those).
    excitations: Vec<Box<dyn Excitation>>,
    applied: Vec<Applied>,
}

/// The row `b` of a force target on `model`; errors name `field` (`excitations[0]`) and list
/// what the model has.
pub fn force_row(model: &dyn Model, target: &ForceTarget, field: &str) -> Result<Vec<f64>> {
    match target {
        ForceTarget::Dof(name) => {
            let names = model.dof_names();
            let i = names.iter().position(|n| n == name).ok_or_else(|| {
                Error::invalid(
                    format!("{field}.dof"),
                    format!(
                        "unknown DOF \"{name}\"; the model's DOFs are {}",
                        names.join(", ")
                    ),
                )
            })?;
            let mut row = vec![0.0; model.ndof()];
            row[i] = 1.0;
            Ok(row)
        }
        ForceTarget::Point { point, direction } => {
            let pts: Vec<OutputPoint> = model.output_points();
            let p = pts.iter().find(|p| &p.name == point).ok_or_else(|| {
                let names: Vec<&str> = pts.iter().map(|p| p.name.as_str()).collect();
                Error::invalid(
                    format!("{field}.point"),
                    if names.is_empty() {
                        format!("unknown point \"{point}\": this model has no output points; name a DOF with `dof`")
                    } else {
                        format!(
                            "unknown point \"{point}\"; the model's points are {}",
                            names.join(", ")
                        )
                    },
                )
            })?;
            Ok(if *direction == 0 {
                p.x_row.clone()
            } else {
                p.y_row.clone()
            })
        }
    }
}

impl Forced {
    /// `model` with the force excitations among `excitations` applied; `model` itself when
    /// there are none.
    pub fn wrap(
        model: Box<dyn Model>,
        excitations: &[Box<dyn Excitation>],
    ) -> Result<Box<dyn Model>> {
        let mut applied = Vec::new();
        for (index, e) in excitations.iter().enumerate() {
            if let Some(f) = e.force() {
                let row = force_row(model.as_ref(), &f.target(), &excitation_field(index))?;
                applied.push(Applied { index, row });
            }
        }
        if applied.is_empty() {
            return Ok(model);
        }
        Ok(Box::new(Forced {
            inner: model,
            excitations: excitations.to_vec(),
            applied,
        }))
    }

    /// The wrapped model.
    pub fn inner(&self) -> &dyn Model {
        self.inner.as_ref()
    }

    fn with_inner(&self, inner: Box<dyn Model>) -> Box<dyn Model> {
        Box::new(Forced {
            inner,
            excitations: self.excitations.clone(),
            applied: self.applied.clone(),
        })
    }

    /// `excitations[i].<name>` split into (i, name) for a force excitation `i`.
    fn force_parameter<'a>(&self, name: &'a str) -> Option<(usize, &'a str)> {
        let (i, p) = crate::excitation::split_excitation_parameter(name)?;
        self.applied.iter().any(|a| a.index == i).then_some((i, p))
    }

    /// The harmonic loads of the force excitation `e` with direction `row`, pushed onto `out`.
    fn write_force_loads(
        e: &dyn Excitation,
        row: &[f64],
        speed: f64,
        source: &str,
        out: &mut LoadList,
    ) -> Result<()> {
        if let Some(v) = e.force().and_then(|f| f.constant()) {
            // A constant force: a 0-harmonic load.
            let l = out.push(source, 0, 0.0);
            for (k, b) in row.iter().enumerate() {
                l.fc[k] = v * b;
            }
            return Ok(());
        }
        let h = e.force().and_then(|f| f.harmonic(speed)).ok_or_else(|| {
            Error::not_applicable(source, format!("{} is not harmonic", e.describe()))
        })?;
        // f = A sin(w t + p) = A sin p cos(w t) + A cos p sin(w t).
        let (c, s) = (h.amplitude * h.phase.sin(), h.amplitude * h.phase.cos());
        let l = out.push(source, 1, h.omega);
        for (k, b) in row.iter().enumerate() {
            l.fc[k] = c * b;
            l.fs[k] = s * b;
        }
        Ok(())
    }
}

impl Model for Forced {
    fn dof_names(&self) -> &[String] {
        self.inner.dof_names()
    }
    fn ndof(&self) -> usize {
        self.inner.ndof()
    }
    fn mass(&self, t: f64, out: MatMut<'_, f64>) {
        self.inner.mass(t, out)
    }
    fn damping(&self, t: f64, out: MatMut<'_, f64>) {
        self.inner.damping(t, out)
    }
    fn gyroscopic(&self, t: f64, out: MatMut<'_, f64>) {
        self.inner.gyroscopic(t, out)
    }
    fn stiffness(&self, t: f64, out: MatMut<'_, f64>) {
        self.inner.stiffness(t, out)
    }
    /// The model's forcing plus `f_i(t) b_i` for every force excitation.
    fn forcing(&self, t: f64, out: &mut [f64]) {
        self.inner.forcing(t, out);
        let speed = self.inner.speed();
        for a in &self.applied {
            let Some(f) = self.excitations[a.index].force() else {
                continue;
            };
            let v = f.value(t, speed);
            for (o, b) in out.iter_mut().zip(&a.row) {
                *o += v * b;
            }
        }
    }
    /// The model's static load plus `f_i b_i` for every constant force excitation
    /// ([`crate::ForceExcitation::constant`]).
    fn static_load_into(&self, out: &mut [f64]) {
        self.inner.static_load_into(out);
        for a in &self.applied {
            let Some(v) = self.excitations[a.index].force().and_then(|f| f.constant()) else {
                continue;
            };
            for (o, b) in out.iter_mut().zip(&a.row) {
                *o += v * b;
            }
        }
    }
    fn is_time_invariant(&self) -> bool {
        self.inner.is_time_invariant()
    }
    fn time_invariant_part(&self) -> Box<dyn Model> {
        self.with_inner(self.inner.time_invariant_part())
    }
    fn time_varying_note(&self) -> Option<String> {
        self.inner.time_varying_note()
    }
    fn nonlinear_dofs(&self) -> Vec<usize> {
        self.inner.nonlinear_dofs()
    }
    fn is_linear(&self) -> bool {
        self.inner.is_linear()
    }
    fn nonlinear_force(&self, t: f64, q: &[f64], qd: &[f64], out: &mut [f64]) {
        self.inner.nonlinear_force(t, q, qd, out)
    }
    fn nonlinear_jacobian(
        &self,
        t: f64,
        q: &[f64],
        qd: &[f64],
        d_q: MatMut<'_, f64>,
        d_qd: MatMut<'_, f64>,
    ) {
        self.inner.nonlinear_jacobian(t, q, qd, d_q, d_qd)
    }
    /// The model's loads, then one per force excitation (`excitations[i]`, 1x).
    fn harmonic_loads_into(&self, out: &mut Vec<HarmonicLoad>) -> Result<()> {
        self.inner.harmonic_loads_into(out)?;
        let speed = self.inner.speed();
        let mut list = LoadList::append(out, self.inner.ndof());
        for a in &self.applied {
            Self::write_force_loads(
                self.excitations[a.index].as_ref(),
                &a.row,
                speed,
                &excitation_field(a.index),
                &mut list,
            )?;
        }
        list.finish();
        Ok(())
    }
    fn clone_box(&self) -> Box<dyn Model> {
        Box::new(self.clone())
    }

    fn rotor(&self) -> Option<&dyn Rotor> {
        self.inner.rotor().map(|_| self as &dyn Rotor)
    }
    fn output_points(&self) -> Vec<OutputPoint> {
        self.inner.output_points()
    }
    fn parameters(&self) -> Vec<Parameter> {
        let mut p = self.inner.parameters();
        for a in &self.applied {
            p.extend(crate::excitation::excitation_parameters(
                a.index,
                self.excitations[a.index].as_ref(),
            ));
        }
        p
    }
    fn set_parameter(&mut self, name: &str, value: f64) -> Result<()> {
        let Some((i, p)) = self.force_parameter(name) else {
            return self.inner.set_parameter(name, value);
        };
        let e = self.excitations[i]
            .with_parameter(p, value)
            .ok_or_else(|| unknown_parameter("parameter", name, &self.parameters()))?;
        e.validate(&excitation_field(i))?;
        self.excitations[i] = e;
        Ok(())
    }
    fn excitations(&self) -> &[Box<dyn Excitation>] {
        &self.excitations
    }
    /// The wrapped model's breakpoints and the force excitations' (duplicates are fine: the
    /// driver merges them).
    fn breakpoints(&self, out: &mut Vec<f64>) {
        self.inner.breakpoints(out);
        for a in &self.applied {
            self.excitations[a.index].breakpoints(out);
        }
    }
    fn excitation_loads_into(
        &self,
        excitation: &dyn Excitation,
        source: &str,
        out: &mut Vec<HarmonicLoad>,
    ) -> Result<()> {
        let Some(f) = excitation.force() else {
            return self.inner.excitation_loads_into(excitation, source, out);
        };
        let row = force_row(self.inner.as_ref(), &f.target(), source)?;
        let mut list = LoadList::new(out, self.inner.ndof());
        Self::write_force_loads(excitation, &row, self.inner.speed(), source, &mut list)?;
        list.finish();
        Ok(())
    }
    fn set_excitation_frequency(&mut self, index: usize, omega: f64) -> Result<bool> {
        let Some(e) = self.excitations.get(index) else {
            return Ok(false);
        };
        if e.force().is_none() {
            let moved = self.inner.set_excitation_frequency(index, omega)?;
            if moved {
                if let Some(e) = self.excitations[index].with_frequency(omega) {
                    self.excitations[index] = e;
                }
            }
            return Ok(moved);
        }
        let Some(e) = e.with_frequency(omega) else {
            return Ok(false);
        };
        e.validate(&excitation_field(index))?;
        self.excitations[index] = e;
        Ok(true)
    }
}

impl Rotor for Forced {
    fn spin_speed(&self) -> f64 {
        self.inner.speed()
    }
    fn at_spin_speed(&self, speed: f64) -> Box<dyn Model> {
        self.with_inner(self.inner.at_speed(speed))
    }
    fn wrapped_rotor(&self) -> Option<&dyn Rotor> {
        self.inner.rotor()
    }
    fn whirl_pairs(&self) -> Vec<WhirlPair> {
        self.inner
            .rotor()
            .map(|r| r.whirl_pairs())
            .unwrap_or_default()
    }
    fn with_isotropic_bearings(&self, k: f64) -> Option<Box<dyn Model>> {
        let inner = self.inner.rotor()?.with_isotropic_bearings(k)?;
        Some(self.with_inner(inner))
    }
}
