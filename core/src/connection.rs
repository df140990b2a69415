//! Connection elements: bearing laws acting at stations of any model with nodes.
//!
//! A *station* is the point where a connection (bearing, seal, contact, spring to ground) acts.
//! Its local deflection is a linear map of the model's coordinates, `delta = B q` (spec section 2
//! for the rigid rotor: `B = [[1, 0, 0, 0, s], [0, 1, 0, -s, 0], [0, 0, 1, 0, 0]]`), in local axes
//! lateral x, lateral y and, optionally, axial z. [`Station`] stores `B` sparsely: a few `(dof,
//! coefficient)` entries per component (one for a node of a finite-element rotor, two for a
//! rigid rotor's lateral directions); a model with a closed-form `B` may implement
//! [`StationMap`] itself. [`Connections`] holds the connections (name, station, law) of a model.
//!
//! A connection's law returns the restoring force `f(delta, delta_dot)`; by virtual work
//! (`delta^T f = q^T B^T f`) the generalized force is `B^T f`, and a local stiffness `a`
//! contributes the congruence `B^T a B` to the model's matrices:
//!
//! ```text
//! K = sum_i B_i^T k_i B_i,   C = sum_i B_i^T c_i B_i,   f_nl = sum_i B_i^T f_nl,i(B_i q, B_i q')
//! K_t(q) = sum_i B_i^T (k_i + d f_nl,i / d delta (B_i q, 0)) B_i          (tangent stiffness)
//! ```
//!
//! Tilt is not covered: [`BearingLaw`] works on 3 components (x, y, z), so a moment bearing
//! (a law of the station's tilt angles) is not expressible through this interface; a model
//! that needs one adds it as its own force. A station without an axial DOF has an empty z row:
//! its `delta_z` is 0 and a z force is dropped, and [`Connections::validate`] refuses laws with
//! an axial coefficient there ([`BearingLaw::validate_axes`]).

use crate::{BearingLaw, Error, Result};
use faer::{MatMut, MatRef};

/// The names of the local axes, in the order of the law's 3-vectors.
pub const AXES: [&str; 3] = ["x", "y", "z"];

/// A dense square matrix that congruences are added into: faer's `MatMut` or a fixed-size
/// array `[[f64; N]; N]` (indexed `[row][column]`).
pub trait DenseMut {
    /// `self[i][j] += v`.
    fn add_at(&mut self, i: usize, j: usize, v: f64);
}

impl DenseMut for MatMut<'_, f64> {
    #[inline]
    fn add_at(&mut self, i: usize, j: usize, v: f64) {
        self[(i, j)] += v;
    }
}

impl<const N: usize> DenseMut for [[f64; N]; N] {
    #[inline]
    fn add_at(&mut self, i: usize, j: usize, v: f64) {
        self[i][j] += v;
    }
}

impl<T: DenseMut + ?Sized> DenseMut for &mut T {
    #[inline]
    fn add_at(&mut self, i: usize, j: usize, v: f64) {
        (**self).add_at(i, j, v);
    }
}

/// The linear map `delta = B q` of a station, with its transpose and congruence: what
/// [`Connections`] needs of a station. [`Station`] implements it for any model (sparse rows); a
/// model whose `B` has a closed form may implement it too, for a right-hand side without the
/// sparse rows' index loads (the rigid rotor's `B` of spec 2, in `whirl-models`). An
/// implementation must agree with its [`StationMap::dense_row`]s.
pub trait StationMap: Clone + std::fmt::Debug + Send + Sync {
    /// The number of model coordinates.
    fn ndof(&self) -> usize;
    /// Which local axes (x, y, z) the station has (x and y always).
    fn axes(&self) -> [bool; 3];
    /// Row `r` (0 = x, 1 = y, 2 = z) of `B` as a dense vector of length `ndof` (zeros for a
    /// missing axis), e.g. for an output point.
    fn dense_row(&self, r: usize) -> Vec<f64>;
    /// `delta = B q` (0 for a missing axis). `q` has at least `ndof` entries.
    fn deflection(&self, q: &[f64]) -> [f64; 3];
    /// `(B q, B qd)`: the hot path's pair of deflections.
    #[inline]
    fn deflection_pair(&self, q: &[f64], qd: &[f64]) -> ([f64; 3], [f64; 3]) {
        (self.deflection(q), self.deflection(qd))
    }
    /// Adds `B^T f` to `out`: the generalized force of a station force `f` (virtual work,
    /// `delta^T f = q^T B^T f`); a missing axis's component is dropped.
    fn add_transpose(&self, f: &[f64; 3], out: &mut [f64]);
    /// Adds `B^T a B` to `out` (`ndof x ndof`) for a local 3x3 matrix `a`.
    fn add_congruence(&self, a: &[[f64; 3]; 3], out: &mut impl DenseMut);
}

/// The linear map `delta = B q` from the model's `ndof` coordinates to a station's local
/// deflection (x, y, and z when the station has an axial DOF), stored by rows as `(dof,
/// coefficient)` entries. Nothing allocates after construction.
#[derive(Clone, Debug, PartialEq)]
pub struct Station {
    ndof: usize,
    axial: bool,
    /// The entries of all rows, row x first; row `r` is `entries[row_start(r)..ends[r]]`.
    entries: Vec<(usize, f64)>,
    ends: [usize; 3],
    /// When every row has at most [`INLINE`] entries (a rigid rotor's station, a node of a
    /// finite-element model): the rows again, padded to [`INLINE`] entries with coefficient 0
    /// on the row's first DOF, for the hot path's fixed-length loops. The padding adds
    /// `0 * q[j]`, which changes nothing for finite `q`; [`StationMap::add_transpose`] skips it.
    padded: Option<Padded>,
}

/// The row length up to which a station keeps its rows padded inline.
const INLINE: usize = 2;

#[derive(Clone, Copy, Debug, PartialEq)]
struct Padded {
    dof: [[usize; INLINE]; 3],
    coef: [[f64; INLINE]; 3],
}

impl Station {
    /// A station with lateral rows `x`, `y` and, if given, the axial row `z`, each a list of
    /// `(dof, coefficient)` (a DOF may appear in several rows; repeated entries in a row add).
    /// Errors (naming `field`) for a DOF index `>= ndof` or a coefficient that is not finite.
    pub fn new(
        field: &str,
        ndof: usize,
        x: &[(usize, f64)],
        y: &[(usize, f64)],
        z: Option<&[(usize, f64)]>,
    ) -> Result<Self> {
        let rows: [&[(usize, f64)]; 3] = [x, y, z.unwrap_or(&[])];
        let mut entries = Vec::with_capacity(rows.iter().map(|r| r.len()).sum());
        let mut ends = [0; 3];
        for (r, row) in rows.iter().enumerate() {
            for &(j, b) in row.iter() {
                if j >= ndof {
                    return Err(Error::invalid(
                        field,
                        format!(
                            "row {}: DOF index {j} is out of range (the model has {ndof} DOFs)",
                            AXES[r]
                        ),
                    ));
                }
                if !b.is_finite() {
                    return Err(Error::invalid(
                        field,
                        format!(
                            "row {}: coefficient of DOF {j} is not finite ({b})",
                            AXES[r]
                        ),
                    ));
                }
                entries.push((j, b));
            }
            ends[r] = entries.len();
        }
        let padded = rows.iter().all(|r| r.len() <= INLINE).then(|| {
            let mut p = Padded {
                dof: [[0; INLINE]; 3],
                coef: [[0.0; INLINE]; 3],
            };
            for (r, row) in rows.iter().enumerate() {
                let first = row.first().map_or(0, |e| e.0);
                p.dof[r] = [first; INLINE];
                for (k, &(j, b)) in row.iter().enumerate() {
                    p.dof[r][k] = j;
                    p.coef[r][k] = b;
                }
            }
            p
        });
        Ok(Station {
            ndof,
            axial: z.is_some(),
            entries,
            ends,
            padded,
        })
    }

    /// A station from a dense `3 x ndof` (or `2 x ndof`, no axial DOF) matrix `B`; zeros are
    /// not stored.
    pub fn from_dense(field: &str, rows: &[Vec<f64>]) -> Result<Self> {
        if rows.len() != 2 && rows.len() != 3 {
            return Err(Error::invalid(
                field,
                format!("B must have 2 or 3 rows, got {}", rows.len()),
            ));
        }
        let ndof = rows[0].len();
        if rows.iter().any(|r| r.len() != ndof) {
            return Err(Error::invalid(field, "the rows of B differ in length"));
        }
        let sparse: Vec<Vec<(usize, f64)>> = rows
            .iter()
            .map(|r| {
                r.iter()
                    .enumerate()
                    .filter(|(_, b)| **b != 0.0)
                    .map(|(j, b)| (j, *b))
                    .collect()
            })
            .collect();
        Station::new(
            field,
            ndof,
            &sparse[0],
            &sparse[1],
            sparse.get(2).map(|v| v.as_slice()),
        )
    }

    /// True when the station has an axial (z) row.
    pub fn has_axial(&self) -> bool {
        self.axial
    }

    #[inline]
    fn row_start(&self, r: usize) -> usize {
        if r == 0 {
            0
        } else {
            self.ends[r - 1]
        }
    }

    /// Row `r` (0 = x, 1 = y, 2 = z) as `(dof, coefficient)` entries (empty z row without an
    /// axial DOF).
    pub fn row(&self, r: usize) -> &[(usize, f64)] {
        &self.entries[self.row_start(r)..self.ends[r]]
    }

    #[inline(never)]
    fn deflection_general(&self, q: &[f64]) -> [f64; 3] {
        let q = &q[..self.ndof];
        let mut d = [0.0; 3];
        let mut k = 0;
        for (r, d) in d.iter_mut().enumerate() {
            let end = self.ends[r];
            let mut s = 0.0;
            for &(j, b) in &self.entries[k..end] {
                s += b * q[j];
            }
            *d = s;
            k = end;
        }
        d
    }

    #[inline(never)]
    fn add_transpose_general(&self, f: &[f64; 3], out: &mut [f64]) {
        let out = &mut out[..self.ndof];
        let mut k = 0;
        for (r, f) in f.iter().enumerate() {
            let end = self.ends[r];
            for &(j, b) in &self.entries[k..end] {
                out[j] += b * f;
            }
            k = end;
        }
    }
}

impl StationMap for Station {
    fn ndof(&self) -> usize {
        self.ndof
    }

    fn axes(&self) -> [bool; 3] {
        [true, true, self.axial]
    }

    fn dense_row(&self, r: usize) -> Vec<f64> {
        let mut v = vec![0.0; self.ndof];
        for &(j, b) in self.row(r) {
            v[j] += b;
        }
        v
    }

    /// `delta = B q` (z = 0 without an axial row). `q` has at least `ndof` entries.
    #[inline]
    fn deflection(&self, q: &[f64]) -> [f64; 3] {
        match &self.padded {
            Some(p) => {
                let row = |r: usize| {
                    let (i, c) = (&p.dof[r], &p.coef[r]);
                    c[0] * q[i[0]] + c[1] * q[i[1]]
                };
                [row(0), row(1), row(2)]
            }
            None => self.deflection_general(q),
        }
    }

    /// `(B q, B qd)` in one pass over the entries (the hot path's pair of deflections).
    #[inline]
    fn deflection_pair(&self, q: &[f64], qd: &[f64]) -> ([f64; 3], [f64; 3]) {
        match &self.padded {
            Some(p) => {
                let (mut d, mut dd) = ([0.0; 3], [0.0; 3]);
                for r in 0..3 {
                    let (i, c) = (&p.dof[r], &p.coef[r]);
                    d[r] = c[0] * q[i[0]] + c[1] * q[i[1]];
                    dd[r] = c[0] * qd[i[0]] + c[1] * qd[i[1]];
                }
                (d, dd)
            }
            None => (self.deflection_general(q), self.deflection_general(qd)),
        }
    }

    /// Adds `B^T f` to `out`: the generalized force of a station force `f` (virtual work). The z
    /// component is dropped without an axial row.
    #[inline]
    fn add_transpose(&self, f: &[f64; 3], out: &mut [f64]) {
        match &self.padded {
            Some(p) => {
                for r in 0..3 {
                    for k in 0..INLINE {
                        let c = p.coef[r][k];
                        if c != 0.0 {
                            out[p.dof[r][k]] += c * f[r];
                        }
                    }
                }
            }
            None => self.add_transpose_general(f, out),
        }
    }

    /// Adds `B^T a B` to `out` (`ndof x ndof`) for a local 3x3 matrix `a`: only the products of
    /// stored entries, `out[i][j] += B[r][i] (a[r][c] B[c][j])`, and none for a zero `a[r][c]`
    /// (for a rigid rotor's station, 25 terms instead of the dense 450).
    #[inline]
    fn add_congruence(&self, a: &[[f64; 3]; 3], out: &mut impl DenseMut) {
        for (r, ar) in a.iter().enumerate() {
            let row_r = self.row(r);
            if row_r.is_empty() {
                continue;
            }
            for (c, &arc) in ar.iter().enumerate() {
                if arc == 0.0 {
                    continue;
                }
                let row_c = self.row(c);
                for &(i, bri) in row_r {
                    for &(j, bcj) in row_c {
                        out.add_at(i, j, bri * (arc * bcj));
                    }
                }
            }
        }
    }
}

/// One connection element: a name (used in outputs and errors), its station and its law.
#[derive(Clone, Debug)]
pub struct Connection<S: StationMap = Station> {
    pub name: String,
    pub station: S,
    law: Box<dyn BearingLaw>,
    /// `law.is_nonlinear()`, asked once: the right-hand side skips linear laws.
    nonlinear: bool,
}

impl<S: StationMap> Connection<S> {
    /// A connection of `law` at `station`.
    pub fn new(name: impl Into<String>, station: S, law: Box<dyn BearingLaw>) -> Self {
        let nonlinear = law.is_nonlinear();
        Connection {
            name: name.into(),
            station,
            law,
            nonlinear,
        }
    }

    /// The law.
    pub fn law(&self) -> &dyn BearingLaw {
        self.law.as_ref()
    }

    /// Replaces the law.
    pub fn set_law(&mut self, law: Box<dyn BearingLaw>) {
        self.nonlinear = law.is_nonlinear();
        self.law = law;
    }

    /// The law's parameters ([`BearingLaw::validate`]) and its axes against the station's
    /// ([`BearingLaw::validate_axes`]); `field` is the law's config path.
    pub fn validate(&self, field: &str) -> Result<()> {
        self.law.validate(field)?;
        self.law.validate_axes(field, self.station.axes())
    }

    /// The local tangent stiffness `k + d f_nl / d delta` at `delta = B q`, `delta_dot = B qd`.
    pub fn local_tangent_stiffness(&self, speed: f64, q: &[f64], qd: &[f64]) -> [[f64; 3]; 3] {
        let mut k = self.law.coefficients(speed).k;
        if self.nonlinear {
            let (mut a, mut ad) = ([[0.0; 3]; 3], [[0.0; 3]; 3]);
            self.law.nonlinear_jacobian(
                &self.station.deflection(q),
                &self.station.deflection(qd),
                &mut a,
                &mut ad,
            );
            for r in 0..3 {
                for c in 0..3 {
                    k[r][c] += a[r][c];
                }
            }
        }
        // Axes the station lacks carry nothing.
        for (r, has) in self.station.axes().iter().enumerate() {
            if !has {
                for c in 0..3 {
                    k[r][c] = 0.0;
                    k[c][r] = 0.0;
                }
            }
        }
        k
    }
}

/// The connection elements of one model, all on stations of the same `ndof`.
#[derive(Clone, Debug)]
pub struct Connections<S: StationMap = Station> {
    items: Vec<Connection<S>>,
    nonlinear: bool,
}

impl<S: StationMap> Default for Connections<S> {
    fn default() -> Self {
        Connections {
            items: Vec::new(),
            nonlinear: false,
        }
    }
}

impl<S: StationMap> Connections<S> {
    /// An empty set.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds a connection. Panics if its station's `ndof` differs from the others' (a
    /// programming error of the model, not user input).
    pub fn push(&mut self, connection: Connection<S>) {
        if let Some(first) = self.items.first() {
            assert_eq!(
                first.station.ndof(),
                connection.station.ndof(),
                "connection {}: station size differs from the set's",
                connection.name
            );
        }
        self.nonlinear |= connection.nonlinear;
        self.items.push(connection);
    }

    /// The connections, in the order pushed.
    pub fn iter(&self) -> std::slice::Iter<'_, Connection<S>> {
        self.items.iter()
    }

    /// The number of connections.
    pub fn len(&self) -> usize {
        self.items.len()
    }

    /// True when there are none.
    pub fn is_empty(&self) -> bool {
        self.items.is_empty()
    }

    /// True when some law has a nonlinear remainder.
    pub fn is_nonlinear(&self) -> bool {
        self.nonlinear
    }

    /// Validates every connection ([`Connection::validate`]); `field_of(i)` is the config path
    /// of connection `i`'s law (`model.bearings[0].law`).
    pub fn validate(&self, field_of: impl Fn(usize) -> String) -> Result<()> {
        for (i, c) in self.items.iter().enumerate() {
            c.validate(&field_of(i))?;
        }
        Ok(())
    }

    /// The paper's damping rule (spec section 2, El-Saeidy & Sticher 2010): every connection
    /// gets the damping `c = 2 zeta sqrt(m sum_i k_rule,i)` (N s/m) through its law's
    /// [`BearingLaw::with_rule_damping`], where `k_rule,i` is the law's
    /// [`BearingLaw::damping_rule_stiffness`] (its axial stiffness, by default) and `mass` the
    /// model's mass `m`. A law that refuses is an error naming `field_of(i)`: "this law cannot
    /// take `{rule_field}`".
    pub fn apply_damping_rule(
        &mut self,
        zeta: f64,
        mass: f64,
        rule_field: &str,
        field_of: impl Fn(usize) -> String,
    ) -> Result<()> {
        let sum: f64 = self
            .items
            .iter()
            .map(|c| c.law.damping_rule_stiffness())
            .sum();
        let c = 2.0 * zeta * (mass * sum).sqrt();
        for (i, e) in self.items.iter_mut().enumerate() {
            let law = e.law.with_rule_damping(c).ok_or_else(|| {
                Error::invalid(field_of(i), format!("this law cannot take {rule_field}"))
            })?;
            e.set_law(law);
        }
        self.nonlinear = self.items.iter().any(|c| c.nonlinear);
        Ok(())
    }

    /// Adds the linear parts at rotor speed `speed` (rad/s): `K += sum B^T k B`,
    /// `C += sum B^T c B`.
    pub fn add_linear(&self, speed: f64, k: &mut impl DenseMut, c: &mut impl DenseMut) {
        for e in &self.items {
            let co = e.law.coefficients(speed);
            e.station.add_congruence(&co.k, k);
            e.station.add_congruence(&co.c, c);
        }
    }

    /// Adds `f_nl = sum B^T f_nl,i(B q, B qd)` to `out` (length `ndof`). Skips linear laws;
    /// allocates nothing.
    #[inline]
    pub fn add_nonlinear_force(&self, q: &[f64], qd: &[f64], out: &mut [f64]) {
        for e in &self.items {
            if !e.nonlinear {
                continue;
            }
            let mut f = [0.0; 3];
            let (d, dd) = e.station.deflection_pair(q, qd);
            e.law.nonlinear_force(&d, &dd, &mut f);
            e.station.add_transpose(&f, out);
        }
    }

    /// Adds the Jacobians of [`Connections::add_nonlinear_force`]:
    /// `d_q += sum B^T (d f_nl,i / d delta) B`, `d_qd += sum B^T (d f_nl,i / d delta_dot) B`.
    /// Allocates nothing.
    #[inline]
    pub fn add_nonlinear_jacobian(
        &self,
        q: &[f64],
        qd: &[f64],
        d_q: &mut impl DenseMut,
        d_qd: &mut impl DenseMut,
    ) {
        for e in &self.items {
            if !e.nonlinear {
                continue;
            }
            let (mut a, mut ad) = ([[0.0; 3]; 3], [[0.0; 3]; 3]);
            e.law.nonlinear_jacobian(
                &e.station.deflection(q),
                &e.station.deflection(qd),
                &mut a,
                &mut ad,
            );
            e.station.add_congruence(&a, d_q);
            // Most laws have no velocity-dependent nonlinear part.
            if ad.iter().flatten().any(|v| *v != 0.0) {
                e.station.add_congruence(&ad, d_qd);
            }
        }
    }

    /// Each connection's reaction with the model at `q` (velocity 0) and speed `speed`
    /// ([`crate::Rotor::bearing_reactions`]): its deflection `delta = B q`, its force on the
    /// model `-(s k delta + f_nl(delta, 0))`, its tangent stiffness `s k + d f_nl / d delta` and
    /// damping `c + d f_nl / d delta'`,
    /// `s = linear_scale` on the law's linear stiffness (1 but for a model that scales it). Axes
    /// the station lacks carry nothing.
    pub fn reactions(
        &self,
        speed: f64,
        q: &[f64],
        linear_scale: f64,
    ) -> Vec<crate::model::BearingReaction> {
        self.items
            .iter()
            .map(|e| {
                let axes = e.station.axes();
                let d = e.station.deflection(q);
                let lin = e.law.coefficients(speed);
                let k = lin.k;
                let (mut f, mut a, mut ad) = ([0.0; 3], [[0.0; 3]; 3], [[0.0; 3]; 3]);
                if e.nonlinear {
                    e.law.nonlinear_force(&d, &[0.0; 3], &mut f);
                    e.law.nonlinear_jacobian(&d, &[0.0; 3], &mut a, &mut ad);
                }
                let mut force = [0.0; 3];
                let (mut kt, mut ct) = ([[0.0; 3]; 3], [[0.0; 3]; 3]);
                for r in 0..3 {
                    if !axes[r] {
                        continue;
                    }
                    let mut fr = f[r];
                    for c in 0..3 {
                        if axes[c] {
                            fr += linear_scale * k[r][c] * d[c];
                            kt[r][c] = linear_scale * k[r][c] + a[r][c];
                            ct[r][c] = lin.c[r][c] + ad[r][c];
                        }
                    }
                    // 0 - fr: no -0 for an unloaded axis.
                    force[r] = 0.0 - fr;
                }
                crate::model::BearingReaction {
                    name: e.name.clone(),
                    deflection: d,
                    force,
                    tangent_stiffness: kt,
                    tangent_damping: ct,
                }
            })
            .collect()
    }

    /// Adds the tangent stiffness at the operating point `q` (velocity 0) and speed `speed`:
    /// `sum B^T (k + d f_nl / d delta (B q, 0)) B`.
    pub fn add_tangent_stiffness(&self, speed: f64, q: &[f64], out: &mut impl DenseMut) {
        let zero = vec![0.0; q.len()];
        for e in &self.items {
            let kt = e.local_tangent_stiffness(speed, q, &zero);
            e.station.add_congruence(&kt, out);
        }
    }

    /// Checks that the model is restrained at the operating point `q` (velocity 0): the
    /// symmetric part of `K_own + K_t(q)` must be positive definite (Cholesky, pivots below
    /// `1e-12` of the largest diagonal entry count as zero), where `K_own` is the model's own
    /// stiffness (`ndof x ndof`, e.g. a shaft's; `None` when the connections are the only
    /// restraint) and `K_t` the connections' [`Connections::add_tangent_stiffness`]. A
    /// contact law with clearance (zero tangent stiffness at rest) is thus legal where
    /// something else restrains the model.
    ///
    /// The error is at `wording.field`: "the {elements} leave the {model} free: its {dof}
    /// motion is not restrained by any stiffness", naming the first free DOF by `dof_names`,
    /// then the connections whose tangent stiffness is zero there, and, when `K_own` is
    /// `None`, that nothing but the connections restrains the model.
    pub fn check_restrained(
        &self,
        own_stiffness: Option<MatRef<'_, f64>>,
        speed: f64,
        q: &[f64],
        dof_names: &[String],
        wording: &RestraintWording<'_>,
    ) -> Result<()> {
        let n = dof_names.len();
        let mut kt = vec![vec![0.0; n]; n];
        if let Some(own) = own_stiffness {
            assert!(
                own.nrows() == n && own.ncols() == n,
                "own stiffness must be ndof x ndof"
            );
            for (i, row) in kt.iter_mut().enumerate() {
                for (j, v) in row.iter_mut().enumerate() {
                    *v = own[(i, j)];
                }
            }
        }
        self.add_tangent_stiffness(speed, q, &mut VecRows(&mut kt));
        let Some(j) = first_free_dof(&kt) else {
            return Ok(());
        };
        let zero_qd = vec![0.0; n];
        let zero: Vec<(&str, bool)> = self
            .items
            .iter()
            .filter(|c| {
                c.local_tangent_stiffness(speed, q, &zero_qd)
                    .iter()
                    .flatten()
                    .all(|v| *v == 0.0)
            })
            .map(|c| (c.name.as_str(), c.nonlinear))
            .collect();
        let RestraintWording {
            field,
            elements,
            model,
        } = *wording;
        let mut hint = String::new();
        let linear: Vec<&str> = zero.iter().filter(|z| !z.1).map(|z| z.0).collect();
        let contact: Vec<&str> = zero.iter().filter(|z| z.1).map(|z| z.0).collect();
        if !linear.is_empty() {
            hint += &format!(
                " ({elements} with all-zero stiffness: {})",
                linear.join(", ")
            );
        }
        if !contact.is_empty() {
            let at = if q.iter().all(|v| *v == 0.0) {
                "at rest".to_string()
            } else {
                "at the operating point".to_string()
            };
            hint += &format!(
                " ({elements} with zero tangent stiffness {at}, e.g. a clearance law: {})",
                contact.join(", ")
            );
            if own_stiffness.is_none() {
                hint += &format!(
                    "; nothing but its {elements} restrains the {model}, and a clearance law \
                     holds nothing {at}"
                );
            }
        }
        Err(Error::invalid(
            field,
            format!(
                "the {elements} leave the {model} free: its {} motion is not restrained by any \
                 stiffness{hint}",
                dof_names[j]
            ),
        ))
    }
}

impl<'a, S: StationMap> IntoIterator for &'a Connections<S> {
    type Item = &'a Connection<S>;
    type IntoIter = std::slice::Iter<'a, Connection<S>>;
    fn into_iter(self) -> Self::IntoIter {
        self.items.iter()
    }
}

/// How [`Connections::check_restrained`] words its error: the config `field`
/// (`model.bearings`), the plural noun of the `elements` (`bearings`) and the `model`
/// (`rotor`).
#[derive(Clone, Copy, Debug)]
pub struct RestraintWording<'a> {
    pub field: &'a str,
    pub elements: &'a str,
    pub model: &'a str,
}

struct VecRows<'a>(&'a mut [Vec<f64>]);

impl DenseMut for VecRows<'_> {
    #[inline]
    fn add_at(&mut self, i: usize, j: usize, v: f64) {
        self.0[i][j] += v;
    }
}

/// The first DOF at which the Cholesky factorization of the symmetric part of `k` meets a
/// pivot that is not clearly positive (NaN, or `<= 1e-12` of the largest diagonal entry), or
/// `None` when it is positive definite.
pub(crate) fn first_free_dof(k: &[Vec<f64>]) -> Option<usize> {
    let n = k.len();
    let mut a = vec![vec![0.0; n]; n];
    for i in 0..n {
        for j in 0..n {
            a[i][j] = 0.5 * (k[i][j] + k[j][i]);
        }
    }
    let scale = (0..n)
        .map(|i| a[i][i].abs())
        .fold(0.0, f64::max)
        .max(f64::MIN_POSITIVE);
    for j in 0..n {
        let mut d = a[j][j];
        for p in 0..j {
            d -= a[j][p] * a[j][p];
        }
        if d.is_nan() || d <= 1e-12 * scale {
            return Some(j);
        }
        let d = d.sqrt();
        a[j][j] = d;
        for i in j + 1..n {
            let mut s = a[i][j];
            for p in 0..j {
                s -= a[i][p] * a[j][p];
            }
            a[i][j] = s / d;
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::BearingCoefficients;
    use serde::{Deserialize, Serialize};

    /// A linear test law with full 3x3 `k`, `c`, and a cubic remainder `k3 delta_x^3` coupled
    /// into y (`f_nl = [k3 dx^3, 0.5 k3 dx^3, 0]`), for Jacobian checks.
    #[derive(Clone, Debug, Serialize, Deserialize)]
    struct TestLaw {
        k: [[f64; 3]; 3],
        c: [[f64; 3]; 3],
        k3: f64,
    }

    #[typetag::serde(name = "connection_test_law")]
    impl BearingLaw for TestLaw {
        fn validate(&self, _field: &str) -> Result<()> {
            Ok(())
        }
        fn coefficients(&self, _speed: f64) -> BearingCoefficients {
            BearingCoefficients {
                k: self.k,
                c: self.c,
            }
        }
        fn is_nonlinear(&self) -> bool {
            self.k3 != 0.0
        }
        fn nonlinear_force(&self, d: &[f64; 3], _dd: &[f64; 3], f: &mut [f64; 3]) {
            let x3 = self.k3 * d[0] * d[0] * d[0];
            *f = [x3, 0.5 * x3, 0.0];
        }
        fn nonlinear_jacobian(
            &self,
            d: &[f64; 3],
            _dd: &[f64; 3],
            j: &mut [[f64; 3]; 3],
            jd: &mut [[f64; 3]; 3],
        ) {
            let x2 = 3.0 * self.k3 * d[0] * d[0];
            *j = [[x2, 0.0, 0.0], [0.5 * x2, 0.0, 0.0], [0.0; 3]];
            *jd = [[0.0; 3]; 3];
        }
        fn with_damping(&self, c: [[f64; 3]; 3]) -> Option<Box<dyn BearingLaw>> {
            Some(Box::new(TestLaw { c, ..self.clone() }))
        }
        fn describe(&self) -> String {
            "test law".into()
        }
        fn clone_box(&self) -> Box<dyn BearingLaw> {
            Box::new(self.clone())
        }
    }

    /// A radial contact law with clearance `gap` (m): `f = k (|d| - gap) d / |d|` in the lateral
    /// plane for `|d| > gap`, else 0; no linear part, so its tangent stiffness at rest is 0.
    /// Takes no rule damping.
    #[derive(Clone, Debug, Serialize, Deserialize)]
    struct Clearance {
        k: f64,
        gap: f64,
    }

    #[typetag::serde(name = "connection_test_clearance")]
    impl BearingLaw for Clearance {
        fn validate(&self, _field: &str) -> Result<()> {
            Ok(())
        }
        fn coefficients(&self, _speed: f64) -> BearingCoefficients {
            BearingCoefficients::default()
        }
        fn is_nonlinear(&self) -> bool {
            true
        }
        fn nonlinear_force(&self, d: &[f64; 3], _dd: &[f64; 3], f: &mut [f64; 3]) {
            let r = d[0].hypot(d[1]);
            *f = [0.0; 3];
            if r > self.gap {
                let s = self.k * (r - self.gap) / r;
                f[0] = s * d[0];
                f[1] = s * d[1];
            }
        }
        fn nonlinear_jacobian(
            &self,
            d: &[f64; 3],
            _dd: &[f64; 3],
            j: &mut [[f64; 3]; 3],
            jd: &mut [[f64; 3]; 3],
        ) {
            *j = [[0.0; 3]; 3];
            *jd = [[0.0; 3]; 3];
            let r = d[0].hypot(d[1]);
            if r > self.gap {
                // d/dd [k (1 - gap/r) d] = k (1 - gap/r) I + k gap d d^T / r^3.
                let a = self.k * (1.0 - self.gap / r);
                let b = self.k * self.gap / (r * r * r);
                for p in 0..2 {
                    for q in 0..2 {
                        j[p][q] = b * d[p] * d[q] + if p == q { a } else { 0.0 };
                    }
                }
            }
        }
        fn describe(&self) -> String {
            "clearance".into()
        }
        fn clone_box(&self) -> Box<dyn BearingLaw> {
            Box::new(self.clone())
        }
    }

    fn diag(v: [f64; 3]) -> [[f64; 3]; 3] {
        [[v[0], 0.0, 0.0], [0.0, v[1], 0.0], [0.0, 0.0, v[2]]]
    }

    fn linear(k: [f64; 3]) -> Box<dyn BearingLaw> {
        Box::new(TestLaw {
            k: diag(k),
            c: [[0.0; 3]; 3],
            k3: 0.0,
        })
    }

    /// A random station on `ndof` coordinates: rows of 1 to 4 entries (so both the padded and
    /// the general path), DOFs possibly repeated within and across rows, axial row or not.
    fn random_station(seed: &mut u64, ndof: usize, axial: bool) -> Station {
        let row = |seed: &mut u64| -> Vec<(usize, f64)> {
            let n = 1 + (crate::test_uniform(seed) * 4.0) as usize;
            (0..n)
                .map(|_| {
                    let j = ((crate::test_uniform(seed) * ndof as f64) as usize).min(ndof - 1);
                    (j, 4.0 * crate::test_uniform(seed) - 2.0)
                })
                .collect()
        };
        let (x, y, z) = (row(seed), row(seed), row(seed));
        Station::new("s", ndof, &x, &y, axial.then_some(z.as_slice())).unwrap()
    }

    fn dense_b(s: &Station) -> [Vec<f64>; 3] {
        [s.dense_row(0), s.dense_row(1), s.dense_row(2)]
    }

    /// On seeded random stations, `B q`, the transpose `B^T f` and the congruence `B^T a B`
    /// (into both a faer matrix and an array) equal the dense products, to 1e-14 relative.
    #[test]
    fn sparse_station_equals_dense_products() {
        let mut seed = 0x5eed_0013u64;
        let mut padded = 0;
        for case in 0..200 {
            let ndof = 2 + case % 7;
            let st = random_station(&mut seed, ndof, case % 3 != 0);
            padded += st.padded.is_some() as usize;
            let b = dense_b(&st);
            let mut rnd = || 2.0 * crate::test_uniform(&mut seed) - 1.0;
            let q: Vec<f64> = (0..ndof).map(|_| rnd()).collect();
            let f = [rnd(), rnd(), rnd()];
            let mut a = [[0.0; 3]; 3];
            a.iter_mut().flatten().for_each(|v| *v = rnd());
            let tol = |x: f64| 1e-14 * x.abs().max(1.0) * 8.0;
            let d = st.deflection(&q);
            let qd: Vec<f64> = q.iter().map(|v| 0.5 - v).collect();
            let (d2, dd2) = st.deflection_pair(&q, &qd);
            assert_eq!(d, d2);
            assert_eq!(st.deflection(&qd), dd2);
            for r in 0..3 {
                let e: f64 = (0..ndof).map(|j| b[r][j] * q[j]).sum();
                assert!((d[r] - e).abs() <= tol(e), "case {case} row {r}");
            }
            let mut out = vec![0.5; ndof];
            st.add_transpose(&f, &mut out);
            for j in 0..ndof {
                let e = 0.5 + (0..3).map(|r| b[r][j] * f[r]).sum::<f64>();
                assert!((out[j] - e).abs() <= tol(e), "case {case} dof {j}");
            }
            let mut m = faer::Mat::<f64>::full(ndof, ndof, 0.25);
            st.add_congruence(&a, &mut m.as_mut());
            let mut arr = [[0.25; 8]; 8];
            st.add_congruence(&a, &mut arr);
            for i in 0..ndof {
                for j in 0..ndof {
                    let mut e = 0.25;
                    for r in 0..3 {
                        for c in 0..3 {
                            e += b[r][i] * a[r][c] * b[c][j];
                        }
                    }
                    assert!((m[(i, j)] - e).abs() <= tol(e), "case {case} ({i}, {j})");
                    assert_eq!(m[(i, j)], arr[i][j]);
                }
            }
        }
        // Both storage paths were exercised.
        assert!(padded > 20 && padded < 180, "{padded}");
    }

    /// A station refuses a DOF out of range and a non-finite coefficient, naming the field.
    #[test]
    fn station_refuses_bad_entries() {
        let e = Station::new("model.stations[2]", 4, &[(4, 1.0)], &[(1, 1.0)], None)
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("model.stations[2]: row x: DOF index 4"),
            "{e}"
        );
        let e = Station::new("s", 4, &[(0, 1.0)], &[(1, f64::NAN)], None)
            .unwrap_err()
            .to_string();
        assert!(e.contains("row y"), "{e}");
    }

    /// The tangent stiffness at an operating point equals the central difference of the
    /// connections' total restoring force `sum B^T (k B q + f_nl(B q, 0))`.
    #[test]
    fn tangent_stiffness_is_the_derivative_of_the_force() {
        let mut seed = 0x7a11u64;
        let ndof = 6;
        let mut set = Connections::new();
        for i in 0..3 {
            let st = random_station(&mut seed, ndof, i != 1);
            let mut k = [[0.0; 3]; 3];
            k.iter_mut()
                .flatten()
                .for_each(|v| *v = 1e6 * crate::test_uniform(&mut seed));
            let law: Box<dyn BearingLaw> = if i == 2 {
                Box::new(Clearance { k: 3e7, gap: 1e-5 })
            } else {
                Box::new(TestLaw {
                    k,
                    c: [[0.0; 3]; 3],
                    k3: 1e15,
                })
            };
            set.push(Connection::new(format!("c{i}"), st, law));
        }
        let force = |q: &[f64]| {
            let mut f = vec![0.0; ndof];
            let mut k = faer::Mat::<f64>::zeros(ndof, ndof);
            let mut c = faer::Mat::<f64>::zeros(ndof, ndof);
            set.add_linear(0.0, &mut k.as_mut(), &mut c.as_mut());
            for i in 0..ndof {
                for j in 0..ndof {
                    f[i] += k[(i, j)] * q[j];
                }
            }
            set.add_nonlinear_force(q, &vec![0.0; ndof], &mut f);
            f
        };
        let q: Vec<f64> = (0..ndof)
            .map(|_| 4e-4 * (crate::test_uniform(&mut seed) - 0.5))
            .collect();
        // The clearance station is in contact at q (else the check below is weaker).
        let d = set.iter().nth(2).unwrap().station.deflection(&q);
        assert!(d[0].hypot(d[1]) > 1.5e-5, "{d:?}");
        let mut kt = faer::Mat::<f64>::zeros(ndof, ndof);
        set.add_tangent_stiffness(0.0, &q, &mut kt.as_mut());
        let scale = (0..ndof).map(|i| kt[(i, i)].abs()).fold(0.0, f64::max);
        for j in 0..ndof {
            let h = 1e-9;
            let (mut qp, mut qm) = (q.clone(), q.clone());
            qp[j] += h;
            qm[j] -= h;
            let (fp, fm) = (force(&qp), force(&qm));
            for i in 0..ndof {
                let fd = (fp[i] - fm[i]) / (2.0 * h);
                assert!(
                    (fd - kt[(i, j)]).abs() <= 1e-6 * scale,
                    "K_t[{i}][{j}] = {} vs {fd}",
                    kt[(i, j)]
                );
            }
        }
        // The Jacobian of f_nl alone is the tangent minus the linear K.
        let (mut jq, mut jqd) = ([[0.0; 6]; 6], [[0.0; 6]; 6]);
        set.add_nonlinear_jacobian(&q, &vec![0.0; ndof], &mut jq, &mut jqd);
        let mut k = [[0.0; 6]; 6];
        set.add_linear(0.0, &mut k, &mut [[0.0; 6]; 6]);
        for i in 0..ndof {
            for j in 0..ndof {
                assert!((k[i][j] + jq[i][j] - kt[(i, j)]).abs() <= 1e-9 * scale);
                assert_eq!(jqd[i][j], 0.0);
            }
        }
    }

    fn jeffcott_station() -> Station {
        Station::new("s", 2, &[(0, 1.0)], &[(1, 1.0)], None).unwrap()
    }

    fn names() -> Vec<String> {
        vec!["x".into(), "y".into()]
    }

    const WORDING: RestraintWording<'static> = RestraintWording {
        field: "model.connections",
        elements: "connections",
        model: "model",
    };

    /// A clearance law is legal beside a stiff element or a model stiffness (a shaft), and
    /// refused alone, naming the free DOF and the clearance connection; in contact (a given
    /// operating point) it restrains.
    #[test]
    fn restraint_uses_the_tangent_stiffness() {
        let contact = || -> Box<dyn BearingLaw> { Box::new(Clearance { k: 1e8, gap: 1e-4 }) };
        let mut both = Connections::new();
        both.push(Connection::new("contact", jeffcott_station(), contact()));
        both.push(Connection::new(
            "spring",
            jeffcott_station(),
            linear([1e5, 1e5, 0.0]),
        ));
        both.check_restrained(None, 0.0, &[0.0; 2], &names(), &WORDING)
            .unwrap();
        let mut alone = Connections::new();
        alone.push(Connection::new("contact", jeffcott_station(), contact()));
        let e = alone
            .check_restrained(None, 0.0, &[0.0; 2], &names(), &WORDING)
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with(
                "model.connections: the connections leave the model free: its x motion is not \
                 restrained by any stiffness (connections with zero tangent stiffness at rest"
            ),
            "{e}"
        );
        assert!(e.contains(": contact)"), "{e}");
        assert!(
            e.contains("nothing but its connections restrains the model"),
            "{e}"
        );
        // A shaft stiffness restrains the model: the clearance law alone is then legal.
        let shaft = faer::mat![[2e6, -1e5], [-1e5, 2e6]];
        alone
            .check_restrained(Some(shaft.as_ref()), 0.0, &[0.0; 2], &names(), &WORDING)
            .unwrap();
        // A singular model stiffness (y free) plus the clearance law: y is named, and the
        // "nothing but" note is not claimed.
        let e = alone
            .check_restrained(
                Some(faer::mat![[1e6, 0.0], [0.0, 0.0]].as_ref()),
                0.0,
                &[0.0; 2],
                &names(),
                &WORDING,
            )
            .unwrap_err()
            .to_string();
        assert!(e.contains("its y motion"), "{e}");
        assert!(!e.contains("nothing but"), "{e}");
        // In contact along x (|d| > gap) the tangent is k (1 - gap/r) > 0 in y and k in x.
        alone
            .check_restrained(None, 0.0, &[3e-4, 0.0], &names(), &WORDING)
            .unwrap();
        // A linear element with zero stiffness is named as before.
        let mut zero = Connections::new();
        zero.push(Connection::new(
            "left",
            jeffcott_station(),
            linear([0.0; 3]),
        ));
        let e = zero
            .check_restrained(None, 0.0, &[0.0; 2], &names(), &WORDING)
            .unwrap_err()
            .to_string();
        assert!(
            e.ends_with("(connections with all-zero stiffness: left)"),
            "{e}"
        );
    }

    /// A law with an axial coefficient on a station without an axial DOF is refused, naming the
    /// law's field; the lateral ones are accepted.
    #[test]
    fn axial_law_on_a_lateral_station_is_refused() {
        let mut set = Connections::new();
        set.push(Connection::new(
            "b",
            jeffcott_station(),
            linear([1e6, 1e6, 0.0]),
        ));
        set.validate(|i| format!("model.bearings[{i}].law"))
            .unwrap();
        set.push(Connection::new(
            "a",
            jeffcott_station(),
            linear([1e6, 1e6, 5e5]),
        ));
        let e = set
            .validate(|i| format!("model.bearings[{i}].law"))
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("model.bearings[1].law.k: has a nonzero z entry, but the station has no axial (z) DOF"),
            "{e}"
        );
        // An off-diagonal coupling into z counts too (the damping matrix here).
        let mut c = [[0.0; 3]; 3];
        c[0][2] = 1.0;
        let law = TestLaw {
            k: diag([1.0, 1.0, 0.0]),
            c,
            k3: 0.0,
        };
        let e = law
            .validate_axes("f", [true, true, false])
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("f.c: has a nonzero z entry"), "{e}");
        law.validate_axes("f", [true; 3]).unwrap();
    }

    /// The damping rule gives every law `c = 2 zeta sqrt(m sum k_zz)` in all three directions
    /// through `with_rule_damping`; a law that refuses is named.
    #[test]
    fn damping_rule_goes_through_the_law() {
        let st = || Station::new("s", 3, &[(0, 1.0)], &[(1, 1.0)], Some(&[(2, 1.0)])).unwrap();
        let mut set = Connections::new();
        set.push(Connection::new("l", st(), linear([1.0, 2.0, 3e6])));
        set.push(Connection::new("r", st(), linear([1.0, 2.0, 5e6])));
        set.apply_damping_rule(0.02, 40.0, "model.damping_ratio", |i| format!("b[{i}]"))
            .unwrap();
        let c = 2.0 * 0.02 * (40.0f64 * 8e6).sqrt();
        for e in &set {
            assert_eq!(e.law().coefficients(0.0).c, diag([c; 3]));
        }
        set.push(Connection::new(
            "gap",
            st(),
            Box::new(Clearance { k: 1.0, gap: 1.0 }),
        ));
        let e = set
            .apply_damping_rule(0.02, 40.0, "model.damping_ratio", |i| format!("b[{i}].law"))
            .unwrap_err()
            .to_string();
        assert_eq!(e, "b[2].law: this law cannot take model.damping_ratio");
    }
}
