"""whirl.run's output directory, progress, the released GIL and Ctrl-C."""

import json
import os
import signal
import subprocess
import sys
import threading
import time

import pytest

import whirl

from conftest import EXAMPLES, ROOT

FIG7 = EXAMPLES / "paper_fig7.toml"


def test_out_writes_the_cli_files_and_lists_the_figures(tmp_path):
    r = whirl.run(EXAMPLES / "unbalance_response.toml", out=tmp_path)
    names = sorted(os.path.basename(p) for p in r.files)
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert names == sorted(summary["files"] + ["summary.json"])
    assert r.figures and all(f.endswith((".png", ".svg")) for f in r.figures)
    assert all(os.path.exists(f) for f in r.figures)
    # Without out nothing is written and there are no plots.
    r2 = whirl.run(EXAMPLES / "unbalance_response.toml")
    assert r2.files == [] and r2.figures == []
    assert not any(n.endswith(".png") for n in r2._raw_files)


def test_progress_reaches_a_callback_on_the_calling_thread():
    calls = []
    me = threading.get_ident()

    def cb(label, done, total):
        calls.append((label, done, total, threading.get_ident()))

    whirl.run(FIG7, progress=cb)
    assert calls, "no progress was reported"
    assert all(c[3] == me for c in calls)
    starts = [c for c in calls if c[0].startswith("analyses[")]
    assert starts and starts[0][2] == 2  # fig7: the Campbell diagram and the sweep
    sweep = [c for c in calls if c[0] == "sweep"]
    assert sweep and sweep[-1][1] == sweep[-1][2] == 6  # 6 speeds, the last reported


def test_the_gil_is_released_during_a_run():
    ticks = []
    stop = threading.Event()

    def tick():
        while not stop.is_set():
            ticks.append(1)
            time.sleep(0.001)

    th = threading.Thread(target=tick)
    th.start()
    t0 = time.monotonic()
    whirl.run(EXAMPLES / "paper_fig14.toml", progress=False)
    wall = time.monotonic() - t0
    stop.set()
    th.join()
    # A held GIL would let the ticker run only between the 50 ms polls; released, it ticks
    # about once a millisecond: at least a tenth of that is asserted (not a timing test: the
    # count is relative to the run's own wall time).
    assert len(ticks) > 0.1 * wall / 0.001 * 0.1, (len(ticks), wall)


CHILD = r"""
import sys, whirl
text = (
    open(sys.argv[1]).read()
    .replace("t_end = 24.0", "t_end = 1.0e5")
    .replace("output_step = 1.0e-4", "output_step = 0.1")
    # The default max_steps (1e6) takes about a second on a fast machine: the run would end
    # with that error before the signal. 1e12 steps is days.
    .replace("atol = 1.0e-12 }", "atol = 1.0e-12, max_steps = 1000000000000 }")
)
assert "max_steps = 1000000000000" in text
said = []
def progress(label, done, total):
    # The first report comes when the integration starts: only then is Ctrl-C sent.
    if not said:
        said.append(1)
        print("integrating", flush=True)
try:
    whirl.run(text, progress=progress)
    print("finished")
except KeyboardInterrupt:
    print("interrupted")
    whirl.run(sys.argv[2], progress=False)   # the flag was reset: the next run works
    print("next run ok")
"""


def test_ctrl_c_stops_a_run_and_the_next_one_runs():
    # A run of 1e5 s of the Fig. 14 rotor (hours); SIGINT after it started.
    p = subprocess.Popen(
        [sys.executable, "-c", CHILD, str(EXAMPLES / "paper_fig14.toml"), str(EXAMPLES / "unbalance_response.toml")],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    assert p.stdout.readline().strip() == "integrating", p.communicate(timeout=120)
    time.sleep(0.5)
    p.send_signal(signal.SIGINT)
    try:
        out, err = p.communicate(timeout=120)
    except subprocess.TimeoutExpired:
        p.kill()
        pytest.fail("the run did not stop on SIGINT")
    assert out.split() == ["interrupted", "next", "run", "ok"], (out, err)
