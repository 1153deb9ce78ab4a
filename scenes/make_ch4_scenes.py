#!/usr/bin/env python3
"""Writes scenes/ch4-1.yaml ... scenes/ch4-5.yaml, the five dual-arm benchmarks
of seed ch. 4.3.4 (Fig. 4.2), from one description, so that the robot,
tables, cube, grasps and placement regions cannot drift apart between them.
Only the walls and the conveyor differ:

  ch4-1  no walls: the left arm may pick and place the cube directly;
  ch4-2  the lower wall between the two tables: a hand-over above it;
  ch4-3  lower and upper wall with a 0.4 m opening between them;
  ch4-4  the same with a 0.2 m opening;
  ch4-5  as ch4-4, the cube on a conveyor moving away from the wall at 5 cm/s.

Run from anywhere: python3 scenes/make_ch4_scenes.py (--check: only report
whether the files on disk are what it would write). Standard library only.
What the walls block is verified by tests/scene/ch4_scenes_test.cpp; the
layout is described in scenes/README.md.
"""
import math
import os
import re
import sys

HERE = os.path.dirname(os.path.abspath(__file__))

# --- Robot: robots/dual_iiwa14.urdf at the world origin --------------------
# Torso plate x in [-0.2, 0.2], y in [-0.6, 0.6], z in [0, 0.1]; the arms
# stand on it at y = +0.4 (left) and y = -0.4 (right), facing +x.
URDF = "../robots/dual_iiwa14.urdf"
LIMITS_SIDECAR = os.path.join(HERE, "..", "robots", "iiwa14.limits.yaml")
ARMS = ("left", "right")
# Start configuration of each arm (joint 2, 4, 6; the others 0): upper arm
# leaning forward, gripper pointing down about 0.25 m above the table in
# front of its own shoulder, clear of the walls at y = 0.
HOME = {"iiwa_joint_2": 0.4, "iiwa_joint_4": -1.5, "iiwa_joint_6": 1.0}

# --- Tables ----------------------------------------------------------------
# Two solid blocks from the floor, one each side of the plane y = 0, with a
# gap between them where the walls stand.
TABLE_TOP = 0.25               # [m] table height: the shoulders are at 0.46 m
TABLE_X = (0.30, 0.90)         # [m] from 0.1 m in front of the torso
TABLE_Y = (0.03, 0.90)         # [m] |y| range of each table (mirrored)

# --- Walls (seed: "the lower obstacle" and the upper one) ------------------
# Panels in the plane y = 0 halfway between the arms, a divider that runs
# through the torso plate (their overlap is an allowed pair) and spans every
# x and z either arm reaches (1.09 m from its shoulder, held cube included):
# an arm can pass to the other side only above the lower wall, and with both
# walls only through the opening between them. The tests check this cover.
WALL_THICKNESS = 0.04          # [m] along y
WALL_X = (-1.20, 1.20)         # [m] behind the robot to beyond the tables
LOWER_WALL_TOP = 0.55          # [m] 0.30 m above the tables
UPPER_WALL_TOP = 1.80          # [m] above anything the arms reach (< 1.56 m)

# --- Cube and regions --------------------------------------------------------
CUBE = 0.05                    # [m] edge; the gripper opens to 0.052 m
# Placement regions (world x, y of the cube centre). The right table's
# region holds the start; the left table's region is the goal. Both are
# sampled: a planner may put the cube down there to change its grasp.
START_REGION = ((0.50, 0.64), (-0.35, -0.10))
GOAL_REGION = ((0.50, 0.64), (0.10, 0.35))
START_XY = (0.55, -0.15)       # [m] world x, y of the cube at the start
START_YAW = 0.0

# --- Conveyor (ch4-5) --------------------------------------------------------
# A belt on the far half of the right table, running along y; the cube rides
# on it away from the wall (-y) at 5 cm/s (seed 4.3.4).
CONVEYOR_X = (0.68, 0.82)      # [m] belt width along x
CONVEYOR_Y = (-0.88, -0.08)    # [m] belt length along y
CONVEYOR_HEIGHT = 0.03         # [m] belt top above the table
CONVEYOR_SPEED = 0.05          # [m/s]
CONVEYOR_START_Y = -0.15       # [m] world y of the cube at t = 0

VARIANTS = {
    1: {"walls": None, "conveyor": False,
        "what": "Benchmark 1: no walls; the left arm may pick and place the cube directly"},
    2: {"walls": "lower", "conveyor": False,
        "what": "Benchmark 2: the lower wall forces a hand-over from the right arm to the left one above it"},
    3: {"walls": 0.4, "conveyor": False,
        "what": "Benchmark 3: lower and upper wall, hand-over through a 0.4 m opening"},
    4: {"walls": 0.2, "conveyor": False,
        "what": "Benchmark 4: lower and upper wall, hand-over through a 0.2 m opening"},
    5: {"walls": 0.2, "conveyor": True,
        "what": "Benchmark 5: as 4, the cube on a conveyor moving away from the wall at 5 cm/s"},
}


def read_acceleration_limits():
    """The sidecar's per-joint values (keys without prefix). The dual URDF's
    joint names carry the prefix already, so the scene lists them inline."""
    limits = {}
    with open(LIMITS_SIDECAR) as f:
        for line in f:
            m = re.match(r"^\s+(iiwa_joint_\d):\s*([0-9.]+)\s*$", line)
            if m:
                limits[m.group(1)] = float(m.group(2))
    if sorted(limits) != ["iiwa_joint_%d" % i for i in range(1, 8)]:
        raise SystemExit("%s: expected acceleration limits of iiwa_joint_1..7, got %s" %
                         (LIMITS_SIDECAR, sorted(limits)))
    return limits


def num(v):
    """A number as YAML text: at most 6 decimals, no trailing zeros."""
    if abs(v) < 5e-7:
        return "0"
    s = ("%.6f" % v).rstrip("0").rstrip(".")
    return s


def vec(*vs):
    return "[" + ", ".join(num(v) for v in vs) + "]"


def box(name, lo, hi, comment=None):
    """A world-frame obstacle: one box from corner lo to corner hi."""
    size = [h - l for l, h in zip(lo, hi)]
    centre = [0.5 * (l + h) for l, h in zip(lo, hi)]
    out = ""
    if comment:
        out += "  # %s\n" % comment
    out += "  - name: %s\n" % name
    out += "    pose: {xyz: %s}\n" % vec(*centre)
    out += "    shapes:\n"
    out += "      - {type: box, size: %s}\n" % vec(*size)
    return out


def region(name, xy_range, origin, sample=True):
    """A placement region given in world x, y, written in the surface frame
    whose origin is at world x, y `origin` (axes aligned with the world)."""
    (x0, x1), (y0, y1) = xy_range
    line = "      - {name: %s, min: %s, max: %s" % (name, vec(x0 - origin[0], y0 - origin[1]),
                                                   vec(x1 - origin[0], y1 - origin[1]))
    if not sample:
        line += ", sample: false"
    return line + "}\n"


def scene(n, limits):
    v = VARIANTS[n]
    walls = v["walls"]
    conveyor = v["conveyor"]
    half_t = 0.5 * WALL_THICKNESS
    table_x_mid = 0.5 * (TABLE_X[0] + TABLE_X[1])
    table_y_mid = 0.5 * (TABLE_Y[0] + TABLE_Y[1])
    right_surface = (table_x_mid, -table_y_mid)
    left_surface = (table_x_mid, table_y_mid)

    out = ("# Generated by scenes/make_ch4_scenes.py; edit that script, not this file.\n"
           "# Seed ch. 4.3.4 (Fig. 4.2), %s.\n"
           "# Dual-arm robot (robots/dual_iiwa14.urdf, arms at y = +-0.4 facing +x),\n"
           "# two tables either side of the plane y = 0, a %s m cube that starts on the\n"
           "# right (y < 0) and must end on the left table. scenes/README.md describes\n"
           "# the layout; tests/scene/ch4_scenes_test.cpp verifies what blocks what.\n"
           "# Format: docs/scene-format.md. Units: metres, radians, seconds.\n") % (v["what"], num(CUBE))
    out += "name: ch4-%d\n\n" % n

    out += "robots:\n  - name: dual\n    urdf: %s\n" % URDF
    out += "    # robots/iiwa14.limits.yaml, keyed by the dual URDF's prefixed joint names [rad/s^2]\n"
    out += "    acceleration_limits:\n"
    for arm in ARMS:
        out += "".join("      %s_%s: %s\n" % (arm, j, num(limits[j])) for j in sorted(limits))
    out += "\n"

    out += "grippers:\n"
    for arm in ARMS:
        out += ("  - name: %s_hand\n    robot: dual\n    link: %s_grasp_frame  # z: approach, y: closing axis\n"
                "    touch_links: [%s_gripper_finger_left, %s_gripper_finger_right]\n") % (arm, arm, arm, arm)
    out += "\n"

    if conveyor:
        out += "frames:\n"
        out += "  # The belt: the cube on it moves away from the wall (-y).\n"
        out += "  - name: belt\n"
        out += "    pose: {xyz: %s}\n" % vec(0.5 * (CONVEYOR_X[0] + CONVEYOR_X[1]), CONVEYOR_START_Y,
                                           TABLE_TOP + CONVEYOR_HEIGHT)
        out += "    linear_velocity: %s  # [m/s]\n\n" % vec(0, -CONVEYOR_SPEED, 0)

    out += "obstacles:\n"
    out += "  - name: floor\n    shapes:\n      - {type: box, size: [3, 3, 0.02], pose: {xyz: [0, 0, -0.01]}}\n"
    out += box("right_table", (TABLE_X[0], -TABLE_Y[1], 0), (TABLE_X[1], -TABLE_Y[0], TABLE_TOP),
               "Solid tables from the floor, %s m high." % num(TABLE_TOP))
    out += box("left_table", (TABLE_X[0], TABLE_Y[0], 0), (TABLE_X[1], TABLE_Y[1], TABLE_TOP))
    if walls is not None:
        out += box("lower_wall", (WALL_X[0], -half_t, 0), (WALL_X[1], half_t, LOWER_WALL_TOP),
                   "The lower wall: a divider between the arms and the tables, %s m above them."
                   % num(LOWER_WALL_TOP - TABLE_TOP))
    if walls not in (None, "lower"):
        bottom = LOWER_WALL_TOP + walls
        out += box("upper_wall", (WALL_X[0], -half_t, bottom), (WALL_X[1], half_t, UPPER_WALL_TOP),
                   "The upper wall: the opening between the walls is %s m high (z %s..%s)."
                   % (num(walls), num(LOWER_WALL_TOP), num(bottom)))
    if conveyor:
        out += box("conveyor", (CONVEYOR_X[0], CONVEYOR_Y[0], TABLE_TOP),
                   (CONVEYOR_X[1], CONVEYOR_Y[1], TABLE_TOP + CONVEYOR_HEIGHT),
                   "The conveyor's body on the right table (static; its belt surface moves).")
    out += "\n"

    out += "objects:\n  - name: cube\n    shapes:\n      - {type: box, size: %s}\n" % vec(CUBE, CUBE, CUBE)
    out += "    grasps: cube_faces  # six faces, fingers on two opposite faces: quarter turns about the approach\n"
    out += "    faces: cube\n\n"

    out += "surfaces:\n"
    out += "  - name: right_table\n    pose: {xyz: %s}\n    obstacle: right_table\n    regions:\n" % vec(
        right_surface[0], right_surface[1], TABLE_TOP)
    out += "      # The right arm reaches all of it%s.\n" % ("" if walls is None else "; the left arm, past the wall, none of it")
    out += region("start", START_REGION, right_surface)
    out += "  - name: left_table\n    pose: {xyz: %s}\n    obstacle: left_table\n    regions:\n" % vec(
        left_surface[0], left_surface[1], TABLE_TOP)
    out += "      # The left arm reaches all of it%s.\n" % ("" if walls is None else "; the right arm, past the wall, none of it")
    out += region("goal", GOAL_REGION, left_surface)
    if conveyor:
        out += "  - name: conveyor  # the belt's top, moving with it\n    frame: belt\n    obstacle: conveyor\n"
        out += "    regions:\n"
        out += "      # Start placements only: nothing is put down on the moving belt.\n"
        out += "      - {name: start, min: [-0.01, -0.01], max: [0.01, 0.01], sample: false}\n"
    out += "\n"

    out += "allowed_collisions:\n  - [torso, floor]  # the torso plate stands on the floor\n"
    if walls is not None:
        out += "  - [torso, lower_wall]  # the divider runs through the torso plate\n"
    out += "\n"

    out += "collision:\n  segment_resolution: 0.01  # [m] of robot-point displacement per check\n\n"

    out += "configurations:\n"
    out += "  # Both arms leaning forward, grippers pointing down above their own table.\n"
    out += "  home: {%s,\n" % ", ".join("%s_%s: %s" % (ARMS[0], j, num(HOME[j])) for j in sorted(HOME))
    out += "         %s}\n\n" % ", ".join("%s_%s: %s" % (ARMS[1], j, num(HOME[j])) for j in sorted(HOME))

    out += "tasks:\n  ch4-%d:\n    description: \"%s\"\n" % (n, v["what"])
    out += "    start:\n      configuration: home\n      objects:\n"
    if conveyor:
        out += "        cube: {placed: {surface: conveyor, xy: [0, 0], yaw: %s, face: bottom}}\n" % num(START_YAW)
    else:
        out += "        cube: {placed: {surface: right_table, xy: %s, yaw: %s, face: bottom}}\n" % (
            vec(START_XY[0] - right_surface[0], START_XY[1] - right_surface[1]), num(START_YAW))
    out += "    goal:\n      objects:\n        cube: {surface: left_table, region: goal, orientation: any}\n"
    return out


def main():
    check = sys.argv[1:] == ["--check"]
    if sys.argv[1:] and not check:
        raise SystemExit("usage: make_ch4_scenes.py [--check]")
    limits = read_acceleration_limits()
    stale = []
    for n in sorted(VARIANTS):
        path = os.path.join(HERE, "ch4-%d.yaml" % n)
        text = scene(n, limits)
        if check:
            current = open(path).read() if os.path.exists(path) else None
            if current != text:
                stale.append(path)
            continue
        with open(path, "w") as f:
            f.write(text)
    if stale:
        raise SystemExit("out of date (run scenes/make_ch4_scenes.py): " + ", ".join(stale))


if __name__ == "__main__":
    main()
