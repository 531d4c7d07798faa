#!/usr/bin/env python3
"""Writes cases/vega_slices.csv: 30 aerodynamic slices of the VEGA-like
vehicle of cases/liftoff.toml and cases/maxq.toml, a split of the
whole-vehicle tables in cases/liftoff_aero.csv that sums back to them
(normal-force slope and centre of pressure at every Mach node, axial force).

Geometry (PLAUSIBLE, chosen, not sourced: docs/references.md section 3 gives only
30 m and 3 m): stations in metres from the aft end along x_B,
   0.0 - 1.2   aft skirt, 3.0 m           1 slice  (cylinder)
   1.2 - 12.0  P80 case, 3.0 m            9 slices (cylinder)
  12.0 - 14.0  interstage 1/2, 3.0 -> 1.9 2 slices (flare, conical)
  14.0 - 21.5  Zefiro 23 / 9, 1.9 m       6 slices (cylinder)
  21.5 - 23.0  AVUM boat-tail, 1.9 -> 2.6 2 slices (boat-tail, conical)
  23.0 - 27.0  fairing, 2.6 m             4 slices (cylinder)
  27.0 - 30.0  fairing nose cone          6 slices (cone)
Normal force per Mach node M (slope CN_alpha(M), centre of pressure
x_cp(M) from liftoff_aero.csv), two chosen shapes:
  n_i  slender-body theory, dCN/dalpha = 2 dA / S over each slice (positive
       on the nose cone and the flare, negative on the boat-tail), sum 2.0;
  c_i  cross-flow body lift on the cylinders, by planform area;
normalised to sum 1 each, combined as CN_alpha_i(M) = a(M) n_i + b(M) c_i
with a + b = CN_alpha and a xn + b xc = CN_alpha x_cp (xn, xc the centroids
of the slice centres under each shape): both a and b come out positive at
every node. CN_i(M, alpha) = CN_alpha_i(M) sin(alpha), the whole-vehicle
law, exact at the table nodes; CA_i = g_i CA(M) cos(alpha) with chosen
shares g_i: 40 % nose cone (by dA), 10 % boat-tail, 10 % flare, 20 % skin
friction (cylinders, by wetted area), 20 % base (aft skirt). CM_i = 0: each
slice's load acts at its centre. Reference area 7.0686 m^2 (3 m diameter)
for every slice (the whole-vehicle value of liftoff.toml).
"""
import csv
import math
import os

HERE = os.path.dirname(os.path.abspath(__file__))
CASES = os.path.dirname(HERE)
S_REF = 7.0686  # reference_area_m2 of cases/liftoff.toml (pi 1.5^2, rounded there)
ALPHA_DEG = [0.0, 0.1, 1.0, 2.0, 5.0, 10.0, 20.0]

# (kind, start station, end station, radius at start (aft), radius at end (fwd), slices)
SECTIONS = [
    ("cylinder", 0.0, 1.2, 1.5, 1.5, 1),
    ("cylinder", 1.2, 12.0, 1.5, 1.5, 9),
    ("flare", 12.0, 14.0, 1.5, 0.95, 2),
    ("cylinder", 14.0, 21.5, 0.95, 0.95, 6),
    ("boattail", 21.5, 23.0, 0.95, 1.3, 2),
    ("cylinder", 23.0, 27.0, 1.3, 1.3, 4),
    ("nose", 27.0, 30.0, 1.3, 0.0, 6),
]


def read_whole():
    rows = []
    with open(os.path.join(CASES, "liftoff_aero.csv")) as f:
        lines = [l for l in f if l.strip() and not l.lstrip().startswith("#")]
    reader = csv.reader(lines, skipinitialspace=True)
    header = [h.strip() for h in next(reader)]
    for r in reader:
        rows.append({h: float(v) for h, v in zip(header, r)})
    return rows


def main():
    slices = []  # (kind, centre, length, radius aft, radius fwd)
    for kind, x0, x1, r0, r1, n in SECTIONS:
        for k in range(n):
            a, b = x0 + (x1 - x0) * k / n, x0 + (x1 - x0) * (k + 1) / n
            ra = r0 + (r1 - r0) * (a - x0) / (x1 - x0)
            rb = r0 + (r1 - r0) * (b - x0) / (x1 - x0)
            slices.append((kind, 0.5 * (a + b), b - a, ra, rb))
    assert len(slices) == 30
    # Slender-body shape: 2 (A_aft - A_fwd) / S, the area grows towards the tail.
    n_sb = [2 * math.pi * (ra ** 2 - rb ** 2) / S_REF for _, _, _, ra, rb in slices]
    n_sb = [v / sum(n_sb) for v in n_sb]  # 2 pi 1.5^2 / S in total, about 2.0
    planform = [2 * ra * l if k == "cylinder" else 0.0 for k, _, l, ra, _ in slices]
    c_cyl = [p / sum(planform) for p in planform]
    x = [s[1] for s in slices]
    xn = sum(w * xi for w, xi in zip(n_sb, x))
    xc = sum(w * xi for w, xi in zip(c_cyl, x))
    # Axial shares.
    d_area = [max(0.0, ra ** 2 - rb ** 2) for _, _, _, ra, rb in slices]
    wetted = [2 * math.pi * ra * l if k == "cylinder" else 0.0 for k, _, l, ra, _ in slices]
    g = []
    nose_da = sum(d for s, d in zip(slices, d_area) if s[0] == "nose")
    for i, (kind, _, _, _, _) in enumerate(slices):
        share = 0.20 * wetted[i] / sum(wetted)
        if kind == "nose":
            share += 0.40 * d_area[i] / nose_da
        elif kind in ("boattail", "flare"):
            share += 0.10 / 2
        if i == 0:
            share += 0.20
        g.append(share)
    assert abs(sum(g) - 1.0) < 1e-12

    whole = read_whole()
    out = []
    for row in whole:
        cna, cp = row["cn_alpha_1_rad"], row["cp_station_m"]
        a = cna * (cp - xc) / (xn - xc)
        b = cna - a
        assert a > 0 and b > 0, (row, a, b)
        out.append((row["mach"], [a * ni + b * ci for ni, ci in zip(n_sb, c_cyl)], row["ca"]))

    path = os.path.join(CASES, "vega_slices.csv")
    with open(path, "w") as f:
        f.write("# 30 aerodynamic slices of the VEGA-like vehicle (cases/liftoff.toml,\n")
        f.write("# cases/maxq.toml), written by cases/tools/make_vega_slices.py from the\n")
        f.write("# whole-vehicle tables of cases/liftoff_aero.csv. PLAUSIBLE, chosen values\n")
        f.write("# (docs/references.md section 3 gives no aerodynamic data): geometry, the split\n")
        f.write("# between slender-body lift (nose cone, interstage flare, negative on the\n")
        f.write("# AVUM boat-tail) and cylinder body lift, and the axial shares are\n")
        f.write("# described in the script. The slices sum to the whole vehicle: normal-force\n")
        f.write("# slope and centre of pressure at every Mach node, CN = CN_alpha_i sin(alpha)\n")
        f.write("# and CA = CA_i cos(alpha) (the whole-vehicle law) exact at the alpha nodes.\n")
        f.write("# alpha_deg is the total angle of attack; cm omitted (0): loads act at the\n")
        f.write("# slice centres. Reference area 7.0686 m^2 (the case's, 3 m diameter) for every slice.\n")
        f.write("slice, station_m, length_m, reference_area_m2, mach, alpha_deg, cn, ca\n")
        for i, (kind, xi, li, _, _) in enumerate(slices):
            for mach, cna_i, ca in out:
                for ad in ALPHA_DEG:
                    al = math.radians(ad)
                    cn = cna_i[i] * math.sin(al)
                    cav = g[i] * ca * math.cos(al)
                    f.write(f"{i + 1}, {xi:.6g}, {li:.6g}, {S_REF:g}, {mach:g}, {ad:g}, "
                            f"{cn:.10g}, {cav:.10g}\n")
    print(f"wrote {path}: xn = {xn:.4f} m, xc = {xc:.4f} m")
    for mach, cna_i, _ in out:
        print(f"  Mach {mach}: nose {sum(cna_i[-6:]):.3f}, boat-tail {sum(cna_i[18:20]):.3f}, "
              f"flare {sum(cna_i[10:12]):.3f}, total {sum(cna_i):.3f}")


if __name__ == "__main__":
    main()
