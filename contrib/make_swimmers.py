#!/usr/bin/env python3
"""Writes assets/robots/swimmer-{3,5,6}.toml: the Table 2 swimmer's torso, arms, fins, muscles and
fluid with N arms instead of four, arm k (1-based) hinged about z at 0.1 m from the torso's
centre in the direction 2π(k−1)/N (the four-arm file's arms sit on its faces, at 0, π/2, π, 3π/2),
each with the damage handles of the four-arm file (fin at 10 %, arm removed). Run from the
repository root; the outputs are committed. They run on the one engine (src/sim/engine/), as
every robot does."""
import math

def swimmer(n):
    out = [f'''# The Table 2 swimmer with {n} arms (written by contrib/make_swimmers.py): the four-arm file's
# torso, arm, fin, muscles and fluid; arm k hinged about z at 0.1 m from the torso's centre in
# the direction 360°·(k − 1)/{n}. A fluid robot of another tree than the four-arm swimmer's runs
# on the one reduced-coordinate engine.
name = "swimmer-{n}"
description = "The Table 2 swimmer with {n} arms"
body_length_m = 0.9

[environment]
kind = "fluid"

[environment.hydro]
density_kg_m3 = 1000.0
drag_coefficient = 1.2
samples_per_face = 4

[muscle]
alpha_nm = 1.076
beta_nm = 0.108
gamma = 20.0
delta_nms = 0.152
k_reflex = 0.1

[[link]]
name = "torso"
mass_kg = 1.6

[link.shape]
kind = "box"
half_extents_m = [0.1, 0.1, 0.1]
offset_m = [0.0, 0.0, 0.0]
''']
    for k in range(1, n + 1):
        a = 2 * math.pi * (k - 1) / n
        out.append(f'''
[[link]]
name = "arm_{k}"
parent = "torso"
mass_kg = 0.34
limb = {k}

[link.shape]
kind = "box"
half_extents_m = [0.075, 0.0375, 0.0375]
offset_m = [0.075, 0.0, 0.0]

[link.joint]
anchor_m = [{0.1 * math.cos(a)!r}, {0.1 * math.sin(a)!r}, 0.0]
rpy_rad = [0.0, 0.0, {a!r}]
axis = [0.0, 0.0, 1.0]
range_rad = 0.7853981633974483
motor = true

[[link]]
name = "fin_{k}"
parent = "arm_{k}"
mass_kg = 0.375
limb = {k}

[link.shape]
kind = "box"
half_extents_m = [0.1, 0.005, 0.1]
offset_m = [0.1, 0.0, 0.0]

[link.joint]
anchor_m = [0.15, 0.0, 0.0]
axis = [0.0, 0.0, 1.0]
range_rad = 0.0
motor = false

[link.joint.spring]
stiffness_nm_per_rad = 0.1
cubic_nm_per_rad3 = 1.0
damping_nms = 0.045
''')
    for k in range(1, n + 1):
        out.append(f'''
[[damage]]
kind = "scale_link"
label = "fin 10 %"
link = "fin_{k}"
fraction = 0.1

[[damage]]
kind = "remove_limb"
label = "removed"
link = "arm_{k}"
''')
    return "".join(out)

for n in (3, 5, 6):
    with open(f"assets/robots/swimmer-{n}.toml", "w") as f:
        f.write(swimmer(n))
