# %% [markdown]
# # whirl vs scipy on the paper's Fig. 14 case, and a Campbell diagram
#
# The El-Saeidy & Sticher (2010) Table 1 rotor on cubic bearings (k1 = 1e8 N/m,
# k3 = 1e16 N/m^3 on every axis, zeta = 0.005 by the paper's damping rule) under its mass
# unbalance at 1000 rpm (`examples/paper_fig14.toml`). whirl integrates it with its
# Dormand-Prince 5(4); here scipy's `solve_ivp` (DOP853) integrates the same equations, written
# out below from the model's specification (`/work/shared/spec/rigid-rotor-on-moving-base.md`,
# sections 2-3), from the same initial state (the linear steady state), and the two orbits are
# compared sample by sample. Then the Campbell diagram of the same rotor on its linearised
# bearings, with matplotlib.
#
# Run it as a script (`python python/examples/fig14_vs_scipy.py [--out DIR]`) or cell by cell
# (`# %%` cells: VS Code, Spyder, Jupytext). Needs numpy, scipy, matplotlib. It writes
# `fig14_vs_scipy.png` and `campbell.png` into DIR (default: the working directory).
#
# Measured (this script): over the last 0.8 s (13 revolutions, 8001 samples) the largest
# difference of the disk's x and y is 1.25e-9 and 1.16e-9 of the orbit's amplitude (5.54e-5 m),
# i.e. below 7e-14 m; the script asserts < 1e-6.

# %%
import argparse
import pathlib
import sys

import numpy as np
from scipy.integrate import solve_ivp

import whirl

ROOT = pathlib.Path(__file__).resolve().parents[2]
parser = argparse.ArgumentParser(description=__doc__)
parser.add_argument("--out", default=".", help="directory for the PNGs")
args, _ = parser.parse_known_args()
out = pathlib.Path(args.out)
out.mkdir(parents=True, exist_ok=True)

# %% [markdown]
# ## whirl: the Fig. 14 config, a shorter window
# The example integrates 24 s (400 revolutions) to show the steady state; 4 s suffice for the
# comparison (the linear steady state is a close start). Same solver settings as the example.

# %%
model = whirl.Model(ROOT / "examples" / "paper_fig14.toml")
T_END, T_FROM, STEP = 4.0, 3.2, 1.0e-4
w = model.time_response(
    t_end=T_END,
    output_from=T_FROM,
    output_step=STEP,
    initial_state={"type": "linear_steady_state"},
    solver={"type": "dopri5", "rtol": 1e-9, "atol": 1e-12},
    name="orbit",
)
t = w["t_s"]
print(f"whirl: {len(t)} samples from {t[0]} s to {t[-1]} s")

# %% [markdown]
# ## The same equations for scipy (spec sections 2-3)
# M q'' + (C + G) q' + K q + f_nl(q) = F_u(t), q = [x, y, z, theta_x, theta_y];
# bearings at s = -0.33 m (left) and +0.67 m (right), delta_i = B_i q, f = k1 delta + k3 delta^3 +
# c delta', c = 2 zeta sqrt(m (k1z_left + k1z_right)) on every axis (the paper's damping rule).

# %%
m, Idd, Ipd = 5670.0, 3550.0, 7100.0
ea = eb = 1.0e-4
Omega = 1000.0 * 2 * np.pi / 60
k1, k3, zeta = 1.0e8, 1.0e16, 0.005
c = 2 * zeta * np.sqrt(m * (k1 + k1))
positions = (-0.33, 0.67)


def B(s):
    return np.array([[1, 0, 0, 0, s], [0, 1, 0, -s, 0], [0, 0, 1, 0, 0]], dtype=float)


Bs = [B(s) for s in positions]
M = np.diag([m, m, m, Idd, Idd])
K = sum(b.T @ (k1 * np.eye(3)) @ b for b in Bs)
C = sum(b.T @ (c * np.eye(3)) @ b for b in Bs)
G = np.zeros((5, 5))
G[3, 4], G[4, 3] = Omega * Ipd, -Omega * Ipd
Minv = np.linalg.inv(M)
Fc = m * Omega**2 * np.array([ea, eb, 0, 0, 0])
Fs = m * Omega**2 * np.array([-eb, ea, 0, 0, 0])


def rhs(time, state):
    q, qd = state[:5], state[5:]
    fnl = sum(b.T @ (k3 * (b @ q) ** 3) for b in Bs)
    f = Fc * np.cos(Omega * time) + Fs * np.sin(Omega * time)
    qdd = Minv @ (f - (C + G) @ qd - K @ q - fnl)
    return np.concatenate([qd, qdd])


# The linear steady state (spec section 4, the harmonic solve at Omega) as the initial state.
A = np.block([[K - Omega**2 * M, Omega * (C + G)], [-Omega * (C + G), K - Omega**2 * M]])
qc, qs = np.split(np.linalg.solve(A, np.concatenate([Fc, Fs])), 2)
x0 = np.concatenate([qc, Omega * qs])
sol = solve_ivp(rhs, (0.0, T_END), x0, method="DOP853", rtol=1e-11, atol=1e-14, t_eval=t, dense_output=False)
assert sol.success, sol.message
print(f"scipy: {sol.nfev} evaluations")

# %% [markdown]
# ## The comparison

# %%
amp = max(np.abs(w["x_m"]).max(), np.abs(w["y_m"]).max())
dx = np.abs(w["x_m"] - sol.y[0]).max() / amp
dy = np.abs(w["y_m"] - sol.y[1]).max() / amp
print(f"largest difference / amplitude: x {dx:.2e}, y {dy:.2e} (amplitude {amp:.4e} m)")
assert dx < 1e-6 and dy < 1e-6, "whirl and scipy disagree"

# %%
import matplotlib

matplotlib.use("Agg") if "ipykernel" not in sys.modules else None
import matplotlib.pyplot as plt

fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.5))
ax1.plot(w["x_m"] * 1e3, w["y_m"] * 1e3, lw=2.5, label="whirl (dopri5)")
ax1.plot(sol.y[0] * 1e3, sol.y[1] * 1e3, "--", lw=1.2, label="scipy solve_ivp (DOP853)")
ax1.set_xlabel("x (mm)")
ax1.set_ylabel("y (mm)")
ax1.set_aspect("equal", adjustable="datalim")
ax1.set_title("Fig. 14 case: disk orbit, 1000 rpm, cubic bearings")
ax1.legend(loc="lower right", fontsize=8)
ax2.semilogy(t, np.abs(w["x_m"] - sol.y[0]) + 1e-30, lw=0.8, label="|x_whirl - x_scipy|")
ax2.semilogy(t, np.abs(w["y_m"] - sol.y[1]) + 1e-30, lw=0.8, label="|y_whirl - y_scipy|")
ax2.set_xlabel("t (s)")
ax2.set_ylabel("difference (m)")
ax2.set_title(f"largest difference {max(dx, dy):.1e} of the amplitude")
ax2.legend(fontsize=8)
fig.tight_layout()
fig.savefig(out / "fig14_vs_scipy.png", dpi=110)
print("wrote", out / "fig14_vs_scipy.png")

# %% [markdown]
# ## The Campbell diagram (whirl), with matplotlib
# The same rotor with its bearings linearised about q = 0 (k1), 0 to 3000 rpm.

# %%
speeds = np.arange(0.0, 3001.0, 25.0)
cb = model.campbell(speeds)
fig, ax = plt.subplots(figsize=(7, 5))
n_modes = sum(1 for k in cb if k.startswith("f") and k.endswith("_hz"))
for i in range(1, n_modes + 1):
    f, wh = cb[f"f{i}_hz"], cb[f"whirl_{i}"]
    ax.plot(speeds, f, color=f"C{i - 1}", lw=1, label=f"mode {i}")
    fwd, bwd = wh == "forward", wh == "backward"
    ax.plot(speeds[fwd], f[fwd], "^", color=f"C{i - 1}", ms=3)
    ax.plot(speeds[bwd], f[bwd], "o", mfc="none", color=f"C{i - 1}", ms=3)
ax.plot(speeds, speeds / 60.0, "k--", lw=1, label="1x")
ax.set_xlabel("rotor speed (rpm)")
ax.set_ylabel("natural frequency (Hz)")
ax.set_title("Campbell diagram (triangles forward, circles backward whirl)")
ax.set_ylim(0, 70)
ax.legend(fontsize=8, loc="upper left")
fig.tight_layout()
fig.savefig(out / "campbell.png", dpi=110)
print("wrote", out / "campbell.png")
