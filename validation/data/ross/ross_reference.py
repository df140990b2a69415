"""ROSS 2.3 reference numbers for whirl's FE rotor (issue 14) and its unbalance response (issue 15).

Run with the peer venv (ROSS is never a dependency of whirl):

    /work/venv-ross/bin/python validation/data/ross/ross_reference.py [--timing]

Writes, next to this file:

- rotor_example.json: ross.rotor_example() (6 steel elements of 0.25 m, od 0.05 m; disks at nodes
  2 and 4 from geometry; bearings at nodes 0 and 6, kxx 1e6, kyy 8e5 N/m, no damping).
- stepped_rotor.json: the hollow stepped rotor built in `stepped_rotor()` below (four segments,
  11 elements, three disks, two bearings with cross-coupled stiffness and damping).
- timing.json (with --timing): ROSS's run_campbell of rotor_example() at 51 speeds and
  run_unbalance_response at 1000 speeds, best of 3.

Each rotor's JSON holds, at 0, 1000, 3000, 5000 rpm, the modes of `run_modal(speed,
num_modes=2 * N_MODES_ALL, sparse=False)` (the full scipy eig, so no ARPACK tolerance enters;
ROSS's default sparse=True gives the same values, recorded as `max_rel_diff_sparse`): per mode
the damped natural frequency (Hz, Im(lambda)/2pi), |lambda| (Hz), zeta, log decrement, ROSS's
whirl label and mode type, in ROSS's order (ascending damped frequency); the lateral modes
apart (`lateral`, the ones whirl's 4-DOF-per-node model has); at 0 and 3000 rpm the complex
shapes of the first 8 lateral modes at every node's x, y, theta_x (ROSS alpha), theta_y (ROSS
beta), scaled so that the largest |x| or |y| entry is 1 + 0i. And the unbalance response from
`run_unbalance_response` over 0..10000 rpm (101 speeds): the complex amplitude X (re, im) of
every node's x and y, |X| and the phase lag mod(-arg X, 360) in [0, 360), such that
d(t) = |X| cos(Omega t - lag) for an unbalance m e at angle a giving the force
m e Omega^2 (cos(Omega t + a), sin(Omega t + a)). ROSS's own phase (ForcedResponseResults.
data_phase) is 360 - mod(arg X, 360), the same lag in (0, 360]; `ross_probe_check` records it
for one node to show this.
"""
import argparse
import json
import os
import sys
import time
import warnings

warnings.filterwarnings("ignore")

import numpy as np
import ross as rs
from ross.materials import Material, steel

HERE = os.path.dirname(os.path.abspath(__file__))
RPM = np.pi / 30.0
SPEEDS_RPM = [0.0, 1000.0, 3000.0, 5000.0]
SHAPE_SPEEDS_RPM = [0.0, 3000.0]
N_MODES_ALL = 16  # ROSS modes kept per speed (all types)
N_SHAPES = 8  # lateral mode shapes kept at SHAPE_SPEEDS_RPM
UNBALANCE_GRID_RPM = np.linspace(0.0, 10000.0, 101)

# Steel as in ROSS (ross.materials.steel): rho 7810, E 211e9, G_s 81.2e9; Poisson computed.
STEEL = {"density": 7810.0, "youngs_modulus": 2.11e11, "shear_modulus": 8.12e10}


def rotor_example():
    """ross.rotor_example() and its unbalance: 1e-4 kg m at 0 deg on the disk at node 2."""
    rotor = rs.rotor_example()
    unbalance = [{"node": 2, "magnitude_kg_m": 1.0e-4, "angle_deg": 0.0}]
    return rotor, unbalance


# The stepped rotor: segments (length, od, id, elements), left to right; node 0 at z = 0.
STEPPED_SEGMENTS = [
    (0.20, 0.060, 0.020, 2),
    (0.40, 0.090, 0.030, 4),
    (0.30, 0.070, 0.025, 3),
    (0.20, 0.050, 0.000, 2),
]
STEPPED_DISKS = [  # node, m, Id, Ip
    (3, 15.0, 0.10, 0.18),
    (6, 25.0, 0.20, 0.35),
    (11, 10.0, 0.05, 0.09),
]
# The cross-coupled stiffness (kxy > 0 > kyx, as in a fluid-film bearing) makes the fourth
# lateral mode (a forward mode near 108 Hz) unstable above 2783 rpm.
STEPPED_BEARINGS = [  # node, kxx, kxy, kyx, kyy, cxx, cxy, cyx, cyy
    (1, 2.0e7, 2.5e6, -2.0e6, 1.5e7, 3.0e3, 4.0e2, 3.0e2, 2.5e3),
    (9, 1.5e7, 2.0e6, -1.8e6, 1.2e7, 2.0e3, 2.0e2, 1.5e2, 2.0e3),
]
STEPPED_UNBALANCE = [
    {"node": 3, "magnitude_kg_m": 2.0e-4, "angle_deg": 0.0},
    {"node": 11, "magnitude_kg_m": 1.0e-4, "angle_deg": 90.0},
]


def stepped_rotor():
    shaft = []
    for length, od, i_d, n in STEPPED_SEGMENTS:
        for _ in range(n):
            shaft.append(
                rs.ShaftElement(
                    L=length / n, idl=i_d, odl=od, material=steel,
                    shear_effects=True, rotary_inertia=True, gyroscopic=True,
                )
            )
    disks = [rs.DiskElement(n=n, m=m, Id=Id, Ip=Ip) for n, m, Id, Ip in STEPPED_DISKS]
    bearings = [
        rs.BearingElement(n=n, kxx=kxx, kxy=kxy, kyx=kyx, kyy=kyy,
                          cxx=cxx, cxy=cxy, cyx=cyx, cyy=cyy)
        for n, kxx, kxy, kyx, kyy, cxx, cxy, cyx, cyy in STEPPED_BEARINGS
    ]
    return rs.Rotor(shaft, disks, bearings), STEPPED_UNBALANCE


def lateral_index(rotor, node):
    b = rotor.number_dof * node
    return [b + 0, b + 1, b + 3, b + 4]  # x, y, alpha (theta_x), beta (theta_y)


def cplx(v):
    return {"re": [float(z.real) for z in v], "im": [float(z.imag) for z in v]}


def modes_at(rotor, speed_rpm, with_shapes):
    w = speed_rpm * RPM
    modal = rotor.run_modal(w, num_modes=2 * N_MODES_ALL, sparse=False)
    sparse = rotor.run_modal(w, num_modes=2 * N_MODES_ALL, sparse=True)
    whirl = modal.whirl_direction()
    types = [s.mode_type for s in modal.shapes]
    n = len(modal.wd)
    all_modes = []
    for i in range(n):
        all_modes.append({
            "frequency_hz": float(modal.wd[i] / (2 * np.pi)),
            "wn_hz": float(modal.wn[i] / (2 * np.pi)),
            "zeta": float(modal.damping_ratio[i]),
            "log_dec": float(modal.log_dec[i]),
            "whirl": str(whirl[i]),
            "mode_type": types[i],
            "eigenvalue": {"re": float(modal.evalues[i].real), "im": float(modal.evalues[i].imag)},
        })
    k = min(n, len(sparse.wd))
    max_rel_sparse = float(np.max(np.abs(sparse.wd[:k] - modal.wd[:k]) / np.abs(modal.wd[:k])))
    lateral = [i for i in range(n) if types[i] == "Lateral"]
    out = {
        "speed_rpm": speed_rpm,
        "modes": all_modes,
        "lateral_mode_indices": lateral,
        "lateral": {
            "frequency_hz": [all_modes[i]["frequency_hz"] for i in lateral],
            "log_dec": [all_modes[i]["log_dec"] for i in lateral],
            "zeta": [all_modes[i]["zeta"] for i in lateral],
            "whirl": [all_modes[i]["whirl"] for i in lateral],
        },
        "max_rel_diff_sparse": max_rel_sparse,
    }
    if with_shapes:
        shapes = []
        for i in lateral[:N_SHAPES]:
            v = modal.evectors[: rotor.ndof, i]
            trans = np.concatenate([v[rotor.number_dof * nd: rotor.number_dof * nd + 2]
                                    for nd in rotor.nodes])
            v = v / trans[np.argmax(np.abs(trans))]
            per_node = {}
            for name, off in (("x", 0), ("y", 1), ("theta_x", 3), ("theta_y", 4)):
                per_node[name] = cplx([v[rotor.number_dof * nd + off] for nd in rotor.nodes])
            # the lateral vector in whirl's order (x, y, theta_x, theta_y per node)
            lat = np.concatenate([v[lateral_index(rotor, nd)] for nd in rotor.nodes])
            shapes.append({
                "mode": len(shapes), "ross_index": i,
                "frequency_hz": all_modes[i]["frequency_hz"],
                "nodes": per_node,
                "lateral_vector": cplx(lat),
            })
        out["shapes"] = shapes
    return out


def unbalance_response(rotor, unbalance, grid_rpm):
    w = np.asarray(grid_rpm) * RPM
    nodes = [u["node"] for u in unbalance]
    mags = [u["magnitude_kg_m"] for u in unbalance]
    phases = [np.deg2rad(u["angle_deg"]) for u in unbalance]
    res = rotor.run_unbalance_response(nodes, mags, phases, w)
    X = res.forced_resp  # (ndof, n speeds)
    out = {"speeds_rpm": [float(s) for s in grid_rpm], "nodes": {}}
    for nd in rotor.nodes:
        entry = {}
        for name, off in (("x", 0), ("y", 1)):
            v = X[rotor.number_dof * nd + off, :]
            amp = np.abs(v)
            lag = np.mod(-np.rad2deg(np.angle(v)), 360.0)
            lag = np.where(lag >= 360.0, 0.0, lag)
            entry[name] = {"re": [float(z.real) for z in v], "im": [float(z.imag) for z in v],
                           "amp_m": [float(a) for a in amp], "phase_lag_deg": [float(p) for p in lag]}
        out["nodes"][str(nd)] = entry
    # ROSS's own probe phase for the first unbalance node, x direction, for the convention
    probe_node = nodes[0]
    mag = res.data_magnitude(probe=[(probe_node, 0.0)], probe_units="rad", amplitude_units="m")
    ph = res.data_phase(probe=[(probe_node, 0.0)], probe_units="rad", phase_units="deg")
    col = [c for c in ph.columns if c != "frequency"][0]
    out["ross_probe_check"] = {
        "node": probe_node, "direction": "x",
        "ross_phase_deg": [float(p) for p in ph[col]],
        "ross_amplitude_m": [float(a) for a in mag[col]],
        "note": "ROSS's data_phase = 360 - mod(arg X, 360) in (0, 360]: the lag, as phase_lag_deg "
                "except 360 where the lag is 0",
    }
    return out


def describe(rotor):
    return {
        "nodes": [int(n) for n in rotor.nodes],
        "nodes_pos_m": [float(z) for z in rotor.nodes_pos],
        "ndof_ross": int(rotor.ndof),
        "shaft": [{"n": int(e.n), "L": e.L, "odl": e.odl, "idl": e.idl, "kappa": e.kappa,
                   "phi": e.phi} for e in rotor.shaft_elements],
        "disks": [{"node": int(d.n), "m": d.m, "Id": d.Id, "Ip": d.Ip} for d in rotor.disk_elements],
        "bearings": [{"node": int(b.n), "kxx": b.kxx[0], "kxy": b.kxy[0], "kyx": b.kyx[0],
                      "kyy": b.kyy[0], "cxx": b.cxx[0], "cxy": b.cxy[0], "cyx": b.cyx[0],
                      "cyy": b.cyy[0]} for b in rotor.bearing_elements],
    }


def reference(name, rotor, unbalance, grid):
    data = {
        "description": __doc__,
        "ross_version": rs.__version__,
        "numpy_version": np.__version__,
        "material": STEEL,
        "rotor": describe(rotor),
        "unbalance": unbalance,
        "modal": [modes_at(rotor, s, s in SHAPE_SPEEDS_RPM) for s in SPEEDS_RPM],
        "unbalance_response": unbalance_response(rotor, unbalance, grid),
    }
    with open(os.path.join(HERE, name), "w") as f:
        json.dump(data, f, default=lambda o: o.item())


CPU = []  # process CPU seconds of each timed call (all threads), beside the wall time


def timed(f):
    c0 = time.process_time()
    t0 = time.perf_counter()
    f()
    t = time.perf_counter() - t0
    CPU.append(time.process_time() - c0)
    return t


def timing():
    """Best of 3, each on a fresh rotor_example(): ROSS caches run_modal and _run_freq_response
    per rotor (methodtools lru_cache), so a repeat on the same rotor would time the cache. The
    first call of the process is recorded apart: it includes numba's JIT compilation of ROSS's
    orbit helpers (results.py), which a user pays once per Python session."""
    _, unb = rotor_example()
    speeds_campbell = np.linspace(0.0, 10000.0, 51) * RPM
    speeds_unb = np.linspace(0.0, 10000.0, 1000) * RPM
    node = [u["node"] for u in unb]
    mag = [u["magnitude_kg_m"] for u in unb]
    ph = [0.0 for _ in unb]

    def campbell():
        rs.rotor_example().run_campbell(speeds_campbell)

    def unbalance():
        rs.rotor_example().run_unbalance_response(node, mag, ph, speeds_unb)

    load_before = os.getloadavg()
    first_campbell = timed(campbell)
    first_unb = timed(unbalance)
    del CPU[:]
    t_campbell = [timed(campbell) for _ in range(3)]
    cpu_campbell = min(CPU)
    del CPU[:]
    t_unb = [timed(unbalance) for _ in range(3)]
    cpu_unb = min(CPU)
    data = {
        "ross_version": rs.__version__,
        "numpy_version": np.__version__,
        "scipy_version": __import__("scipy").__version__,
        "python": sys.version.split()[0],
        "machine": "2 cores, shared with other developers; best of 3 (time.perf_counter), each "
                   "repeat on a fresh rotor (ROSS caches run_modal per rotor)",
        "date_utc": time.strftime("%Y-%m-%d %H:%M", time.gmtime()),
        "load_average_before": load_before,
        "campbell_rotor_example_51_speeds": {
            "call": "rotor_example().run_campbell(np.linspace(0, 10000, 51) * pi / 30)  "
                    "(frequencies=6: run_modal(num_modes=16) per speed, ARPACK, MAC tracking)",
            "best_s": min(t_campbell), "runs_s": t_campbell,
            "per_speed_ms": 1e3 * min(t_campbell) / 51,
            "best_cpu_s": cpu_campbell,
            "first_call_in_process_s": first_campbell,
        },
        "unbalance_response_rotor_example_1000_speeds": {
            "call": "rotor_example().run_unbalance_response([2], [1e-4], [0], "
                    "np.linspace(0, 10000, 1000) * pi / 30)",
            "best_s": min(t_unb), "runs_s": t_unb,
            "per_speed_ms": 1e3 * min(t_unb) / 1000,
            "best_cpu_s": cpu_unb,
            "first_call_in_process_s": first_unb,
        },
        "load_average_after": os.getloadavg(),
    }
    return data


def write_timing(data):
    with open(os.path.join(HERE, "timing.json"), "w") as f:
        json.dump(data, f, indent=1)
    print(json.dumps(data, indent=1))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--timing", action="store_true", help="also time ROSS (timing.json)")
    ap.add_argument("--only-timing", action="store_true")
    args = ap.parse_args()
    if not args.only_timing:
        r, u = rotor_example()
        reference("rotor_example.json", r, u, UNBALANCE_GRID_RPM)
        r, u = stepped_rotor()
        reference("stepped_rotor.json", r, u, UNBALANCE_GRID_RPM)
    if args.timing or args.only_timing:
        write_timing(timing())


if __name__ == "__main__":
    main()
