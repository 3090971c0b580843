#!/usr/bin/env python3
"""Writes the URDF robots of assets/robots/ and their meshes (assets/robots/meshes/): a hexapod
(torso an ASCII STL hexagonal plate, head a COLLADA (DAE) wedge, feet OBJ octahedra, an empty
base_footprint root, fixed joints, rotated inertial frames, a <transmission>) and a snake (eight
cylinders, yaw and pitch joints alternating); and the tests' ball-hipped quadruped
(tests/robots/ballquad.urdf with its OBJ feet). Run from the repository root; outputs are
committed."""
import math, os

OUT = "assets/robots/meshes"

def stl(name, tris):
    with open(os.path.join(OUT, name), "w") as f:
        f.write(f"solid {name}\n")
        for a, b, c in tris:
            u = [b[i] - a[i] for i in range(3)]
            v = [c[i] - a[i] for i in range(3)]
            n = [u[1]*v[2]-u[2]*v[1], u[2]*v[0]-u[0]*v[2], u[0]*v[1]-u[1]*v[0]]
            l = math.sqrt(sum(x*x for x in n)) or 1.0
            f.write("  facet normal %g %g %g\n    outer loop\n" % tuple(x/l for x in n))
            for p in (a, b, c):
                f.write("      vertex %.6f %.6f %.6f\n" % tuple(p))
            f.write("    endloop\n  endfacet\n")
        f.write(f"endsolid {name}\n")

# Torso: a hexagonal plate, corner radius 0.16 m, 0.06 m thick, centred on the origin.
r, h = 0.16, 0.03
ring = [(r*math.cos(math.pi/3*k + math.pi/6), r*math.sin(math.pi/3*k + math.pi/6)) for k in range(6)]
top = [(x, y, h) for x, y in ring]
bot = [(x, y, -h) for x, y in ring]
tris = []
for k in range(1, 5):
    tris.append((top[0], top[k], top[k+1]))
    tris.append((bot[0], bot[k+1], bot[k]))
for k in range(6):
    j = (k + 1) % 6
    tris.append((bot[k], bot[j], top[j]))
    tris.append((bot[k], top[j], top[k]))
stl("hexapod_torso.stl", tris)

# Feet: an octahedron of radius 0.025 m.
s = 0.025
with open(os.path.join(OUT, "hexapod_foot.obj"), "w") as f:
    f.write("# hexapod foot: an octahedron, radius 0.025 m\n")
    for p in [(s,0,0),(-s,0,0),(0,s,0),(0,-s,0),(0,0,s),(0,0,-s)]:
        f.write("v %g %g %g\n" % p)
    for a, b, c in [(1,3,5),(3,2,5),(2,4,5),(4,1,5),(3,1,6),(2,3,6),(4,2,6),(1,4,6)]:
        f.write(f"f {a} {b} {c}\n")

# Head: a wedge (triangular prism), 0.08 long, pointing forward along x.
pts = [(0,-0.04,-0.02),(0,0.04,-0.02),(0.08,0,-0.02),(0,-0.04,0.02),(0,0.04,0.02),(0.08,0,0.02)]
idx = [0,2,1, 3,4,5, 0,1,4, 0,4,3, 1,2,5, 1,5,4, 2,0,3, 2,3,5]
with open(os.path.join(OUT, "hexapod_head.dae"), "w") as f:
    f.write(f"""<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><unit name="meter" meter="1"/><up_axis>Z_UP</up_axis></asset>
  <library_geometries>
    <geometry id="head" name="head">
      <mesh>
        <source id="head-pos">
          <float_array id="head-pos-array" count="{3*len(pts)}">{' '.join('%g %g %g' % p for p in pts)}</float_array>
          <technique_common>
            <accessor source="#head-pos-array" count="{len(pts)}" stride="3">
              <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
            </accessor>
          </technique_common>
        </source>
        <vertices id="head-vtx"><input semantic="POSITION" source="#head-pos"/></vertices>
        <triangles count="{len(idx)//3}">
          <input semantic="VERTEX" source="#head-vtx" offset="0"/>
          <p>{' '.join(map(str, idx))}</p>
        </triangles>
      </mesh>
    </geometry>
  </library_geometries>
  <library_visual_scenes>
    <visual_scene id="scene">
      <node id="head-node"><instance_geometry url="#head"/></node>
    </visual_scene>
  </library_visual_scenes>
  <scene><instance_visual_scene url="#scene"/></scene>
</COLLADA>
""")


def inertia_box(m, x, y, z):
    return (m*(y*y+z*z)/12, m*(x*x+z*z)/12, m*(x*x+y*y)/12)

def inertia_cyl(m, r, l):
    """About the centre, the cylinder along z."""
    t = m*(3*r*r + l*l)/12
    return (t, t, m*r*r/2)

def inertial(m, xyz, rpy, i):
    return (f'    <inertial>\n      <origin xyz="{xyz}" rpy="{rpy}"/>\n      <mass value="{m:g}"/>\n'
            f'      <inertia ixx="{i[0]:.6g}" ixy="0" ixz="0" iyy="{i[1]:.6g}" iyz="0" izz="{i[2]:.6g}"/>\n    </inertial>\n')

def geom(kind, origin, g):
    return f'    <{kind}>\n      <origin {origin}/>\n      <geometry>{g}</geometry>\n    </{kind}>\n'

def both(origin, g):
    return geom("visual", origin, g) + geom("collision", origin, g)

def joint(name, kind, parent, child, xyz, rpy="0 0 0", axis=None, lim=None):
    out = f'  <joint name="{name}" type="{kind}">\n    <parent link="{parent}"/>\n    <child link="{child}"/>\n'
    out += f'    <origin xyz="{xyz}" rpy="{rpy}"/>\n'
    if axis:
        out += f'    <axis xyz="{axis}"/>\n'
    if lim:
        out += f'    <limit lower="{lim[0]}" upper="{lim[1]}" effort="20" velocity="8"/>\n'
    return out + "  </joint>\n"

HALF_PI = "1.5707963267948966"
pkg = "package://chaoslab_robots/meshes"
u = ['<?xml version="1.0"?>\n',
     '<!-- A hexapod written for chaoslab\'s URDF tests (contrib/make_robot_assets.py): an STL torso,\n'
     '     a DAE head and OBJ feet fixed to their links, an empty root frame, three revolute joints\n'
     '     per leg (hip yaw, femur and tibia pitch). -->\n',
     '<robot name="hexapod">\n',
     '  <link name="base_footprint"/>\n',
     '  <link name="base_link">\n',
     inertial(1.5, "0.01 0 0", "0 0 0.3", (0.009, 0.0105, 0.019)),
     both('xyz="0 0 0" rpy="0 0 0"', f'<mesh filename="{pkg}/hexapod_torso.stl"/>'),
     '  </link>\n',
     joint("footprint_joint", "fixed", "base_footprint", "base_link", "0 0 0.12"),
     '  <link name="head">\n',
     inertial(0.2, "0.03 0 0", "0 0 0", inertia_box(0.2, 0.08, 0.08, 0.04)),
     both('xyz="0 0 0" rpy="0 0 0"', f'<mesh filename="{pkg}/hexapod_head.dae"/>'),
     '  </link>\n',
     joint("head_joint", "fixed", "base_link", "head", "0.15 0 0.01")]
legs = [("fl", 30), ("fr", -30), ("ml", 90), ("mr", -90), ("rl", 150), ("rr", -150)]
for name, deg in legs:
    a = math.radians(deg)
    u.append(f'  <link name="coxa_{name}">\n' + inertial(0.15, "0.02 0 0", "0 0 0", inertia_box(0.15, 0.04, 0.03, 0.03))
             + both('xyz="0.02 0 0" rpy="0 0 0"', '<box size="0.04 0.03 0.03"/>') + '  </link>\n')
    u.append(joint(f"hip_{name}", "revolute", "base_link", f"coxa_{name}",
                   f"{0.15*math.cos(a):.6f} {0.15*math.sin(a):.6f} 0", f"0 0 {a:.6f}", "0 0 1", (-0.5, 0.5)))
    u.append(f'  <link name="femur_{name}">\n' + inertial(0.25, "0.05 0 0", f"0 {HALF_PI} 0", inertia_cyl(0.25, 0.015, 0.1))
             + both(f'xyz="0.05 0 0" rpy="0 {HALF_PI} 0"', '<cylinder radius="0.015" length="0.1"/>') + '  </link>\n')
    u.append(joint(f"femur_{name}_joint", "revolute", f"coxa_{name}", f"femur_{name}", "0.04 0 0", axis="0 -1 0", lim=(-0.6, 0.6)))
    u.append(f'  <link name="tibia_{name}">\n' + inertial(0.2, "0 0 -0.06", "0 0 0", inertia_cyl(0.2, 0.012, 0.12))
             + both('xyz="0 0 -0.06" rpy="0 0 0"', '<cylinder radius="0.012" length="0.12"/>') + '  </link>\n')
    u.append(joint(f"tibia_{name}_joint", "revolute", f"femur_{name}", f"tibia_{name}", "0.1 0 0", axis="0 -1 0", lim=(-0.6, 0.6)))
    u.append(f'  <link name="foot_{name}">\n' + inertial(0.02, "0 0 0", "0 0 0", (2e-6, 2e-6, 2e-6))
             + both('xyz="0 0 0" rpy="0 0 0"', f'<mesh filename="{pkg}/hexapod_foot.obj"/>') + '  </link>\n')
    u.append(joint(f"foot_{name}_joint", "fixed", f"tibia_{name}", f"foot_{name}", "0 0 -0.12"))
u.append('  <transmission name="hip_fl_trans">\n    <type>transmission_interface/SimpleTransmission</type>\n'
         '    <joint name="hip_fl"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>\n'
         '  </transmission>\n')
u.append('</robot>\n')
with open("assets/robots/hexapod.urdf", "w") as f:
    f.write("".join(u))

# The snake: eight cylinders along x, each joint 0.13 m behind the last, yaw and pitch alternating.
n = 8
u = ['<?xml version="1.0"?>\n',
     '<!-- A snake written for chaoslab\'s URDF tests (contrib/make_robot_assets.py): eight\n'
     '     cylinders in a chain, joints alternating yaw (z) and pitch (y), limits ±0.7 rad. -->\n',
     '<robot name="snake">\n']
for k in range(1, n + 1):
    u.append(f'  <link name="seg_{k}">\n' + inertial(0.25, "-0.065 0 0", f"0 {HALF_PI} 0", inertia_cyl(0.25, 0.03, 0.12))
             + both(f'xyz="-0.065 0 0" rpy="0 {HALF_PI} 0"', '<cylinder radius="0.03" length="0.12"/>') + '  </link>\n')
for k in range(1, n):
    axis = "0 0 1" if k % 2 else "0 1 0"
    u.append(joint(f"joint_{k}", "revolute", f"seg_{k}", f"seg_{k+1}", "-0.13 0 0", axis=axis, lim=(-0.7, 0.7)))
u.append('</robot>\n')
with open("assets/robots/snake.urdf", "w") as f:
    f.write("".join(u))

# The ball-hipped test quadruped (tests/robots/, issue 31): spherical hips, knees whose limits
# span more than pi, a continuous tail, OBJ feet (an octahedron of radius 0.03 m).
os.makedirs("tests/robots/meshes", exist_ok=True)
with open("tests/robots/meshes/foot.obj", "w") as f:
    f.write("# An octahedron of radius 0.03 m: the test robot's foot.\n")
    for v in ["0.03 0 0", "-0.03 0 0", "0 0.03 0", "0 -0.03 0", "0 0 0.03", "0 0 -0.03"]:
        f.write(f"v {v}\n")
    for t in ["1 3 5", "3 2 5", "2 4 5", "4 1 5", "3 1 6", "2 3 6", "4 2 6", "1 4 6"]:
        f.write(f"f {t}\n")
legs = {"fl": (0.22, 0.13), "fr": (0.22, -0.13), "hl": (-0.22, 0.13), "hr": (-0.22, -0.13)}
out = ['<?xml version="1.0"?>',
 '<!-- A test quadruped with the features of the robots makers ship (issue 31): ball (spherical)',
 '     hips, knees whose limits span more than pi, a continuous tail, mesh feet. Written for the',
 '     tests of this repository. -->',
 '<robot name="ballquad">',
 '  <link name="torso">',
 '    <inertial><mass value="4"/><inertia ixx="0.025" iyy="0.087" izz="0.104" ixy="0" ixz="0" iyz="0"/></inertial>',
 '    <collision><geometry><box size="0.5 0.25 0.1"/></geometry></collision>',
 '  </link>']
for k, (x, y) in legs.items():
    out += [
 f'  <link name="thigh_{k}">',
 f'    <inertial><origin xyz="0 0 -0.1"/><mass value="0.4"/><inertia ixx="0.0016" iyy="0.0016" izz="0.0002" ixy="0" ixz="0" iyz="0"/></inertial>',
 f'    <collision><origin xyz="0 0 -0.1"/><geometry><capsule radius="0.025" length="0.15"/></geometry></collision>',
 f'  </link>',
 f'  <joint name="hip_{k}" type="spherical"><parent link="torso"/><child link="thigh_{k}"/><origin xyz="{x} {y} -0.04"/></joint>',
 f'  <link name="shin_{k}">',
 f'    <inertial><origin xyz="0 0 -0.1"/><mass value="0.2"/><inertia ixx="0.0007" iyy="0.0007" izz="0.00005" ixy="0" ixz="0" iyz="0"/></inertial>',
 f'    <collision><origin xyz="0 0 -0.09"/><geometry><cylinder radius="0.02" length="0.18"/></geometry></collision>',
 f'    <collision><origin xyz="0 0 -0.2"/><geometry><mesh filename="package://ballquad/meshes/foot.obj"/></geometry></collision>',
 f'  </link>',
 f'  <joint name="knee_{k}" type="revolute"><parent link="thigh_{k}"/><child link="shin_{k}"/><origin xyz="0 0 -0.2"/><axis xyz="0 1 0"/>',
 f'    <limit lower="-3.6" upper="0.4" effort="10" velocity="10"/></joint>']
out += [
 '  <link name="tail">',
 '    <inertial><origin xyz="-0.08 0 0"/><mass value="0.1"/><inertia ixx="0.00002" iyy="0.0002" izz="0.0002" ixy="0" ixz="0" iyz="0"/></inertial>',
 '    <collision><origin xyz="-0.08 0 0"/><geometry><box size="0.15 0.03 0.03"/></geometry></collision>',
 '  </link>',
 '  <joint name="tail" type="continuous"><parent link="torso"/><child link="tail"/><origin xyz="-0.25 0 0.03"/><axis xyz="0 0 1"/></joint>',
 '</robot>']
with open("tests/robots/ballquad.urdf", "w") as f:
    f.write("\n".join(out) + "\n")
