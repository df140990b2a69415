"""The package on Dask workers (processes): a small parameter study equals the single-process
results exactly."""

import numpy as np
import pytest

import whirl

from conftest import EXAMPLES

distributed = pytest.importorskip("dask.distributed")


def _case(base, k, e):
    cfg = {**base, "model": dict(base["model"])}
    cfg["model"]["eccentricity"] = [e, e]
    cfg["model"]["bearings"] = [
        {**b, "law": {"type": "linear", "k": [k, k, k]}} for b in base["model"]["bearings"]
    ]
    cfg["analyses"] = [
        {"name": "campbell", "type": "campbell", "speeds_rpm": {"start": 0.0, "stop": 3000.0, "step": 250.0}},
        {"name": "unbalance", "type": "unbalance_response", "speeds_rpm": {"start": 0.0, "stop": 3000.0, "step": 50.0}},
    ]
    return cfg


def test_a_small_study_on_a_local_cluster_equals_one_process():
    base = whirl.load_config(EXAMPLES / "unbalance_response.toml")
    cases = [_case(base, k, e) for k in (2.5e7, 5e7, 1e8, 2e8) for e in (5e-5, 1e-4)]
    local = [whirl.run(c, progress=False) for c in cases]
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster, distributed.Client(cluster) as client:
        futures = client.map(whirl.run, cases, progress=False, pure=False)
        remote = client.gather(futures)
    assert len(remote) == 8
    for a, b in zip(local, remote):
        for stem in ("campbell", "unbalance"):
            assert a.file_bytes(stem + ".csv") == b.file_bytes(stem + ".csv")
            for col in a.arrays[stem]:
                x, y = a.arrays[stem][col], b.arrays[stem][col]
                if x.dtype == object:
                    assert list(x) == list(y)
                else:
                    np.testing.assert_array_equal(x, y)
        assert a.analyses["unbalance"]["peaks"] == b.analyses["unbalance"]["peaks"]
    # The study varies what it says: a stiffer bearing raises the first critical speed.
    crit = [r.analyses["unbalance"]["peaks"]["disk"][0]["critical_speed_rpm"] for r in local[::2]]
    assert crit == sorted(crit) and crit[0] < crit[-1]
