//! Pieces shared by the explicit Runge-Kutta codes after Hairer's `dopri5.f` and `dop853.f`
//! ([`crate::dopri5`], [`crate::dop853`]): the state-sized buffers, one stage update, the
//! initial-step heuristic `HINIT` and the checks of the step-control parameters.

use whirl_core::error::{require_non_negative, require_positive};
use whirl_core::solver::Problem;
use whirl_core::{Error, Result};

/// The step-control parameters both codes share (their params structs' fields of those names).
pub(crate) struct StepControl {
    pub rtol: f64,
    pub atol: f64,
    pub h_max: Option<f64>,
    pub h_min: f64,
    pub max_steps: u64,
    pub safety: f64,
    pub fac_min: f64,
    pub fac_max: f64,
    pub beta: f64,
}

impl StepControl {
    /// Checks every field; errors name `<field>.<name>`.
    pub fn validate(&self, field: &str) -> Result<()> {
        require_positive(&format!("{field}.rtol"), self.rtol)?;
        require_positive(&format!("{field}.atol"), self.atol)?;
        if let Some(h) = self.h_max {
            require_positive(&format!("{field}.h_max"), h)?;
        }
        require_non_negative(&format!("{field}.h_min"), self.h_min)?;
        if self.max_steps == 0 {
            return Err(Error::invalid(format!("{field}.max_steps"), "must be >= 1"));
        }
        if !(self.safety > 1e-4 && self.safety < 1.0) {
            return Err(Error::invalid(
                format!("{field}.safety"),
                format!("must lie in (1e-4, 1), got {}", self.safety),
            ));
        }
        if !(self.fac_min > 0.0 && self.fac_min <= 1.0) {
            return Err(Error::invalid(
                format!("{field}.fac_min"),
                format!("must lie in (0, 1], got {}", self.fac_min),
            ));
        }
        if !(self.fac_max >= 1.0 && self.fac_max.is_finite()) {
            return Err(Error::invalid(
                format!("{field}.fac_max"),
                format!("must be finite and >= 1, got {}", self.fac_max),
            ));
        }
        if !(0.0..=0.2).contains(&self.beta) {
            return Err(Error::invalid(
                format!("{field}.beta"),
                format!("must lie in [0, 0.2], got {}", self.beta),
            ));
        }
        Ok(())
    }
}

/// A state-sized buffer: `[f64; N]` (sizes known at compile time) or `Vec<f64>`.
pub(crate) trait StateBuf: AsRef<[f64]> + AsMut<[f64]> + 'static {
    fn zeros(n: usize) -> Self;
}
impl StateBuf for Vec<f64> {
    fn zeros(n: usize) -> Self {
        vec![0.0; n]
    }
}
impl<const N: usize> StateBuf for [f64; N] {
    fn zeros(n: usize) -> Self {
        debug_assert_eq!(n, N);
        [0.0; N]
    }
}

/// `out = y + h (a_1 k_1 + ... + a_S k_S)`, summed in the order of the Fortran codes. Inlined
/// into the step, where fixed-size storage makes every length a constant: unrolled, no bounds
/// checks, the sums in registers.
#[inline(always)]
pub(crate) fn stage<const S: usize>(
    out: &mut [f64],
    y: &[f64],
    h: f64,
    a: [f64; S],
    k: [&[f64]; S],
) {
    let n = out.len();
    let y = &y[..n];
    for i in 0..n {
        let mut s = a[0] * k[0][i];
        for j in 1..S {
            s += a[j] * k[j][i];
        }
        out[i] = y[i] + h * s;
    }
}

/// Hairer's initial step (`HINIT` of dopri5.f / dop853.f) for a method of order `order`: an
/// explicit Euler step of size `0.01 |y| / |f|` estimates the second derivative; then
/// `h^order max(|f|, |y''|) = 0.01`, at most 100 times the first guess and at most `h_max`.
/// One evaluation, at `t + h` into `f1` (`y1` is scratch); `f0 = f(t, y)`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn hinit(
    problem: &mut Problem<'_>,
    t: f64,
    y: &[f64],
    f0: &[f64],
    y1: &mut [f64],
    f1: &mut [f64],
    (atol, rtol): (f64, f64),
    h_max: f64,
    order: i32,
) -> Result<f64> {
    let n = y.len();
    let sk = |yi: f64| atol + rtol * yi.abs();
    let (mut dnf, mut dny) = (0.0, 0.0);
    for i in 0..n {
        let s = sk(y[i]);
        dnf += (f0[i] / s).powi(2);
        dny += (y[i] / s).powi(2);
    }
    let mut h = if dnf <= 1e-10 || dny <= 1e-10 {
        1e-6
    } else {
        (dny / dnf).sqrt() * 0.01
    };
    h = h.min(h_max);
    for i in 0..n {
        y1[i] = y[i] + h * f0[i];
    }
    problem.rhs(t + h, y1, f1)?;
    let mut der2 = 0.0;
    for i in 0..n {
        der2 += ((f1[i] - f0[i]) / sk(y[i])).powi(2);
    }
    let der2 = der2.sqrt() / h;
    let der12 = der2.abs().max(dnf.sqrt());
    let h1 = if der12 <= 1e-15 {
        (h * 1e-3).max(1e-6)
    } else {
        (0.01 / der12).powf(1.0 / order as f64)
    };
    Ok((100.0 * h).min(h1).min(h_max))
}

/// Starts stepper type `$stepper` with the state storage for `$problem.dim()`: fixed-size
/// arrays for the small even sizes of rotor models (unrolled loops), a `Vec` beyond.
macro_rules! start_sized {
    ($stepper:ident, $params:expr, $problem:expr, $t0:expr, $x0:expr, $t_end:expr) => {
        match $problem.dim() {
            2 => $stepper::<[f64; 2]>::start($params, $problem, $t0, $x0, $t_end),
            4 => $stepper::<[f64; 4]>::start($params, $problem, $t0, $x0, $t_end),
            6 => $stepper::<[f64; 6]>::start($params, $problem, $t0, $x0, $t_end),
            8 => $stepper::<[f64; 8]>::start($params, $problem, $t0, $x0, $t_end),
            10 => $stepper::<[f64; 10]>::start($params, $problem, $t0, $x0, $t_end),
            12 => $stepper::<[f64; 12]>::start($params, $problem, $t0, $x0, $t_end),
            14 => $stepper::<[f64; 14]>::start($params, $problem, $t0, $x0, $t_end),
            16 => $stepper::<[f64; 16]>::start($params, $problem, $t0, $x0, $t_end),
            _ => $stepper::<Vec<f64>>::start($params, $problem, $t0, $x0, $t_end),
        }
    };
}
pub(crate) use start_sized;
