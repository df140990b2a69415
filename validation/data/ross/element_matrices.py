"""Dump ROSS's element and global matrices (run with /work/venv-ross/bin/python).

Writes element_matrices.json next to this file: ROSS 2.x ShaftElement M, K, G, Kst (12x12, ROSS's
per-node DOF order x, y, z, alpha, beta, theta) for one solid and one hollow element, the
DiskElement matrices of rotor_example()'s disk, and the global M, K, C, G of rotor_example()
(full 6-DOF-per-node, 42x42, and the lateral part x, y, alpha, beta per node, 28x28).
"""
import json
import os
import warnings

warnings.filterwarnings("ignore")
import numpy as np
import ross as rs
from ross.materials import steel

HERE = os.path.dirname(os.path.abspath(__file__))


def mat(a):
    return [[float(v) for v in row] for row in np.asarray(a)]


def element(L, idl, odl):
    e = rs.ShaftElement(L=L, idl=idl, odl=odl, material=steel, shear_effects=True,
                        rotary_inertia=True, gyroscopic=True)
    return {
        "data": {"L_m": L, "inner_diameter_m": idl, "outer_diameter_m": odl,
                 "material": {"density": steel.rho, "youngs_modulus": steel.E,
                              "shear_modulus": steel.G_s, "poisson": steel.Poisson},
                 "shear_effects": True, "rotary_inertia": True, "gyroscopic": True,
                 "shear_method_calc": "cowper"},
        "A_m2": e.A, "Ie_m4": e.Ie, "kappa": e.kappa, "phi": e.phi, "mass_kg": e.m,
        "dof_order": ["x_0", "y_0", "z_0", "alpha_0", "beta_0", "theta_0",
                      "x_1", "y_1", "z_1", "alpha_1", "beta_1", "theta_1"],
        "M": mat(e.M()), "K": mat(e.K()), "G": mat(e.G()), "Kst": mat(e.Kst()),
        "lateral_dof_indices": LAT,
        "closed_form_max_rel_diff": check_closed_form(e),
    }


LAT = [0, 1, 3, 4, 6, 7, 9, 10]  # x0, y0, alpha0, beta0, x1, y1, alpha1, beta1


def closed_form(e):
    """The cylindrical Timoshenko element (Friswell et al. 2010, eqs. 5.100-5.110 in the
    x, y, theta_x, theta_y per-node order), written out independently of ROSS's code: the
    lateral part of ROSS's matrices must equal it to round-off."""
    L, phi, rho, E = e.L, e.phi, e.material.rho, e.material.E
    A, I = e.A, e.Ie
    def pattern(a, b, c, d, e_, f, g, h, i, j):
        # the common layout of ROSS's translational mass (m1..m10)
        return np.array([
            [a, 0, 0, b, c, 0, 0, -d], [0, a, -b, 0, 0, c, d, 0],
            [0, -b, e_, 0, 0, -f, -g, 0], [b, 0, 0, e_, f, 0, 0, -g],
            [c, 0, 0, f, h, 0, 0, -i], [0, c, -f, 0, 0, h, i, 0],
            [0, d, -g, 0, 0, i, j, 0], [-d, 0, 0, -g, -i, 0, 0, j]])
    p = phi
    Mt = pattern(312 + 588 * p + 280 * p**2, (44 + 77 * p + 35 * p**2) * L,
                 108 + 252 * p + 140 * p**2, (26 + 63 * p + 35 * p**2) * L,
                 (8 + 14 * p + 7 * p**2) * L**2, (26 + 63 * p + 35 * p**2) * L,
                 (6 + 14 * p + 7 * p**2) * L**2, 312 + 588 * p + 280 * p**2,
                 (44 + 77 * p + 35 * p**2) * L, (8 + 14 * p + 7 * p**2) * L**2,
                 ) * rho * A * L / (840 * (1 + p) ** 2)
    r1, r2 = 36.0, (3 - 15 * p) * L
    r3, r4 = (4 + 5 * p + 10 * p**2) * L**2, (-1 - 5 * p + 5 * p**2) * L**2
    R = np.array([
        [r1, 0, 0, r2, -r1, 0, 0, r2], [0, r1, -r2, 0, 0, -r1, -r2, 0],
        [0, -r2, r3, 0, 0, r2, r4, 0], [r2, 0, 0, r3, -r2, 0, 0, r4],
        [-r1, 0, 0, -r2, r1, 0, 0, -r2], [0, -r1, r2, 0, 0, r1, r2, 0],
        [0, -r2, r4, 0, 0, r2, r3, 0], [r2, 0, 0, r4, -r2, 0, 0, r3]])
    Mr = R * rho * I / (30 * L * (1 + p) ** 2)
    k1, k2, k3, k4 = 12.0, 6 * L, (4 + p) * L**2, (2 - p) * L**2
    K = np.array([
        [k1, 0, 0, k2, -k1, 0, 0, k2], [0, k1, -k2, 0, 0, -k1, -k2, 0],
        [0, -k2, k3, 0, 0, k2, k4, 0], [k2, 0, 0, k3, -k2, 0, 0, k4],
        [-k1, 0, 0, -k2, k1, 0, 0, -k2], [0, -k1, k2, 0, 0, k1, k2, 0],
        [0, -k2, k4, 0, 0, k2, k3, 0], [k2, 0, 0, k4, -k2, 0, 0, k3]]) * E * I / (L**3 * (1 + p))
    # gyroscopic: G = 2 rho I / (30 L (1+phi)^2) R S, R the rotary-inertia pattern above and
    # S the per-node skew map (x, y, alpha, beta) -> (y, -x, beta, -alpha) (S[x][y] = 1,
    # S[y][x] = -1, S[alpha][beta] = 1, S[beta][alpha] = -1).
    S = np.zeros((8, 8))
    for n in (0, 4):
        S[n + 0, n + 1] = 1; S[n + 1, n + 0] = -1
        S[n + 2, n + 3] = 1; S[n + 3, n + 2] = -1
    G = (R @ S) * 2 * rho * I / (30 * L * (1 + p) ** 2)
    return Mt + Mr, K, G


def check_closed_form(e):
    M, K, G = closed_form(e)
    ix = np.ix_(LAT, LAT)
    errs = {}
    for name, a, b in (("M", M, e.M()[ix]), ("K", K, e.K()[ix]), ("G", G, e.G()[ix])):
        errs[name] = float(np.max(np.abs(a - b)) / np.max(np.abs(b)))
    return errs


def lateral_indices(rotor):
    idx = []
    for n in rotor.nodes:
        b = rotor.number_dof * n
        idx += [b + 0, b + 1, b + 3, b + 4]
    return idx


def main():
    out = {
        "ross_version": rs.__version__,
        "numpy_version": np.__version__,
        "note": "ROSS per-node DOF order x, y, z, alpha, beta, theta; alpha = rotation about x "
                "(whirl theta_x), beta = rotation about y (whirl theta_y). Equation "
                "M q'' + (C + speed G) q' + K q = F, speed in rad/s.",
        "solid_element": element(0.25, 0.0, 0.05),
        "hollow_element": element(0.2, 0.03, 0.08),
    }
    r = rs.rotor_example()
    d = r.disk_elements[0]
    out["rotor_example_disk"] = {
        "node": d.n, "m_kg": d.m, "Id_kgm2": d.Id, "Ip_kgm2": d.Ip,
        "from_geometry": {"width": 0.07, "i_d": 0.05, "o_d": 0.28, "density": steel.rho},
        "dof_order": ["x", "y", "z", "alpha", "beta", "theta"],
        "M": mat(d.M()), "G": mat(d.G()),
    }
    lat = lateral_indices(r)
    ix = np.ix_(lat, lat)
    M, K, C, G = r.M(), r.K(0), r.C(0), r.G()
    out["rotor_example_global"] = {
        "ndof": r.ndof, "number_dof_per_node": r.number_dof, "nodes": list(r.nodes),
        "nodes_pos_m": [float(z) for z in r.nodes_pos],
        "lateral_dof_indices": lat,
        "lateral_dof_order": "per node: x, y, alpha, beta (= whirl x, y, theta_x, theta_y)",
        "full": {"M": mat(M), "K": mat(K), "C": mat(C), "G": mat(G)},
        "lateral": {"M": mat(M[ix]), "K": mat(K[ix]), "C": mat(C[ix]), "G": mat(G[ix])},
    }
    with open(os.path.join(HERE, "element_matrices.json"), "w") as f:
        json.dump(out, f, indent=1, default=lambda o: o.item())


if __name__ == "__main__":
    main()
