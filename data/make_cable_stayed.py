#!/usr/bin/env python3
"""Writes nodes.csv and case.toml of an idealised cable-stayed bridge case (thesis ch. 5):
python3 make_cable_stayed.py karkinen-bridge | raippaluoto-bridge, from the repository's data/.

case.toml is the folder's case_head.toml (site, deck, modes, analysis: edit that) followed by
the pylon legs and the stays written here. Every assumption is listed in the folder's README.md.
Deck along x (10 m spacing, at the deck height), main span L between pylons at x = ±L/2, side
spans S; two pylon legs per pylon at y = ±8 m from the ground to 50 m above the deck; wind along
y. Modes: sine shapes over the main span (side spans and pylons at rest).
"""
import math
import os
import sys

BRIDGES = {
    # main span, side span, deck height (m)
    "karkinen-bridge": (240.0, 90.0, 20.0),
    "raippaluoto-bridge": (250.0, 90.0, 27.5),
}
folder = sys.argv[1]
L, S, ZD = BRIDGES[folder]
os.chdir(folder)
half = L / 2.0
n_deck = int(round((L + 2 * S) / 10.0)) + 1
deck = [(i + 1, -(half + S) + 10.0 * i, 0.0, ZD) for i in range(n_deck)]
top = ZD + 50.0
n_leg = int(round(top / 10.0)) + 1
legs = []
for p, xp in enumerate([-half, half]):
    for s, yl in enumerate([-8.0, 8.0]):
        base = 101 + 20 * p + 10 * s
        legs += [(base + k, xp, yl, min(10.0 * k, top)) for k in range(n_leg)]

def main(x, k):
    """k half-waves over the main span, zero outside."""
    if abs(x) > half + 1e-9:
        return 0.0
    return math.sin(k * math.pi * (x + half) / L)

# (name, dof, half-waves): mode order = Table 3's list.
modes = [("V1", "eta", 1), ("V2", "eta", 2), ("V3", "eta", 3), ("V4", "eta", 4),
         ("H1", "xi", 1), ("T1", "theta", 1)]
with open("nodes.csv", "w") as f:
    cols = ["node", "x", "y", "z"]
    for i in range(len(modes)):
        cols += [f"mode{i + 1}_xi", f"mode{i + 1}_eta", f"mode{i + 1}_theta"]
    f.write(",".join(cols) + "\n")
    for (nid, x, y, z) in deck + legs:
        row = [str(nid), f"{x:g}", f"{y:g}", f"{z:g}"]
        on_deck = nid < 100
        for (_, dof, k) in modes:
            v = main(x, k) if on_deck else 0.0
            row += [f"{v:.6f}" if dof == d else "0" for d in ("xi", "eta", "theta")]
        f.write(",".join(row) + "\n")

# Cables: two planes; from each pylon, 5 stays to the main span and 5 to the side span,
# anchored on the deck every 18 m from 18 m to 90 m from the pylon (nearest deck node), at the
# pylon legs' top
# nodes (z = 60 and 70 m alternately).
cables = []
for p, xp in enumerate([-half, half]):
    for s in range(2):
        heads = [101 + 20 * p + 10 * s + n_leg - 2, 101 + 20 * p + 10 * s + n_leg - 1]
        for side in (-1.0, 1.0):
            for j in range(1, 6):
                xd = xp + side * (S / 5.0) * j   # up to the side span's length from the pylon
                deck_id = int(round((xd + half + S) / 10.0)) + 1
                cables.append((heads[j % 2], deck_id))
with open("case.toml", "w") as f:
    f.write(open("case_head.toml").read())
    f.write("\n# ---- below: written by make_case.py (pylon legs and the 40 stays) ----\n")
    legs_cd = {"karkinen-bridge": (1.2, 2.3), "raippaluoto-bridge": (1.2, 1.2)}[folder]  # Table 3
    for p in range(2):
        for s, (cd, side) in enumerate([(legs_cd[0], "windward"), (legs_cd[1], "leeward")]):
            base = 101 + 20 * p + 10 * s
            f.write(f'\n[[members]]\nname = "pylon{p + 1}_{side}"\nkind = "pylon"\n'
                    f'node_range = [{base}, {base + n_leg - 1}]\nwidth_m = 2.5\ndepth_m = 2.5\nmass_kg_m = 15000.0\ninertia_kg_m2_m = 1.0e4\n'
                    f'[members.coefficients]\naxes = "wind"\ncd = {cd}\n[members.flutter]\nsource = "none"\n')
    for i, (a, b) in enumerate(cables):
        f.write(f'\n[[members]]\nname = "stay{i + 1}"\nkind = "cable"\nnodes = [{a}, {b}]\n'
                'width_m = 0.1\ndepth_m = 0.1\nmass_kg_m = 60.0\ninertia_kg_m2_m = 0.1\n[members.coefficients]\naxes = "wind"\ncd = 1.2\n'
                '[members.flutter]\nsource = "none"\n')
