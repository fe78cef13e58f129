#!/usr/bin/env python3
"""Draw what the firmware's VFH+ planner (vfh_evaluate) sees in one scene: docs/img/vfh_scene.png.

    plot_vfh_scene.py [OUT.png]

The scene is evaluated by the firmware itself (through iqp.binding), so the figure shows the
C results: the 20 sectors relative to the goal bearing, shaded by the rule that blocks them
(rule 1: an obstacle or wall nearer than the goal; rule 2: outside the turning window), the
free distance of each sector, the enlarged obstacle discs, the turning circles at the
current speed, and the chosen heading.  Floating point is used here, for drawing only.
"""
from __future__ import annotations

import math
import sys
from pathlib import Path

TOP = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(TOP), str(TOP / "tools")]

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.patches import Circle, Rectangle, Wedge  # noqa: E402

from iqp.binding import load  # noqa: E402

OUT = TOP / "docs" / "img" / "vfh_scene.png"

# The scene: the robot at 0.8 m/s heading east to a goal 0.7 m ahead, another robot on the way
# (rule 1 blocks the goal's sector and its neighbours), one close on the left (it meets the
# left turning circle: rule 2 masks everything left of it), one far off that blocks nothing.
ROBOT = (0.55, 0.80)
HEADING = 0.0
SPEED = 0.8
GOAL = (1.25, 0.80)
OBSTACLES = [(1.00, 0.80), (0.80, 1.02), (1.60, 0.35)]


def main(argv: list[str]) -> int:
    out_path = Path(argv[0]) if argv else OUT
    fw = load()
    ffi, lib = fw.ffi, fw.lib
    P, A, S = fw.bits("POS"), fw.bits("ANGLE"), fw.bits("SPEED")
    m = lambda v: round(v * 2**P)  # noqa: E731
    goal = ffi.new("vec2_t *", {"x_m": m(GOAL[0]), "y_m": m(GOAL[1])})
    obs = ffi.new("obstacles_t *")
    for i, (x, y) in enumerate(OBSTACLES):
        obs.pos[i].x_m, obs.pos[i].y_m = m(x), m(y)
    obs.valid = (1 << len(OBSTACLES)) - 1
    r = ffi.new("vfh_result_t *")
    lib.vfh_evaluate(m(ROBOT[0]), m(ROBOT[1]), round(HEADING * 2**A), round(SPEED * 2**S), goal, obs, r)

    n = fw.k("vfh_sectors")
    beta = r.goal_bearing_rad / 2**A
    enlarge = fw.k("vfh_enlarge") / 2**P
    fx, fy = fw.k("field_x") / 2**P, fw.k("field_y") / 2**P
    wx, wy = fw.range("vfh_wall_x"), fw.range("vfh_wall_y")

    fig, ax = plt.subplots(figsize=(8.8, 7.4))
    ax.add_patch(Rectangle((0, 0), fx, fy, fill=False, lw=2, color="k"))
    ax.add_patch(Rectangle((wx[0] / 2**P, wy[0] / 2**P), (wx[1] - wx[0]) / 2**P, (wy[1] - wy[0]) / 2**P,
                           fill=False, lw=1, ls=":", color="k"))
    for k in range(n):
        centre = math.degrees(beta) + k * 360 / n
        dist = r.dist_m[k] / 2**P
        turn = r.blocked_turn >> k & 1
        goal_b = r.blocked_goal >> k & 1
        colour = "tab:red" if goal_b else ("tab:orange" if turn else "tab:green")
        ax.add_patch(Wedge(ROBOT, dist, centre - 180 / n, centre + 180 / n, color=colour,
                           alpha=0.28 if k != r.chosen else 0.6, lw=0.5))
        ax.text(ROBOT[0] + 0.09 * math.cos(math.radians(centre)),
                ROBOT[1] + 0.09 * math.sin(math.radians(centre)), str(k), fontsize=6,
                ha="center", va="center")
    for (x, y) in OBSTACLES:
        ax.add_patch(Circle((x, y), fw.k("robot_radius") / 2**P, color="0.2"))
        ax.add_patch(Circle((x, y), enlarge, fill=False, ls="--", color="0.2"))
    rad = r.turn_radius_m / 2**P
    nx, ny = -math.sin(HEADING), math.cos(HEADING)
    for side, label in ((-1, "right"), (1, "left")):
        ax.add_patch(Circle((ROBOT[0] + side * rad * nx, ROBOT[1] + side * rad * ny), rad,
                            fill=False, color="tab:blue", lw=0.8))
    ax.annotate("", xy=(ROBOT[0] + 0.35 * math.cos(HEADING), ROBOT[1] + 0.35 * math.sin(HEADING)),
                xytext=ROBOT, arrowprops=dict(arrowstyle="->", color="tab:blue", lw=1.5))
    if r.chosen >= 0:
        h = r.heading_rad / 2**A
        ax.annotate("", xy=(ROBOT[0] + 0.6 * math.cos(h), ROBOT[1] + 0.6 * math.sin(h)),
                    xytext=ROBOT, arrowprops=dict(arrowstyle="->", color="k", lw=2))
    ax.plot(*GOAL, marker="*", ms=16, color="gold", mec="k")
    ax.plot([ROBOT[0], GOAL[0]], [ROBOT[1], GOAL[1]], ":", color="k", lw=0.8)
    ax.add_patch(Circle(ROBOT, fw.k("robot_radius") / 2**P, color="tab:blue", alpha=0.7))
    ax.set_xlim(-0.05, fx + 0.05)
    ax.set_ylim(-0.05, fy + 0.05)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(f"vfh_evaluate at {SPEED} m/s: chosen sector {r.chosen} "
                 f"(green free, red rule 1, orange rule 2; blue: turning circles r = {rad:.2f} m)",
                 fontsize=9)
    out_path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out_path, dpi=110, bbox_inches="tight")
    print(f"{out_path}: chosen {r.chosen}, blocked {r.blocked:#07x} "
          f"(rule 1 {r.blocked_goal:#07x}, rule 2 {r.blocked_turn:#07x})")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
