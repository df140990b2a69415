"""A parameter study of the paper's rotor on Dask: bearing stiffness x unbalance.

Each case is the El-Saeidy & Sticher (2010) Table 1 rotor (examples/unbalance_response.toml)
with both bearings' stiffness k (all three axes; the damping rule's c follows it) and both
eccentricities e changed, and two analyses: the Campbell diagram (0 to 3000 rpm, step 100) and
the unbalance response (0 to 3000 rpm, step 10, with its API 684 peak figures). A case returns
a few numbers (the first critical speed, the disk's peak amplitude, its amplification factor,
the separation-margin verdict), so the study is 1000 small tasks.

The cases run on a Dask cluster of worker *processes* (each calls ``whirl.run``, which releases
the GIL; the package imports in every worker). By default a ``LocalCluster`` with one worker per
core; ``--scheduler tcp://host:8786`` runs the same code on an existing scheduler (``dask
scheduler`` on one machine, ``dask worker tcp://host:8786`` on each of the others, whirl
installed on all of them): only the address changes. The single-process throughput is measured
first on ``--serial`` cases, then the whole study on the cluster, and both are printed.

    python python/examples/parameter_study_dask.py                  # 1000 cases, LocalCluster
    python python/examples/parameter_study_dask.py --cases 100 --workers 2
    python python/examples/parameter_study_dask.py --scheduler tcp://10.0.0.5:8786

Measured once (``--cases 1000 --serial 100 --workers 2``) on the 2-core development machine
under a load average of 13-20 from other jobs: single process about 9.0 cases/s, LocalCluster of
2 processes 7.3 cases/s (0.81x): on one machine a single run already uses every core (rayon
inside whirl), so the cluster pays only for more machines. docs/python.md says more.
"""

from __future__ import annotations

import argparse
import copy
import os
import pathlib
import time

import numpy as np

import whirl

ROOT = pathlib.Path(__file__).resolve().parents[2]
BASE = whirl.load_config(ROOT / "examples" / "unbalance_response.toml")


def case_config(k: float, e: float) -> dict:
    """The paper's rotor with bearing stiffness k (N/m, every axis) and eccentricity e (m)."""
    cfg = copy.deepcopy(BASE)
    cfg["model"]["eccentricity"] = [e, e]
    for b in cfg["model"]["bearings"]:
        b["law"] = {"type": "linear", "k": [k, k, k]}
    cfg["analyses"] = [
        {"name": "campbell", "type": "campbell", "speeds_rpm": {"start": 0.0, "stop": 3000.0, "step": 100.0}},
        {
            "name": "unbalance",
            "type": "unbalance_response",
            "speeds_rpm": {"start": 0.0, "stop": 3000.0, "step": 10.0},
            "operating_range_rpm": [900.0, 1300.0],
        },
    ]
    return cfg


def run_case(k: float, e: float) -> dict:
    """One case: its inputs and a few figures from the two analyses' summaries."""
    r = whirl.run(case_config(k, e), progress=False)
    crit = r.analyses["campbell"]["critical_speeds"]
    peaks = r.analyses["unbalance"]["peaks"]["disk"]
    top = max(peaks, key=lambda p: p["major_m"]) if peaks else None
    return {
        "k_N_per_m": k,
        "eccentricity_m": e,
        "first_critical_rpm": crit[0]["speed_rpm"] if crit else float("nan"),
        "peak_speed_rpm": top["critical_speed_rpm"] if top else float("nan"),
        "peak_major_m": top["major_m"] if top else float("nan"),
        "amplification_factor": top["amplification_factor"] if top else float("nan"),
        "margin_verdict": (top.get("separation_margin") or {}).get("verdict") if top else None,
    }


def cases(n: int):
    """n (k, e) pairs on a grid: k log-spaced 5e7 to 5e8 N/m, e 2e-5 to 2e-4 m."""
    nk = int(np.ceil(np.sqrt(n)))
    ne = int(np.ceil(n / nk))
    ks = np.geomspace(5e7, 5e8, nk)
    es = np.linspace(2e-5, 2e-4, ne)
    return [(float(k), float(e)) for k in ks for e in es][:n]


def main():
    p = argparse.ArgumentParser(description="bearing stiffness x unbalance study on Dask")
    p.add_argument("--cases", type=int, default=1000)
    p.add_argument("--serial", type=int, default=50, help="cases run in this process first, for the single-process throughput")
    p.add_argument("--scheduler", default=None, help="address of an existing Dask scheduler (tcp://host:8786); default a LocalCluster")
    p.add_argument("--workers", type=int, default=os.cpu_count() or 2, help="LocalCluster worker processes")
    args = p.parse_args()
    from dask.distributed import Client, LocalCluster

    todo = cases(args.cases)
    t0 = time.perf_counter()
    serial = [run_case(k, e) for k, e in todo[: args.serial]]
    t_serial = time.perf_counter() - t0
    rate_serial = len(serial) / t_serial
    print(f"single process: {len(serial)} cases in {t_serial:.2f} s = {rate_serial:.1f} cases/s")

    if args.scheduler:
        client, cluster = Client(args.scheduler), None
    else:
        cluster = LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True, dashboard_address=None)
        client = Client(cluster)
    try:
        n_workers = len(client.scheduler_info()["workers"])
        # Warm the workers (import whirl, first run) outside the timing.
        client.gather(client.map(run_case, *zip(*todo[:n_workers]), pure=False))
        t0 = time.perf_counter()
        futures = client.map(run_case, [k for k, _ in todo], [e for _, e in todo], pure=False)
        results = client.gather(futures)
        t_dask = time.perf_counter() - t0
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    rate_dask = len(results) / t_dask
    print(
        f"dask ({n_workers} worker processes): {len(results)} cases in {t_dask:.2f} s = {rate_dask:.1f} cases/s, "
        f"{rate_dask / rate_serial:.2f}x the single process"
    )
    # The cluster's results equal the single process's on the cases both ran.
    assert results[: len(serial)] == serial, "the cluster's results differ from the single process's"
    crit = np.array([r["first_critical_rpm"] for r in results])
    fail = sum(1 for r in results if r["margin_verdict"] == "fail")
    print(f"first critical speed {np.nanmin(crit):.0f} to {np.nanmax(crit):.0f} rpm; separation margin failed in {fail} of {len(results)} cases")


if __name__ == "__main__":
    main()
