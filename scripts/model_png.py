"""Draws packaging/model.png: the schematic of BrakeGroan's four-degree-of-freedom model, which
the packaging step puts at the FMU's root (FMI 2.0 lets importers show it as the model's icon).

Drive inertia Jd -- kd/cd -- rotor Jr -- kt/ct -- tire/vehicle Jt; dd and dt to ground; the rotor
rubs on the brake (caliper/knuckle) Jb through the friction contact (rb, mu_s, mu_k, Fn), and Jb
is held to ground by kb/cb. Inputs: Td on Jd, Tv on Jt, Fn on the pads.

usage: scripts/model_png.py [OUTPUT]   (default packaging/model.png)
"""
from __future__ import annotations

import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import FancyArrowPatch, Rectangle  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[1]
LINE = dict(color="black", lw=1.6, solid_capstyle="round")
BODY_W, BODY_H = 1.5, 1.3          # inertia boxes
BRANCH = 0.32                      # half the distance between a spring and its damper


def _frame(p0, p1):
    p0, p1 = np.asarray(p0, float), np.asarray(p1, float)
    along = (p1 - p0) / np.linalg.norm(p1 - p0)
    return p0, p1, along, np.array([-along[1], along[0]])


def spring(ax, p0, p1, coils=5, width=0.18):
    p0, p1, along, normal = _frame(p0, p1)
    length = np.linalg.norm(p1 - p0)
    lead = 0.2 * length
    s = np.linspace(lead, length - lead, 2 * coils + 1)
    zig = [p0] + [p0 + along * si + normal * width * (0 if i in (0, 2 * coils) else
                                                       (1 if i % 2 else -1))
                  for i, si in enumerate(s)] + [p1]
    ax.plot(*np.array(zig).T, **LINE)


def dashpot(ax, p0, p1, width=0.2):
    p0, p1, along, normal = _frame(p0, p1)
    length = np.linalg.norm(p1 - p0)
    a, b = p0 + along * 0.38 * length, p0 + along * 0.58 * length
    ax.plot(*np.array([p0, b - along * 0.06 * length]).T, **LINE)           # piston rod
    ax.plot(*np.array([b - along * 0.06 * length + normal * width * 0.8,
                       b - along * 0.06 * length - normal * width * 0.8]).T, **LINE)  # piston
    cup = [a + normal * width, b + normal * width, b - normal * width, a - normal * width]
    ax.plot(*np.array(cup).T, **LINE)                                        # cylinder
    ax.plot(*np.array([b, p1]).T, **LINE)


def spring_damper(ax, p0, p1, spring_label, damper_label):
    """A spring and a damper in parallel between p0 and p1 (labels beside each)."""
    p0, p1, along, normal = _frame(p0, p1)
    for side, draw, label in ((+1, spring, spring_label), (-1, dashpot, damper_label)):
        q0, q1 = p0 + side * BRANCH * normal, p1 + side * BRANCH * normal
        draw(ax, q0, q1)
        mid = (q0 + q1) / 2 + side * 0.42 * normal
        ax.text(*mid, label, ha="center", va="center", fontsize=12, style="italic")
    ax.plot(*np.array([p0 + BRANCH * normal, p0 - BRANCH * normal]).T, **LINE)
    ax.plot(*np.array([p1 + BRANCH * normal, p1 - BRANCH * normal]).T, **LINE)


def ground(ax, x, y, half=0.75):
    ax.plot([x - half, x + half], [y, y], color="black", lw=2)
    for xi in np.linspace(x - half, x + half - 0.15, 8):
        ax.plot([xi, xi + 0.15], [y, y - 0.18], color="black", lw=1)


def body(ax, x, y, name, role, w=BODY_W, h=BODY_H):
    ax.add_patch(Rectangle((x - w / 2, y - h / 2), w, h, facecolor="#dbe7f3",
                           edgecolor="black", lw=1.8, zorder=3))
    ax.text(x, y + 0.12, name, ha="center", va="center", fontsize=15, style="italic", zorder=4)
    ax.text(x, y - 0.32, role, ha="center", va="center", fontsize=9, zorder=4)


def torque(ax, x, y, label, color="#b03030"):
    """A curved arrow: an input torque on the body at (x, y)."""
    arrow = FancyArrowPatch((x - 0.55, y), (x + 0.55, y), connectionstyle="arc3,rad=-0.9",
                            arrowstyle="-|>", mutation_scale=16, lw=1.8, color=color, zorder=5)
    ax.add_patch(arrow)
    ax.text(x, y + 0.78, label, ha="center", va="center", fontsize=12, color=color)


def draw(path: pathlib.Path) -> pathlib.Path:
    fig, ax = plt.subplots(figsize=(8.0, 5.4), dpi=100)
    xd, xr, xt, y = 0.0, 4.2, 8.4, 0.0
    yb, yg = -2.75, -5.0
    body(ax, xd, y, "Jd", "drive")
    body(ax, xr, y, "Jr", "brake rotor")
    body(ax, xt, y, "Jt", "tire / vehicle")
    body(ax, xr, yb, "Jb", "brake (caliper)", w=1.9, h=1.0)
    spring_damper(ax, (xd + BODY_W / 2, y), (xr - BODY_W / 2, y), "kd", "cd")
    spring_damper(ax, (xr + BODY_W / 2, y), (xt - BODY_W / 2, y), "kt", "ct")
    spring_damper(ax, (xr, yb - 0.5), (xr, yg), "kb", "cb")
    ground(ax, xr, yg)
    for x, label in ((xd, "dd"), (xt, "dt")):
        dashpot(ax, (x, y - BODY_H / 2), (x, yb))
        ax.text(x + 0.45, (y - BODY_H / 2 + yb) / 2, label, ha="left", va="center",
                fontsize=12, style="italic")
        ground(ax, x, yb)
    # The friction contact: the pad between rotor and brake, pressed with the normal force.
    top, bottom = y - BODY_H / 2, yb + 0.5
    ax.add_patch(Rectangle((xr - 0.5, bottom), 1.0, top - bottom, facecolor="#f0d9a8",
                           edgecolor="black", hatch="////", lw=1.2, zorder=2))
    ax.text(xr - 0.7, (top + bottom) / 2, "friction\nrb, μs, μk", ha="right", va="center",
            fontsize=10)
    ax.add_patch(FancyArrowPatch((xr + 1.45, (top + bottom) / 2), (xr + 0.55, (top + bottom) / 2),
                                 arrowstyle="-|>", mutation_scale=16, lw=1.8, color="#2060a0"))
    ax.text(xr + 1.55, (top + bottom) / 2, "Fn", ha="left", va="center", fontsize=12,
            color="#2060a0")
    torque(ax, xd, y + BODY_H / 2 + 0.15, "Td")
    torque(ax, xt, y + BODY_H / 2 + 0.15, "Tv")
    ax.set_xlim(-1.3, 9.7)
    ax.set_ylim(-5.5, 1.9)
    ax.set_aspect("equal")
    ax.axis("off")
    fig.tight_layout(pad=0.2)
    path.parent.mkdir(parents=True, exist_ok=True)
    # No metadata: the same picture gives the same bytes.
    fig.savefig(path, metadata={"Software": None})
    plt.close(fig)
    return path


if __name__ == "__main__":
    target = pathlib.Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "packaging" / "model.png"
    print(draw(target))
