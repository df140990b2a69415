"""The Fig. 14 case of fig14.py (same right-hand side, from rest, 2 s, rtol 1e-9, atol 1e-12)
integrated by scipy.integrate.ode('dop853'), with the step-control parameters of Hairer's
dop853.f (FAC1 = 0.333, FAC2 = 6, safety 0.9, beta 0; scipy's own default dfactor is 0.3).
Prints Hairer's counters IWORK(17..20) (NFCN, NSTEP, NACCPT, NREJCT), the Python call count
and the final state as JSON.

scipy's ode calls DOP853 with IOUT = 0 (IOUT = 1 with set_solout), never IOUT = 2: the three
dense-output stages per accepted step are never computed, so NFCN is the count without dense
output; with it dop853.f would spend NFCN + 3 NACCPT ("nfcn_with_dense_output").

Which scipy matters: up to 1.14 `_dop` is Hairer's Fortran dop853.f (f2py, libgfortran);
scipy 1.17.1's is a C translation whose step rejection reads `h / min(facc1, facc1 / safe)`
where dop853.f has `H/MIN(FACC1,FAC11/SAFE)` (every rejected step is cut by 1/FAC1), so it
takes another step sequence. The reference count is the Fortran one:

    python3 -m venv /tmp/venv-scipy114 && /tmp/venv-scipy114/bin/pip install scipy==1.14.1
    /tmp/venv-scipy114/bin/python benches/scipy/fig14_dop853.py > validation/data/fig14_scipy_dop853.json
    /work/venv/bin/python benches/scipy/fig14_dop853.py > validation/data/fig14_scipy_1_17_1_dop853_c.json
"""
import json
import os
import sys
import time

import numpy as np
import scipy
from scipy.integrate import _dop, ode

import fig14


def backend():
    """'Fortran dop853.f' when scipy's _dop links libgfortran, else 'C translation'."""
    path = _dop.__file__
    with open(path, "rb") as fh:
        blob = fh.read()
    return "Fortran dop853.f (f2py)" if b"libgfortran" in blob else "C translation of dop853.f"


def main():
    t_end = float(sys.argv[1]) if len(sys.argv) > 1 else 2.0
    fig14.CALLS = 0
    r = ode(fig14.rhs).set_integrator(
        "dop853", rtol=1e-9, atol=1e-12, nsteps=10**7, dfactor=0.333, ifactor=6.0, safety=0.9, beta=0.0
    )
    r.set_initial_value(np.zeros(10), 0.0)
    t0 = time.perf_counter()
    y = r.integrate(t_end)
    wall = time.perf_counter() - t0
    nfcn, nstep, naccpt, nrejct = (int(v) for v in r._integrator.iwork[16:20])
    print(json.dumps({
        "solver": "scipy.integrate.ode('dop853') with dop853.f's FAC1 = 0.333, FAC2 = 6",
        "scipy": scipy.__version__,
        "backend": backend(),
        "t_end": t_end,
        "rtol": 1e-9,
        "atol": 1e-12,
        "successful": r.successful(),
        "rhs_evaluations": nfcn,
        "python_rhs_calls": fig14.CALLS,
        "steps": nstep,
        "accepted_steps": naccpt,
        "rejected_steps": nrejct,
        "rhs_evaluations_with_dense_output": nfcn + 3 * naccpt,
        "wall_time_s": wall,
        "x_final": y.tolist(),
    }, indent=1))


if __name__ == "__main__":
    main()
