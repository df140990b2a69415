//! Newton's method on the harmonic-balance residual at a fixed parameter, with the exact
//! Jacobian of [`HbSystem::residual_jacobian`]. Workspaces are sized once ([`Newton::new`]);
//! an iteration allocates nothing.

use super::aft::HbSystem;
use super::linsolve::{Lu, LuKind};
use super::NewtonParams;
use faer::Mat;
use whirl_core::{Error, Result};

/// What a converged Newton solve did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NewtonStats {
    pub iterations: usize,
    /// `||R|| / ||P F||` at the solution.
    pub relative_residual: f64,
}

/// The residual scale: `||P F||`, or `||A x||` when there is no forcing.
pub fn residual_scale(sys: &mut HbSystem, x: &[f64]) -> f64 {
    let f = norm(sys.forcing());
    if f > 0.0 {
        return f;
    }
    let a = sys.linear_part();
    let ax: f64 = (0..a.nrows())
        .map(|i| {
            let s: f64 = (0..a.ncols()).map(|j| a[(i, j)] * x[j]).sum();
            s * s
        })
        .sum();
    ax.sqrt().max(f64::MIN_POSITIVE)
}

pub fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// Newton workspaces for systems of size `nd`.
#[derive(Debug)]
pub struct Newton {
    r: Vec<f64>,
    jac: Mat<f64>,
    lu: Lu,
    /// The uncoupled blocks of the Jacobian ([`HbSystem::dof_blocks`]).
    labels: Vec<usize>,
}

impl Newton {
    pub fn new(nd: usize, lu: LuKind) -> Self {
        Newton {
            r: vec![0.0; nd],
            jac: Mat::zeros(nd, nd),
            lu: Lu::new(nd, lu),
            labels: vec![0; nd],
        }
    }

    /// Solves `R(x) = 0` from the initial guess in `x`. Converged when `||R|| <= tol ||P F||`.
    /// On failure the error reports the iterations and the residual reached.
    pub fn solve(
        &mut self,
        sys: &mut HbSystem,
        x: &mut [f64],
        params: &NewtonParams,
        context: &str,
    ) -> Result<NewtonStats> {
        let scale = residual_scale(sys, x);
        let mut best = f64::INFINITY;
        for it in 0..=params.max_iterations {
            sys.residual_jacobian(x, &mut self.r, self.jac.as_mut());
            let rel = norm(&self.r) / scale;
            if !rel.is_finite() {
                return Err(Error::numerical(
                    context,
                    format!("Newton diverged: the residual is not finite after {it} iterations"),
                ));
            }
            best = best.min(rel);
            if rel <= params.tolerance {
                return Ok(NewtonStats {
                    iterations: it,
                    relative_residual: rel,
                });
            }
            if it == params.max_iterations {
                break;
            }
            sys.dof_blocks(&mut self.labels);
            if !self
                .lu
                .solve_blocks_in_place(self.jac.as_ref(), &mut self.r, Some(&self.labels))
            {
                return Err(Error::numerical(
                    context,
                    format!(
                        "the harmonic-balance Jacobian is singular after {it} Newton iterations \
                         (relative residual {rel:.3e})"
                    ),
                ));
            }
            for (xi, di) in x.iter_mut().zip(&self.r) {
                *xi -= di;
            }
        }
        sys.residual(x, &mut self.r);
        Err(Error::numerical(
            context,
            format!(
                "Newton did not converge in {} iterations: relative residual ||R||/||F|| = {:.3e} \
                 (best {:.3e}), tolerance {:.1e}; try more newton_iterations, more harmonics, or \
                 a continuation from the linear solution",
                params.max_iterations,
                norm(&self.r) / scale,
                best,
                params.tolerance
            ),
        ))
    }
}
