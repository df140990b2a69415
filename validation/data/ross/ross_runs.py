"""The peer of benches/examples/fe_rotor_runs.rs: ROSS's Campbell of rotor_example() at 51
speeds or its run_unbalance_response at 1000 speeds, N times on fresh rotors, after one warm-up
call (numba's JIT), for counting with perf stat:

    perf stat -e instructions:u,task-clock /work/venv-ross/bin/python ross_runs.py campbell 3
    perf stat -e instructions:u,task-clock /work/venv-ross/bin/python ross_runs.py campbell 0

(the difference over 3 is one call).
"""
import sys
import warnings

warnings.filterwarnings("ignore")
import numpy as np
import ross as rs

kind, runs = sys.argv[1], int(sys.argv[2])
w51 = np.linspace(0, 10000, 51) * np.pi / 30
w1000 = np.linspace(0, 10000, 1000) * np.pi / 30


def call(speeds_c, speeds_u):
    r = rs.rotor_example()
    if kind == "campbell":
        r.run_campbell(speeds_c)
    else:
        r.run_unbalance_response([2], [1e-4], [0.0], speeds_u)


call(w51[:3], w1000[:3])  # warm-up: numba JIT, imports
for _ in range(runs):
    call(w51, w1000)
print(kind, runs)
