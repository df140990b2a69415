"""Plot of the large-roll rapier cross-check (docs/large-rotations.md).

Input: the CSV that validation/tests/crosscheck_large_roll.rs writes when WHIRL_LARGE_ROLL_CSV
names a path (t_s, then per signal <name>_rapier_m, <name>_finite_m, <name>_linearised_m).
Usage: python plot.py large_roll.csv ../../../docs/img/large_roll.png
"""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import pandas as pd

src, out = sys.argv[1], sys.argv[2]
d = pd.read_csv(src)
t = d["t_s"]
fig, axes = plt.subplots(3, 1, figsize=(10, 9), sharex=True)
for ax, name in zip(axes[:2], ["disk.y", "right.y"]):
    r = d[f"{name}_rapier_m"] * 1e6
    ax.plot(t, r, color="k", lw=2.2, label="rapier (dt = 5e-5 s)")
    ax.plot(t, d[f"{name}_finite_m"] * 1e6, color="tab:blue", lw=1.0, ls="--",
            label='ODE, base_kinematics = "finite"')
    ax.plot(t, d[f"{name}_linearised_m"] * 1e6, color="tab:red", lw=1.0,
            label='ODE, base_kinematics = "linearised"')
    ax.set_ylabel(f"{name} (um)")
    ax.grid(alpha=0.3)
    ax.legend(loc="lower right", fontsize=8)
ax = axes[2]
for name, c in [("disk.y", "tab:blue"), ("right.y", "tab:green")]:
    r = d[f"{name}_rapier_m"]
    ax.plot(t, (d[f"{name}_finite_m"] - r) * 1e6, color=c, lw=1.0, ls="--",
            label=f"{name}: finite - rapier")
    ax.plot(t, (d[f"{name}_linearised_m"] - r) * 1e6, color=c, lw=1.0,
            label=f"{name}: linearised - rapier")
lo = min(ax.get_ylim()[0], -1.0)
ax.set_ylim(1.35 * lo, 0.1 * abs(lo))
ax.set_ylabel("ODE - rapier (um)")
ax.set_xlabel("t (s)")
ax.grid(alpha=0.3)
ax.legend(loc="lower right", fontsize=8, ncol=2)
fig.suptitle("Table 1 rotor at rest, base roll 20 deg about Xb at 0.5 Hz, gravity (0, -9.81, 0)")
fig.tight_layout()
fig.savefig(out, dpi=100)
