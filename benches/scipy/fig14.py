"""Side-by-side: the Fig. 14 case (El-Saeidy & Sticher 2010; whirl's
validation/src/time_domain.rs::fig14) integrated by Hairer's dopri5.f through
scipy.integrate.ode('dopri5'), with the same right-hand side as whirl's first-order form.

Rigid rotor, Table 1 data, cubic bearings k1 = 1e8 N/m, k3 = 1e16 N/m^3 on all axes of both
bearings, the paper's damping rule at zeta = 0.005, unbalance at 1000 rpm, from rest, 2 s,
rtol 1e-9, atol 1e-12. Prints the evaluation and step counts (and the final state) as JSON.

    python3 -m venv /work/venv && /work/venv/bin/pip install -r benches/scipy/requirements.txt
    /work/venv/bin/python benches/scipy/fig14.py
"""
import json
import math
import sys
import time

import numpy as np
from scipy.integrate import ode

M_DISK, IDD, IPD = 5670.0, 3550.0, 7100.0
EA, EB = 1e-4, 1e-4
K1, K3, ZETA = 1e8, 1e16, 0.005
POSITIONS = (-0.33, 0.67)          # left, right bearing (m from the disk)
OMEGA = 1000.0 * 2.0 * math.pi / 60.0


def b_matrix(s):
    """delta = B q for a bearing at axial position s (spec section 2)."""
    return np.array([[1.0, 0, 0, 0, s], [0, 1.0, 0, -s, 0], [0, 0, 1.0, 0, 0]])


BS = [b_matrix(s) for s in POSITIONS]
C_BEARING = 2.0 * ZETA * math.sqrt(M_DISK * (K1 + K1))   # paper's rule, every axis
M = np.diag([M_DISK, M_DISK, M_DISK, IDD, IDD])
K = sum(B.T @ (K1 * np.eye(3)) @ B for B in BS)
C = sum(B.T @ (C_BEARING * np.eye(3)) @ B for B in BS)
G = np.zeros((5, 5))
G[3, 4], G[4, 3] = OMEGA * IPD, -OMEGA * IPD
MINV = np.linalg.inv(M)
D = C + G
CALLS = 0


def rhs(t, x):
    global CALLS
    CALLS += 1
    q, v = x[:5], x[5:]
    s, c = math.sin(OMEGA * t), math.cos(OMEGA * t)
    f = np.array([M_DISK * OMEGA**2 * (EA * c - EB * s), M_DISK * OMEGA**2 * (EA * s + EB * c), 0, 0, 0])
    for B in BS:
        f -= B.T @ (K3 * (B @ q) ** 3)
    a = MINV @ (f - D @ v - K @ q)
    return np.concatenate([v, a])


def main():
    t_end = float(sys.argv[1]) if len(sys.argv) > 1 else 2.0
    r = ode(rhs).set_integrator("dopri5", rtol=1e-9, atol=1e-12, nsteps=10**7)
    r.set_initial_value(np.zeros(10), 0.0)
    t0 = time.perf_counter()
    y = r.integrate(t_end)
    wall = time.perf_counter() - t0
    print(json.dumps({
        "solver": "scipy.integrate.ode('dopri5') = Hairer dopri5.f",
        "scipy": __import__("scipy").__version__,
        "t_end": t_end,
        "rtol": 1e-9,
        "atol": 1e-12,
        "successful": r.successful(),
        "rhs_evaluations": CALLS,
        "wall_time_s": wall,
        "x_final": y.tolist(),
    }, indent=1))


if __name__ == "__main__":
    main()
