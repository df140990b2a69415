"""Independent integration of examples/base_time_history.toml by scipy, the reference for
validation/tests/base_time_history_scipy.rs.

The linear rigid rotor of the paper's Table 1 (spec /work/shared/spec/rigid-rotor-on-moving-base.md
sections 2-3, restated here as benches/scipy/fig14.py restates it: M = diag(m, m, m, Idd, Idd),
bearing K and C from delta = B q with the paper's damping rule c = 2 zeta sqrt(m (k_left +
k_right)) per axis, G from Omega Ipd) on a base translating in x and y with the recorded
acceleration a_b(t): M q'' + (C + G) q' + K q = -m [a_bx, a_by, 0, 0, 0] (spec section 3,
F_b,t = -m a_b for a pure translation).

a_b(t) is scipy's CubicSpline(t, a, bc_type="natural") of each column of
examples/data/synthetic_accelerogram.csv, baseline-corrected as whirl's baseline = "rest": the
cubic P(tau) = c2 tau^2 + c3 tau^3 that matches the spline's double and single integrals
(PPoly.antiderivative, zero at the first sample) at the record's end is subtracted, so the
acceleration becomes spline(t) - (2 c2 + 6 c3 tau). Zero after the record (t > 10 s).

solve_ivp(method="DOP853", rtol=1e-10, atol=1e-15) from rest over [0, 10] s, restarted at the
record's end (the one discontinuity of the forcing) over [10, 11] s; it steps across the spline's
knots under its own error control. Writes reference.csv: t_s and the four lateral DOFs every 10 ms.

    /work/venv/bin/python validation/data/time_history/scipy_reference.py
"""
import json
import math
import os

import numpy as np
import scipy
from scipy.integrate import solve_ivp
from scipy.interpolate import CubicSpline

HERE = os.path.dirname(os.path.abspath(__file__))
RECORD = os.path.join(HERE, "..", "..", "..", "examples", "data", "synthetic_accelerogram.csv")

M_DISK, IDD, IPD = 5670.0, 3550.0, 7100.0
K1, ZETA = 1e8, 0.005
POSITIONS = (-0.33, 0.67)
OMEGA = 1000.0 * 2.0 * math.pi / 60.0
T_END = 11.0


def b_matrix(s):
    return np.array([[1.0, 0, 0, 0, s], [0, 1.0, 0, -s, 0], [0, 0, 1.0, 0, 0]])


BS = [b_matrix(s) for s in POSITIONS]
C_BEARING = 2.0 * ZETA * math.sqrt(M_DISK * (K1 + K1))
M = np.diag([M_DISK, M_DISK, M_DISK, IDD, IDD])
K = sum(B.T @ (K1 * np.eye(3)) @ B for B in BS)
C = sum(B.T @ (C_BEARING * np.eye(3)) @ B for B in BS)
G = np.zeros((5, 5))
G[3, 4], G[4, 3] = OMEGA * IPD, -OMEGA * IPD
MINV = np.linalg.inv(M)
D = C + G


def corrected(t, a):
    """The natural spline of a with the 'rest' baseline: a callable acceleration."""
    cs = CubicSpline(t, a, bc_type="natural")
    v = cs.antiderivative(1)
    u = cs.antiderivative(2)
    span = t[-1] - t[0]
    ub, vb = float(u(t[-1])), float(v(t[-1]))
    c2 = (3.0 * ub - vb * span) / span**2
    c3 = (vb * span - 2.0 * ub) / span**3

    def acc(tt):
        if tt < t[0] or tt > t[-1]:
            return 0.0
        tau = tt - t[0]
        return float(cs(tt)) - (2.0 * c2 + 6.0 * c3 * tau)

    return acc


def main():
    data = np.loadtxt(RECORD, delimiter=",", comments="#", skiprows=5)
    t, ax, ay = data[:, 0], data[:, 1], data[:, 2]
    acc_x, acc_y = corrected(t, ax), corrected(t, ay)

    def rhs(tt, x):
        q, v = x[:5], x[5:]
        f = np.array([-M_DISK * acc_x(tt), -M_DISK * acc_y(tt), 0.0, 0.0, 0.0])
        return np.concatenate([v, MINV @ (f - D @ v - K @ q)])

    grid = np.round(np.arange(0, int(round(T_END / 0.01)) + 1) * 0.01, 10)
    rows, nfev = [], 0
    x0 = np.zeros(10)
    for a, b in [(0.0, t[-1]), (t[-1], T_END)]:
        ts = grid[(grid >= a) & (grid <= b)]
        if rows and ts.size and ts[0] == rows[-1][0]:
            ts = ts[1:]
        r = solve_ivp(rhs, (a, b), x0, method="DOP853", rtol=1e-10, atol=1e-15, t_eval=ts)
        assert r.success, r.message
        nfev += r.nfev
        rows.extend([ti, *r.y[[0, 1, 3, 4], k]] for k, ti in enumerate(r.t))
        x0 = r.y[:, -1] if r.t[-1] == b else solve_ivp(rhs, (a, b), x0, method="DOP853", rtol=1e-10, atol=1e-15).y[:, -1]
    with open(os.path.join(HERE, "reference.csv"), "w") as f:
        f.write(f"# scipy {scipy.__version__} solve_ivp DOP853 rtol 1e-10 atol 1e-15, {nfev} evaluations; scipy_reference.py\n")
        f.write("t_s,x_m,y_m,theta_x_rad,theta_y_rad\n")
        for row in rows:
            f.write(",".join(f"{v:.15e}" for v in row) + "\n")
    peaks = np.max(np.abs(np.array(rows)[:, 1:]), axis=0)
    print(json.dumps({"rows": len(rows), "nfev": nfev, "peaks": peaks.tolist()}))


if __name__ == "__main__":
    main()
