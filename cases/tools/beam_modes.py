#!/usr/bin/env python3
"""Writes lvlin modal CSV tables (lib/modal_data.h, "CSV form") of a free-free
uniform beam: the PLAUSIBLE bending data of cases/liftoff.toml.

Free-free Euler-Bernoulli beam (e.g. Blevins, "Formulas for Natural Frequency
and Mode Shape", table 8-1):
    phi_k(xi) = cosh(b xi) + cos(b xi) - s (sinh(b xi) + sin(b xi)),
    s = (cosh b - cos b) / (sinh b - sin b),  xi = station / L,
    b_k = 4.730040745, 7.853204624, 10.995607838;  omega_k ~ b_k^2.
Shapes are mass-normalised (m * integral phi^2 dxi = 1), so the tables carry
generalized_mass_kg = 1; slopes are dw/dx_B (x_B towards the nose).

Usage: beam_modes.py OUT.csv LENGTH_M MASS_KG F1_PITCH_HZ YAW_FACTOR ZETA NAME=STATION ...
"""
import math
import sys

B = [4.730040745, 7.853204624, 10.995607838]


def shape(k, xi):
    b = B[k]
    s = (math.cosh(b) - math.cos(b)) / (math.sinh(b) - math.sin(b))
    bx = b * xi
    phi = math.cosh(bx) + math.cos(bx) - s * (math.sinh(bx) + math.sin(bx))
    dphi = b * (math.sinh(bx) - math.sin(bx) - s * (math.cosh(bx) + math.cos(bx)))
    return phi, dphi


def main():
    out, length, mass, f1, yaw_factor, zeta = sys.argv[1], *map(float, sys.argv[2:7])
    stations = [(a.split("=")[0], float(a.split("=")[1])) for a in sys.argv[7:]]
    n = 4000
    scale = []
    for k in range(3):
        acc = 0.0
        for j in range(n + 1):
            w = 1 if j in (0, n) else (4 if j % 2 else 2)
            acc += w * shape(k, j / n)[0] ** 2
        scale.append(1.0 / math.sqrt(mass * acc / (3 * n)))
    modes = [(p, k) for p in ("pitch", "yaw") for k in range(3)]
    with open(out, "w") as f:
        f.write("# Free-free uniform beam, L = %g m, m = %g kg (cases/tools/beam_modes.py)\n" % (length, mass))
        f.write("# Shapes mass-normalised; displacement 1/sqrt(kg), slope dw/dx_B 1/(sqrt(kg) m).\n")
        f.write("field," + ",".join("%s%d" % (p, k + 1) for p, k in modes) + "\n")
        f.write("plane," + ",".join(p for p, k in modes) + "\n")
        f.write("freq_hz," + ",".join(
            "%.6g" % (f1 * (B[k] / B[0]) ** 2 * (1.0 if p == "pitch" else yaw_factor)) for p, k in modes) + "\n")
        f.write("damping_ratio," + ",".join("%g" % zeta for _ in modes) + "\n")
        f.write("generalized_mass_kg," + ",".join("1" for _ in modes) + "\n")
        for name, st in stations:
            vals = [shape(k, st / length) for p, k in modes]
            f.write("displacement.%s," % name + ",".join(
                "%.9e" % (scale[k] * v[0]) for (p, k), v in zip(modes, vals)) + "\n")
            f.write("slope.%s," % name + ",".join(
                "%.9e" % (scale[k] * v[1] / length) for (p, k), v in zip(modes, vals)) + "\n")


if __name__ == "__main__":
    main()
