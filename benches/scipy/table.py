"""Prints the side-by-side table of `benches/compare.sh` from criterion's estimates (median)
and the peers' JSON files, all in the target directory given as the first argument."""
import json
import os
import sys

TARGET = sys.argv[1]
CRIT = os.path.join(TARGET, "criterion")


def crit(path, baseline="new"):
    """Median of a criterion bench (s), or None when it was not run."""
    f = os.path.join(CRIT, path, baseline, "estimates.json")
    if not os.path.exists(f):
        return None
    with open(f) as fh:
        return json.load(fh)["median"]["point_estimate"] * 1e-9


def load(name):
    f = os.path.join(TARGET, name)
    if not os.path.exists(f):
        return {}
    with open(f) as fh:
        return json.load(fh)


def fmt_t(t):
    if t is None:
        return "-"
    for unit, s in (("s", 1.0), ("ms", 1e-3), ("us", 1e-6), ("ns", 1e-9)):
        if t >= s:
            return f"{t / s:.3g} {unit}"
    return f"{t:.3g} s"


counts = load("fig14_counts.json")
peers = load("fig14_peers.json")
numpy = load("campbell_numpy.json")

ours = crit("fig14_2s/whirl_dopri5")
rows = [
    ("Fig. 14, 2 s, whirl dopri5 (rtol 1e-9, atol 1e-12)", ours, counts.get("whirl_dopri5", {}).get("rhs_evaluations")),
    ("Fig. 14, whirl rk4 (same accuracy, step in RESULTS.md)", crit("fig14_2s/whirl_rk4"), counts.get("whirl_rk4", {}).get("rhs_evaluations")),
    ("Fig. 14, whirl newmark (same accuracy)", crit("fig14_2s/whirl_newmark"), counts.get("whirl_newmark", {}).get("rhs_evaluations")),
    ("Fig. 14, ode_solvers Dopri5 (same RHS)", crit("fig14_2s/ode_solvers_dopri5"), counts.get("ode_solvers_dopri5", {}).get("rhs_evaluations")),
]
ours_dop853 = crit("fig14_2s/whirl_dop853")
if ours_dop853 is not None:
    rows.insert(1, ("Fig. 14, 2 s, whirl dop853 (rtol 1e-9, atol 1e-12)", ours_dop853,
                    counts.get("whirl_dop853", {}).get("rhs_evaluations")))
for name, v in peers.items():
    if "rhs_evaluations" in v:
        rows.append((f"Fig. 14, {name}", v["wall_time_s"], v["rhs_evaluations"]))
print(f"{'case':62} {'wall':>10} {'evals':>8} {'per eval':>10} {'ratio to ours':>14}")
for name, t, ev in rows:
    ratio = f"{t / ours:.3g}x" if (t and ours) else "-"
    per = fmt_t(t / ev) if (t and ev) else "-"
    print(f"{name:62} {fmt_t(t):>10} {ev if ev is not None else '-':>8} {per:>10} {ratio:>14}")

# whirl dop853 against scipy's DOP853 codes (the peers that exist in fig14_peers.json).
if ours_dop853 is not None:
    for name in ("scipy solve_ivp DOP853", "scipy ode('dop853')"):
        t = peers.get(name, {}).get("wall_time_s")
        if t:
            print(f"whirl dop853 vs {name}: {fmt_t(ours_dop853)} vs {fmt_t(t)}, ratio {t / ours_dop853:.3g}x")

rhs = crit("fig14_rhs")
rhs_dep = crit("fig14_rhs_dependent")
print()
print(f"bare RHS (whirl): {fmt_t(rhs)} independent evaluations, {fmt_t(rhs_dep)} each on the previous "
      f"one's output; python RHS: {fmt_t(peers.get('python rhs per call', {}).get('wall_time_s'))}")
ev = counts.get("whirl_dopri5", {}).get("rhs_evaluations")
if rhs and ev and ours:
    print(f"dopri5 run / (evaluations x bare RHS) = {ours / (ev * rhs):.3f} (independent)"
          + (f", {ours / (ev * rhs_dep):.3f} (dependent)" if rhs_dep else ""))

camp = crit("campbell_1301_speeds")
camp1 = crit("campbell_1301_speeds", "threads1")
np_t = numpy.get("wall_time_s")
print()
print(f"{'Campbell 1301 speeds':62} {'wall':>10} {'':>8} {'ratio to ours':>14}")
for name, t in (("whirl, all threads", camp), ("whirl, RAYON_NUM_THREADS=1", camp1), ("numpy eigvals loop", np_t)):
    ratio = f"{t / camp:.3g}x" if (t and camp) else "-"
    print(f"{name:62} {fmt_t(t):>10} {'':>8} {ratio:>14}")

sw, sw1 = crit("fig7_sweep/6_speeds_x_5901_frequencies"), crit("fig7_sweep/6_speeds_x_5901_frequencies", "threads1")
print()
print(f"Fig. 7 sweep: {fmt_t(sw)} all threads, {fmt_t(sw1)} one thread"
      + (f", speed-up {sw1 / sw:.2f}x" if sw and sw1 else ""))
if camp and camp1:
    print(f"Campbell speed-up on all threads vs one: {camp1 / camp:.2f}x")

hb = crit("hb_fold/fold_curve_h5_stability_false")
fold = load("hb_fold_points.json")
if hb and fold:
    tm = crit(f"hb_fold/time_march_dopri5_every_{fold['stride']}th_point")
    if tm:
        full = tm * fold["points"] / fold["marched"]
        print()
        print(f"HB fold curve ({fold['points']} points, H = 5): {fmt_t(hb)}; time-marching "
              f"{fold['marched']} of them: {fmt_t(tm)}, scaled to all {fold['points']}: {fmt_t(full)}; "
              f"ratio {full / hb:.0f}x")

        hbs = crit("hb_fold/fold_curve_h5_stability_true")
        if hbs:
            print(f"  with Hill stability at every point: {fmt_t(hbs)}, ratio {full / hbs:.0f}x")

for suffix, what in (("", "without"), ("_stability", "with")):
    lat = crit(f"hb_fold/lateral_curves_4_speeds{suffix}")
    lat1 = crit(f"hb_fold/lateral_curves_4_speeds{suffix}", "threads1")
    if lat:
        print(f"HB lateral curves at 4 speeds (speeds_rpm, examples/hb_speeds.toml {what} stability): "
              f"{fmt_t(lat)} all threads, {fmt_t(lat1)} one thread"
              + (f", speed-up {lat1 / lat:.2f}x" if lat1 else ""))

