#!/usr/bin/env python3
"""Writes robots/throwbot.urdf: the project's throwing robot (see robots/README.md).

An anthropomorphic upper body in the spirit of the paper's AILA (§7.1): a mobile platform, a
4-joint torso, a 7-joint right arm ending in a hand, and a 2-joint head (off the throwing chain).
Lengths are human scale (shoulder at 1.49 m), every link has a mass and an inertia tensor
(solid cylinders or boxes about the link's centre of mass), and every joint has position,
velocity and effort limits. All joint frames are aligned with the base frame at q = 0
(x forward, y left, z up); the arm hangs down with the palm facing forward (+x).

Run: python3 tools/gen_throwbot.py > robots/throwbot.urdf
"""

import math

LINKS = []
JOINTS = []


def cyl(m, r, length):
    """Solid cylinder along z: (ixx, iyy, izz)."""
    i = m * (3 * r * r + length * length) / 12.0
    return (i, i, m * r * r / 2.0)


def box(m, x, y, z):
    return (m * (y * y + z * z) / 12.0, m * (x * x + z * z) / 12.0, m * (x * x + y * y) / 12.0)


def link(name, mass, com, inertia):
    ixx, iyy, izz = inertia
    LINKS.append(
        f'  <link name="{name}">\n'
        f'    <inertial>\n'
        f'      <origin xyz="{com[0]:.4f} {com[1]:.4f} {com[2]:.4f}" rpy="0 0 0"/>\n'
        f'      <mass value="{mass}"/>\n'
        f'      <inertia ixx="{ixx:.6f}" ixy="0" ixz="0" iyy="{iyy:.6f}" iyz="0" izz="{izz:.6f}"/>\n'
        f'    </inertial>\n'
        f'  </link>'
    )


def joint(name, kind, parent, child, xyz, axis=None, lim=None):
    s = f'  <joint name="{name}" type="{kind}">\n'
    s += f'    <parent link="{parent}"/>\n    <child link="{child}"/>\n'
    s += f'    <origin xyz="{xyz[0]} {xyz[1]} {xyz[2]}" rpy="0 0 0"/>\n'
    if axis:
        s += f'    <axis xyz="{axis[0]} {axis[1]} {axis[2]}"/>\n'
    if lim:
        lo, hi, vel, eff = lim
        s += f'    <limit lower="{lo}" upper="{hi}" velocity="{vel}" effort="{eff}"/>\n'
    s += '  </joint>'
    JOINTS.append(s)


X, Y, Z = (1, 0, 0), (0, 1, 0), (0, 0, 1)

# Platform and torso.
link("base_link", 60.0, (0, 0, 0.30), box(60.0, 0.6, 0.5, 0.6))
link("torso_base", 4.0, (0, 0, 0.04), cyl(4.0, 0.12, 0.08))
link("torso_link1", 5.0, (0, 0, 0.06), cyl(5.0, 0.12, 0.12))
link("torso_link2", 9.0, (0, 0, 0.125), cyl(9.0, 0.13, 0.25))
link("torso_link3", 8.0, (0, 0, 0.11), cyl(8.0, 0.14, 0.22))
link("chest", 10.0, (0, 0, 0.12), box(10.0, 0.22, 0.36, 0.26))
joint("platform_joint", "fixed", "base_link", "torso_base", (0, 0, 0.62))
joint("torso_yaw", "revolute", "torso_base", "torso_link1", (0, 0, 0.08), Z, (-2.6, 2.6, 1.5, 200))
joint("torso_pitch", "revolute", "torso_link1", "torso_link2", (0, 0, 0.12), Y, (-0.35, 0.9, 1.2, 250))
joint("torso_pitch2", "revolute", "torso_link2", "torso_link3", (0, 0, 0.25), Y, (-0.35, 0.6, 1.2, 200))
joint("torso_roll", "revolute", "torso_link3", "chest", (0, 0, 0.22), X, (-0.4, 0.4, 1.2, 150))

# Right arm: shoulder pitch-roll-yaw at one point, elbow, wrist yaw-pitch-roll.
link("r_shoulder_link1", 0.8, (0, 0, 0), cyl(0.8, 0.05, 0.08))
link("r_shoulder_link2", 0.8, (0, 0, 0), cyl(0.8, 0.05, 0.08))
link("r_upper_arm", 2.3, (0, 0, -0.15), cyl(2.3, 0.045, 0.30))
link("r_forearm", 0.9, (0, 0, -0.07), cyl(0.9, 0.038, 0.14))
link("r_wrist_link1", 0.7, (0, 0, -0.07), cyl(0.7, 0.035, 0.14))
link("r_wrist_link2", 0.2, (0, 0, 0), cyl(0.2, 0.03, 0.04))
link("r_wrist_link3", 0.2, (0, 0, 0), cyl(0.2, 0.03, 0.04))
link("r_hand", 0.6, (0.01, 0, -0.06), box(0.6, 0.04, 0.09, 0.16))
joint("r_shoulder_pitch", "revolute", "chest", "r_shoulder_link1", (0, -0.21, 0.20), Y, (-3.1, 1.2, 4.0, 90))
joint("r_shoulder_roll", "revolute", "r_shoulder_link1", "r_shoulder_link2", (0, 0, 0), X, (-1.8, 0.25, 4.0, 90))
joint("r_shoulder_yaw", "revolute", "r_shoulder_link2", "r_upper_arm", (0, 0, 0), Z, (-2.0, 2.0, 4.5, 45))
joint("r_elbow", "revolute", "r_upper_arm", "r_forearm", (0, 0, -0.30), Y, (-2.4, 0.0, 4.5, 60))
joint("r_wrist_yaw", "revolute", "r_forearm", "r_wrist_link1", (0, 0, -0.14), Z, (-2.5, 2.5, 6.0, 15))
joint("r_wrist_pitch", "revolute", "r_wrist_link1", "r_wrist_link2", (0, 0, -0.14), Y, (-1.2, 1.2, 6.0, 15))
joint("r_wrist_roll", "revolute", "r_wrist_link2", "r_wrist_link3", (0, 0, 0), X, (-0.7, 0.7, 6.0, 15))
joint("r_hand_joint", "fixed", "r_wrist_link3", "r_hand", (0, 0, -0.04))
# The ball in the hand (a 7 cm ball of 57 g, a thin shell: I = 2/3 m r^2), its frame at the
# ball's centre with the axes of r_hand, so that +x is the aperture axis: chain base_link -> ball.
link("ball", 0.057, (0, 0, 0), (2 / 3 * 0.057 * 0.035**2,) * 3)
joint("ball_joint", "fixed", "r_hand", "ball", (0.045, 0, -0.07))

# Head (pan, tilt) with the cameras: off the throwing chain.
link("neck", 0.5, (0, 0, 0.03), cyl(0.5, 0.04, 0.06))
link("head", 2.0, (0.02, 0, 0.08), box(2.0, 0.18, 0.16, 0.2))
joint("head_pan", "revolute", "chest", "neck", (0, 0, 0.28), Z, (-1.5, 1.5, 2.0, 10))
joint("head_tilt", "revolute", "neck", "head", (0, 0, 0.06), Y, (-0.5, 0.9, 2.0, 10))

print('<?xml version="1.0"?>')
print('<!-- Generated by tools/gen_throwbot.py; see robots/README.md. -->')
print('<robot name="throwbot">')
print("\n".join(LINKS))
print("\n".join(JOINTS))
print('</robot>')
