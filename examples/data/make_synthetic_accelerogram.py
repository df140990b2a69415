"""Writes examples/data/synthetic_accelerogram.csv: a synthetic two-component horizontal ground
acceleration (m/s^2) for `base_time_history` examples and tests, 10 s at 200 Hz (2001 samples).

Each component is seeded Gaussian white noise filtered by the Kanai-Tajimi ground filter
(Kanai 1957; Tajimi 1960; e.g. Clough & Penzien, Dynamics of Structures, 2nd ed., section 24-4):

    H(s) = (2 zeta_g w_g s + w_g^2) / (s^2 + 2 zeta_g w_g s + w_g^2),  w_g = 2 pi 2.5 rad/s, zeta_g = 0.6

(zero-order hold at the sample rate, scipy.signal.lsim), modulated by a Saragoni-Hart-like
envelope e(t) = (t / 2)^2 exp(2 (1 - t / 2)) (peak at 2 s), tapered to exactly zero over the
last 1 s by a half cosine, and scaled to a peak ground acceleration of 3 m/s^2 (about 0.3 g) on x
and 2 m/s^2 on y. The first and last samples are exactly 0. Numbers only; comment lines start
with '#'. Public domain (synthetic; no recorded event).

    /work/venv/bin/python examples/data/make_synthetic_accelerogram.py
"""
import os

import numpy as np
from scipy import signal

FS, DURATION = 200.0, 10.0
WG, ZG = 2.0 * np.pi * 2.5, 0.6
PGA = {"translation_x": 3.0, "translation_y": 2.0}
SEEDS = {"translation_x": 20260101, "translation_y": 20260102}


def component(seed, pga, t):
    rng = np.random.default_rng(seed)
    w = rng.standard_normal(t.size)
    kt = signal.lti([2.0 * ZG * WG, WG**2], [1.0, 2.0 * ZG * WG, WG**2])
    _, a, _ = signal.lsim(kt, w, t, interp=False)
    env = (t / 2.0) ** 2 * np.exp(2.0 * (1.0 - t / 2.0))
    taper = np.where(t > DURATION - 1.0, 0.5 * (1.0 + np.cos(np.pi * (t - (DURATION - 1.0)))), 1.0)
    a = a * env * taper
    a[0] = a[-1] = 0.0
    return a * pga / np.max(np.abs(a))


def main():
    t = np.arange(int(round(FS * DURATION)) + 1) / FS
    cols = {k: component(SEEDS[k], PGA[k], t) for k in PGA}
    out = os.path.join(os.path.dirname(os.path.abspath(__file__)), "synthetic_accelerogram.csv")
    with open(out, "w") as f:
        f.write("# Synthetic horizontal ground acceleration (m/s^2), 200 Hz, 10 s: Kanai-Tajimi\n")
        f.write("# filtered white noise (w_g = 2 pi 2.5 rad/s, zeta_g = 0.6), Saragoni-Hart envelope,\n")
        f.write("# PGA 3 m/s^2 on x, 2 m/s^2 on y. Written by make_synthetic_accelerogram.py (seeds\n")
        f.write("# 20260101, 20260102). Public domain.\n")
        f.write("t," + ",".join(cols) + "\n")
        for i, ti in enumerate(t):
            f.write(f"{ti:.3f}," + ",".join(f"{cols[k][i]:.9e}" for k in cols) + "\n")


if __name__ == "__main__":
    main()
