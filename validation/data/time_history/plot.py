"""docs/img/base_time_history.png: the record of examples/base_time_history.toml (top) and the
rotor's response (bottom: whirl's quake.csv, disk x and y, with the scipy reference's points).

    ./target/release/whirl run examples/base_time_history.toml --out /tmp/quake
    /work/venv/bin/python validation/data/time_history/plot.py /tmp/quake/quake.csv
"""
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.join(HERE, "..", "..", "..")


def main():
    out = pd.read_csv(sys.argv[1])
    rec = pd.read_csv(os.path.join(ROOT, "examples", "data", "synthetic_accelerogram.csv"), comment="#")
    ref = pd.read_csv(os.path.join(HERE, "reference.csv"), comment="#")
    fig, ax = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    ax[0].plot(rec["t"], rec["translation_x"], lw=0.6, label="base a_x")
    ax[0].plot(rec["t"], rec["translation_y"], lw=0.6, label="base a_y")
    ax[0].set_ylabel("acceleration (m/s²)")
    ax[0].set_title("Synthetic accelerogram (record as sampled; whirl applies it with baseline = rest)")
    ax[0].legend(loc="upper right")
    ax[1].plot(out["t_s"], out["x_m"] * 1e6, lw=0.6, label="whirl x (dop853)")
    ax[1].plot(out["t_s"], out["y_m"] * 1e6, lw=0.6, label="whirl y")
    step = 5
    ax[1].plot(ref["t_s"][::step], ref["x_m"][::step] * 1e6, "k.", ms=1.5, label="scipy DOP853 (every 50 ms)")
    ax[1].plot(ref["t_s"][::step], ref["y_m"][::step] * 1e6, "k.", ms=1.5)
    ax[1].axvline(10.0, color="grey", lw=0.5, ls="--")
    ax[1].set_xlabel("t (s)")
    ax[1].set_ylabel("disk displacement relative to the base (µm)")
    ax[1].legend(loc="upper right")
    fig.tight_layout()
    path = os.path.join(ROOT, "docs", "img", "base_time_history.png")
    fig.savefig(path, dpi=110)
    print(path)


if __name__ == "__main__":
    main()
