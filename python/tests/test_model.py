"""Direct calls on a Model equal the same analysis run from a config; dicts round-trip."""

import numpy as np
import pytest

import whirl

from conftest import EXAMPLES

UNB = EXAMPLES / "unbalance_response.toml"


def _same(a, b):
    assert list(a) == list(b)
    for k in a:
        if a[k].dtype == object:
            assert list(a[k]) == list(b[k]), k
        else:
            np.testing.assert_array_equal(a[k], b[k], err_msg=k)


def test_campbell_equals_the_config_run():
    m = whirl.Model(UNB)
    speeds = np.array([0.0, 500.0, 1000.0, 1300.0])
    c = m.campbell(speeds)
    np.testing.assert_array_equal(c["speed_rpm"], speeds)
    text = UNB.read_text().split("[[analyses]]")[0] + (
        '[[analyses]]\nname = "campbell"\ntype = "campbell"\nspeeds_rpm = [0.0, 500.0, 1000.0, 1300.0]\n'
    )
    _same(c, whirl.run(text).arrays["campbell"])
    # A closed form: the axial mode (mode 3 at rest) of the mass on two axial springs
    # k_z = 1e8 N/m, damped: f = sqrt(2 k_z / m) sqrt(1 - zeta^2) / (2 pi), to 1e-12 relative.
    wn = np.sqrt(2 * 1.0e8 / 5670.0)
    f3 = wn * np.sqrt(1 - c["zeta_3"][0] ** 2) / (2 * np.pi)
    assert c["f3_hz"][0] == pytest.approx(f3, rel=1e-12)
    assert list(c["whirl_1"]) [:1] == ["none"]


def test_unbalance_response_equals_the_example():
    m = whirl.Model(UNB)
    u = m.unbalance_response(
        {"start": 0.0, "stop": 3000.0, "step": 5.0},
        name="unbalance",
        operating_range_rpm=[900.0, 1300.0],
    )
    _same(u, whirl.run(UNB).arrays["unbalance"])


def test_time_response_returns_the_samples():
    m = whirl.Model(EXAMPLES / "paper_fig14.toml")
    t = m.time_response(
        t_end=0.2, output_step=1e-3, solver={"type": "dopri5", "rtol": 1e-9, "atol": 1e-12}
    )
    assert t["t_s"][0] == 0.0 and t["t_s"][-1] == pytest.approx(0.2, abs=1e-12)
    assert len(t["t_s"]) == 201
    assert all(np.isfinite(v).all() for k, v in t.items() if v.dtype != object)
    r = m.analysis("time_response", "orbit", t_end=0.2, output_step=1e-3, solver={"type": "rk4", "step": 1e-4})
    assert "orbit" in r and r.analyses["orbit"]["type"] == "time_response"


def test_a_dict_config_runs_as_its_file():
    cfg = whirl.load_config(UNB)
    a, b = whirl.run(cfg), whirl.run(UNB)
    for stem in b.arrays:
        assert a.file_bytes(stem + ".csv") == b.file_bytes(stem + ".csv")
    # numpy values are accepted in a dict.
    cfg["analyses"][0]["speeds_rpm"] = np.arange(0.0, 3001.0, 5.0)
    c = whirl.run(cfg)
    assert c.file_bytes("unbalance.csv") == b.file_bytes("unbalance.csv")
    assert "[[analyses]]" in whirl.to_toml(cfg)
