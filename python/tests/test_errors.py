"""Config errors raise whirl.ConfigError (a ValueError) whose message is the CLI's one line for
the same config (asserted equal), naming the field; run failures raise whirl.WhirlError."""

import pytest

import whirl

from conftest import EXAMPLES, cli_error

BASE = (EXAMPLES / "unbalance_response.toml").read_text()


def _write(tmp_path, text, name="bad.toml"):
    p = tmp_path / name
    p.write_text(text)
    return p


CASES = {
    "negative_mass": (BASE.replace("mass = 5670.0", "mass = -1.0"), "model.mass"),
    "unknown_field": (BASE.replace("damping_ratio = 0.005", "damping_ratio = 0.005\nstifness = 3.0"), "stifness"),
    "unknown_law": (BASE.replace('type = "linear"', 'type = "linearr"', 1), "law.type"),
    "bad_range": (BASE.replace("step = 5.0", "step = -5.0"), "analyses[0].speeds_rpm"),
    "bad_analysis_field": (BASE.replace("operating_range_rpm = [900.0, 1300.0]", "operating_range_rpm = [1300.0, 900.0]"), "analyses[0].operating_range_rpm"),
    "duplicate_name": (BASE + '\n[[analyses]]\nname = "unbalance"\ntype = "campbell"\nspeeds_rpm = [0.0]\n', "analyses[1].name"),
    "over_budget": (BASE.replace("step = 5.0", "step = 1.0e-6"), "analyses[0].speeds_rpm"),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_a_config_error_is_the_cli_line(case, tmp_path):
    text, field = CASES[case]
    path = _write(tmp_path, text)
    expected = cli_error("run", path, "--out", tmp_path / "out")
    assert field in expected, expected
    with pytest.raises(whirl.ConfigError) as e:
        whirl.run(path, progress=False)
    assert str(e.value) == expected
    assert isinstance(e.value, ValueError)
    # The same text given as a string names "<string>" instead of the path; the rest is equal.
    with pytest.raises(whirl.ConfigError) as e2:
        whirl.run(text, progress=False)
    assert str(e2.value) == expected.replace(str(path), "<string>")
    # check() refuses it too, with the same line.
    with pytest.raises(whirl.ConfigError) as e3:
        whirl.check(path)
    assert str(e3.value) == expected
    assert not (tmp_path / "out").exists()


def test_a_missing_file_is_a_config_error(tmp_path):
    missing = tmp_path / "nope.toml"
    expected = cli_error("run", missing, "--out", tmp_path / "out")
    with pytest.raises(whirl.ConfigError) as e:
        whirl.run(missing)
    assert str(e.value) == expected
    assert "no such file or directory" in str(e.value)


def test_a_dict_error_names_the_field():
    cfg = whirl.load_config(EXAMPLES / "unbalance_response.toml")
    cfg["model"]["mass"] = -1.0
    with pytest.raises(whirl.ConfigError, match=r"model\.mass: must be a finite number > 0, got -1"):
        whirl.run(cfg)
    cfg["model"]["mass"] = float("nan")
    with pytest.raises(whirl.ConfigError, match="finite"):
        whirl.run(cfg)
    cfg["model"]["mass"] = None
    with pytest.raises(whirl.ConfigError, match="config dict"):
        whirl.run(cfg)


def test_a_solver_failure_is_a_whirl_error_naming_the_time():
    text = (EXAMPLES / "paper_fig14.toml").read_text().replace(
        "rtol = 1.0e-9, atol = 1.0e-12", "rtol = 1.0e-9, atol = 1.0e-12, max_steps = 50"
    )
    with pytest.raises(whirl.WhirlError) as e:
        whirl.run(text, progress=False)
    assert not isinstance(e.value, whirl.ConfigError)
    assert "max_steps = 50" in str(e.value) and "failed at t =" in str(e.value)


def test_model_errors_name_the_field():
    with pytest.raises(whirl.ConfigError, match=r"model\.mass"):
        whirl.Model(BASE.replace("mass = 5670.0", "mass = 0.0"))
    m = whirl.Model(EXAMPLES / "unbalance_response.toml")
    with pytest.raises(whirl.ConfigError, match=r"analyses\[0\]\.speeds_rpm"):
        m.campbell({"start": 0.0, "stop": 100.0, "step": -1.0})
