"""Side-by-side peers on the Fig. 14 case (the right-hand side of fig14.py): scipy
solve_ivp RK45 and DOP853, integrate.ode('dopri5') (Hairer's dopri5.f) and ode('dop853')
(dop853.f's FAC1 = 0.333, FAC2 = 6; a C translation in scipy >= 1.15, see fig14_dop853.py), all at rtol 1e-9,
atol 1e-12, 2 s from rest. Prints one JSON object: per solver the wall time (best of
`repeats`), the right-hand-side evaluations and |x(2 s)|.

    /work/venv/bin/python benches/scipy/fig14_peers.py [repeats]
"""
import json
import sys
import time

import numpy as np
from scipy.integrate import ode, solve_ivp

import fig14

RTOL, ATOL, T_END = 1e-9, 1e-12, 2.0


def run_ivp(method):
    fig14.CALLS = 0
    sol = solve_ivp(fig14.rhs, (0.0, T_END), np.zeros(10), method=method, rtol=RTOL, atol=ATOL)
    assert sol.success, sol.message
    return fig14.CALLS, sol.y[:, -1]


def run_ode(name="dopri5", **params):
    fig14.CALLS = 0
    r = ode(fig14.rhs).set_integrator(name, rtol=RTOL, atol=ATOL, nsteps=10**7, **params)
    r.set_initial_value(np.zeros(10), 0.0)
    y = r.integrate(T_END)
    assert r.successful()
    return fig14.CALLS, y


def timed(f, repeats):
    best, out = float("inf"), None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = f()
        best = min(best, time.perf_counter() - t0)
    return best, out


def main():
    repeats = int(sys.argv[1]) if len(sys.argv) > 1 else 3
    res = {}
    for name, f in [
        ("scipy solve_ivp RK45", lambda: run_ivp("RK45")),
        ("scipy solve_ivp DOP853", lambda: run_ivp("DOP853")),
        ("scipy ode('dopri5') (Hairer dopri5.f)", run_ode),
        ("scipy ode('dop853')", lambda: run_ode("dop853", dfactor=0.333, ifactor=6.0)),
    ]:
        wall, (calls, y) = timed(f, repeats)
        res[name] = {"wall_time_s": wall, "rhs_evaluations": calls, "x_final_q0": y[0]}
    # The bare right-hand side in Python, per call.
    x = np.array([1.2e-5, -0.8e-5, 1e-7, 2e-6, -3e-6, 1.3e-3, 0.9e-3, 1e-5, 2e-4, -1e-4])
    n = 20000
    t0 = time.perf_counter()
    for i in range(n):
        fig14.rhs(i * 1e-6, x)
    res["python rhs per call"] = {"wall_time_s": (time.perf_counter() - t0) / n}
    print(json.dumps(res, indent=1))


if __name__ == "__main__":
    main()
