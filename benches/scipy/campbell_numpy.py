"""Campbell diagram of the paper's Table 1 rotor with numpy: 0..1300 rpm at 1 rpm (1301 eigvals
calls on the 10x10 state matrix, one thread: numpy without threaded BLAS at 10x10), the peer of `cargo bench -p whirl-benches --bench linear`
(`campbell_1301_speeds`). Prints the wall time (best of 5) and a check value."""
import time

import numpy as np

m, idd, ipd = 5670.0, 3550.0, 7100.0
k, ll, lr = 1e8, 0.33, 0.67
K = np.zeros((5, 5))
for s in (-ll, lr):
    B = np.array([[1, 0, 0, 0, s], [0, 1, 0, -s, 0], [0, 0, 1, 0, 0]], dtype=float)
    K += B.T @ (k * np.eye(3)) @ B
M = np.diag([m, m, m, idd, idd])
Minv = np.linalg.inv(M)


def campbell():
    out = []
    for rpm in range(1301):
        om = rpm * 2 * np.pi / 60
        G = np.zeros((5, 5))
        G[3, 4], G[4, 3] = om * ipd, -om * ipd
        A = np.block([[np.zeros((5, 5)), np.eye(5)], [-Minv @ K, -Minv @ G]])
        lam = np.linalg.eigvals(A)
        out.append(np.sort(lam.imag[lam.imag > 0]) / (2 * np.pi))
    return out


def main():
    import json
    import sys

    best = min((lambda t0: (campbell(), time.perf_counter() - t0)[1])(time.perf_counter()) for _ in range(5))
    f = campbell()
    if "--json" in sys.argv:
        print(json.dumps({"wall_time_s": best, "f_1000rpm_hz": np.round(f[1000], 5).tolist()}))
    else:
        print(f"numpy campbell 1301 speeds: {best * 1e3:.2f} ms (best of 5); f at 1000 rpm: {np.round(f[1000], 5)}")


if __name__ == "__main__":
    main()
