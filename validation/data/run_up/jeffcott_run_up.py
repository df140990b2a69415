"""Independent reference for whirl's run-up checks (validation/tests/run_up_lewis.rs).

The Jeffcott (Laval) rotor passing its critical speed at a constant angular acceleration
(Lewis 1932), in complex form z = (x + i y) / e, dimensionless time tau = omega_n t:

    z'' + 2 zeta z' + z = (nu^2 - i eta) exp(i phi),   nu = eta tau,   phi = eta tau^2 / 2

(eta = alpha / omega_n^2, nu = Omega / omega_n), from rest at nu = 0, integrated with scipy's
DOP853 (rtol 1e-11, atol 1e-13). Reported: the peak orbit radius max |z| (in units of the
eccentricity e), the speed ratio nu at that peak, and the ratio of the peak to the steady
resonance peak 1 / (2 zeta sqrt(1 - zeta^2)).

Also the near-resonance asymptotics of Lewis's solution (slowly varying envelope, derived in
README.md): the peak ratio is a universal function of kappa = zeta sqrt(pi / eta),

    R(kappa) = kappa max_u | int_{-inf}^u exp(-kappa (u - v)) exp(i pi v^2 / 2) dv |,

and the peak's speed nu_peak = 1 + u* sqrt(pi eta) (u* the maximiser), evaluated here by
integrating an ODE in u; undamped, max|z| = 0.5 sqrt(pi / eta) F_max with F_max the Cornu
spiral's largest distance from its start.

Run:  /work/venv/bin/python jeffcott_run_up.py  > reference.csv
"""
import sys
import numpy as np
from scipy.integrate import solve_ivp, quad
from scipy.special import fresnel


def exact(zeta, eta, nu_end=1.6):
    def f(tau, s):
        x, y, vx, vy = s
        nu = eta * tau
        ph = 0.5 * eta * tau * tau
        c, si = np.cos(ph), np.sin(ph)
        # (nu^2 - i eta)(c + i s) = nu^2 c + eta s + i (nu^2 s - eta c)
        fx = nu * nu * c + eta * si
        fy = nu * nu * si - eta * c
        return [vx, vy, fx - 2 * zeta * vx - x, fy - 2 * zeta * vy - y]

    tau_end = nu_end / eta
    # Dense sampling: 64 points per period (the orbit radius varies slowly; the peak is refined
    # on the envelope by a parabola through the three largest samples).
    n = int(tau_end / (2 * np.pi) * 64) + 1
    ts = np.linspace(0.0, tau_end, n)
    sol = solve_ivp(f, (0.0, tau_end), [0, 0, 0, 0], method="DOP853", rtol=1e-11,
                    atol=1e-13, t_eval=ts)
    r = np.hypot(sol.y[0], sol.y[1])
    k = int(np.argmax(r))
    return r[k], eta * ts[k]


def asymptotic(kappa):
    """R(kappa) and u* (kappa > 0), or for kappa = 0 the undamped F_max and u*."""
    us = np.linspace(-3.0, 6.0, 9001)
    if kappa == 0.0:
        S, C = fresnel(us)
        F = np.hypot(C + 0.5, S + 0.5)
        k = int(np.argmax(F))
        return F[k], us[k]
    # a(u) = int_{-inf}^u exp(-kappa (u - v) + i pi v^2 / 2) dv, by the ODE a' = -kappa a + e^{i pi u^2/2}
    # from far below (u0 = -60, starting from the quasi-steady value there).
    u0 = -60.0
    def g(u, s):
        ar, ai = s
        return [-kappa * ar + np.cos(np.pi * u * u / 2), -kappa * ai + np.sin(np.pi * u * u / 2)]
    # Quasi-steady start: a ~ e^{i pi u0^2/2} / (kappa + i pi u0).
    a0 = np.exp(1j * np.pi * u0 * u0 / 2) / (kappa + 1j * np.pi * u0)
    sol = solve_ivp(g, (u0, us[-1]), [a0.real, a0.imag], method="DOP853", rtol=1e-11,
                    atol=1e-14, t_eval=us)
    F = np.hypot(sol.y[0], sol.y[1]) * kappa
    k = int(np.argmax(F))
    return F[k], us[k]


if __name__ == "__main__":
    w = sys.stdout.write
    w("zeta,eta,kappa,peak_over_e_exact,nu_peak_exact,ratio_exact,ratio_asymptotic,nu_peak_asymptotic\n")
    for zeta, eta in [(0.0, 1e-3), (0.0, 1e-4), (0.01, 1e-4), (0.01, 1e-3), (0.05, 1e-3),
                      (0.05, 1e-4), (0.05, 1e-2), (0.1, 1e-3), (0.02, 4e-4)]:
        peak, nu = exact(zeta, eta)
        kappa = zeta * np.sqrt(np.pi / eta)
        R, u = asymptotic(kappa)
        nu_a = 1 + u * np.sqrt(np.pi * eta)
        if zeta == 0.0:
            # undamped: compare max|z| with 0.5 sqrt(pi/eta) F_max directly
            ratio_a_abs = 0.5 * np.sqrt(np.pi / eta) * R
            w(f"{zeta},{eta},{kappa},{peak:.8g},{nu:.8g},nan,{ratio_a_abs:.8g},{nu_a:.8g}\n")
            continue
        steady = 1 / (2 * zeta * np.sqrt(1 - zeta * zeta))
        w(f"{zeta},{eta},{kappa:.6g},{peak:.8g},{nu:.8g},{peak/steady:.8g},{R:.8g},{nu_a:.8g}\n")
        sys.stdout.flush()
