"""Groan maps: for each pair of swept numeric names, a PNG with the class of every run (left,
with its legend) and the stick-slip frequency of the sustained groan (right, with its colour
bar), one row of panels per value of every other swept name (a swept vehicle, a third
parameter). Axes carry the units of the FMU's modelDescription; ticks are the axis' own round
values. A sweep of one name gets a strip of the classes over it, above the stick-slip
frequency."""
from __future__ import annotations

import itertools
import math
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.ticker  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.colors import BoundaryNorm, ListedColormap  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402

from .analysis import CLASSES  # noqa: E402

COLORS = {"holds": "#4e79a7", "slides": "#f28e2b", "locks": "#76b7b2",
          "transient groan": "#edc948", "sustained groan": "#e15759", "irregular": "#b07aa1",
          "failed": "#7f7f7f"}
NO_GROAN = "#eeeeee"         # frequency map: cells without sustained groan
SYMBOLS = {"beta": r"$\beta$", "tau": r"$\tau$", "force_offset": "force offset",
           "friction_gap": r"friction gap $\mu_s - \mu_k$", "slip_line": "slip line",
           "mu_s": r"$\mu_s$", "mu_k": r"$\mu_k$", "kd": r"$k_d$", "kb": r"$k_b$",
           "kt": r"$k_t$", "Jd": r"$J_d$", "Jr": r"$J_r$", "Jb": r"$J_b$", "Jt": r"$J_t$",
           "cd": r"$c_d$", "cb": r"$c_b$", "ct": r"$c_t$", "dd": r"$d_d$", "dt": r"$d_t$",
           "rb": r"$r_b$"}
# The scenario keys' units (the FMU's names take theirs from its modelDescription).
SCENARIO_UNITS = {"beta": "N", "tau": "s", "force_offset": "N", "friction_gap": "1",
                  "slip_line": "N", "stop_time": "s", "step_size": "s", "pedal_hold": "N"}
# A map with more rows of panels than this is not drawn (the terminal says so).
MAX_PANELS = 12


def unit_of(name: str, description=None) -> str | None:
    if name in SCENARIO_UNITS:
        return SCENARIO_UNITS[name]
    if description is not None and name in description.variables:
        return description.variables[name].unit
    return None


def label(name: str, description=None) -> str:
    """The axis label: symbol and unit, `-` for a dimensionless one."""
    unit = unit_of(name, description)
    shown = SYMBOLS.get(name, name)
    if unit is None:
        return shown
    return f"{shown} [{'-' if unit == '1' else unit}]"


def _edges(values: np.ndarray, log: bool) -> np.ndarray:
    """Cell edges around sorted grid values: midpoints (geometric ones on a log axis)."""
    v = np.log(values) if log else values
    if v.size == 1:
        half = abs(v[0]) * 0.05 or 0.5
        e = np.array([v[0] - half, v[0] + half])
    else:
        mid = (v[1:] + v[:-1]) / 2
        e = np.concatenate([[2 * v[0] - mid[0]], mid, [2 * v[-1] - mid[-1]]])
    if log:
        return np.exp(e)
    if values[0] >= 0 and e[0] < 0:     # a positive quantity's first cell stops at zero
        e[0] = 0.0
    return e


def _is_geometric(values: np.ndarray) -> bool:
    """Positive values with a constant ratio (0.1, 0.2, 0.4, 0.8) are drawn on a log axis."""
    if values.size < 3 or np.any(values <= 0):
        return False
    ratios = values[1:] / values[:-1]
    return bool(np.all(np.abs(ratios / ratios[0] - 1) < 1e-6) and ratios[0] > 1.5)


def _frequency_norm(rows: list):
    f = np.array([r["stick_slip_frequency"] for r in rows if r["class"] == "sustained groan"],
                 dtype=float)
    f = f[np.isfinite(f)]
    if not f.size:
        return None
    lo, hi = float(f.min()), float(f.max())
    if lo == hi:
        lo, hi = lo - 0.5, hi + 0.5
    return matplotlib.colors.Normalize(lo, hi)


def _grid_panel(ax_class, ax_freq, rows, a, b, cmap, norm, fnorm):
    xs = np.array(sorted({r[a] for r in rows}), dtype=float)
    ys = np.array(sorted({r[b] for r in rows}), dtype=float)
    cls = np.full((ys.size, xs.size), np.nan)
    freq = np.full((ys.size, xs.size), np.nan)
    for r in rows:
        i, j = int(np.searchsorted(ys, r[b])), int(np.searchsorted(xs, r[a]))
        cls[i, j] = CLASSES.index(r["class"])
        if r["class"] == "sustained groan":
            freq[i, j] = r["stick_slip_frequency"]
    log_x, log_y = _is_geometric(xs), _is_geometric(ys)
    ex, ey = _edges(xs, log_x), _edges(ys, log_y)
    ax_class.pcolormesh(ex, ey, np.ma.masked_invalid(cls), cmap=cmap, norm=norm)
    mesh = None
    if ax_freq is not None:
        ax_freq.set_facecolor(NO_GROAN)
        if fnorm is not None:
            mesh = ax_freq.pcolormesh(ex, ey, np.ma.masked_invalid(freq), cmap="viridis",
                                      norm=fnorm)
    for ax in (ax_class, ax_freq):
        if ax is None:
            continue
        # A geometric grid (0.05, 0.1, 0.2, ...) is drawn on a log axis ticked at its values.
        if log_x:
            ax.set_xscale("log")
            ax.set_xticks(xs, [_value(v) for v in xs])
            ax.xaxis.set_minor_locator(matplotlib.ticker.NullLocator())
        if log_y:
            ax.set_yscale("log")
            ax.set_yticks(ys, [_value(v) for v in ys])
            ax.yaxis.set_minor_locator(matplotlib.ticker.NullLocator())
        ax.set_xlim(ex[0], ex[-1])
        ax.set_ylim(ey[0], ey[-1])
        ax.grid(False)
    return mesh


def _sample_panel(ax_class, ax_freq, rows, a, b, cmap, norm, fnorm):
    x = np.array([r[a] for r in rows], dtype=float)
    y = np.array([r[b] for r in rows], dtype=float)
    c = np.array([CLASSES.index(r["class"]) for r in rows])
    ax_class.scatter(x, y, c=c, cmap=cmap, norm=norm, s=14, edgecolors="none")
    groan = np.array([r["class"] == "sustained groan" for r in rows])
    f = np.array([r["stick_slip_frequency"] for r in rows], dtype=float)
    mesh = None
    if ax_freq is not None:
        ax_freq.scatter(x[~groan], y[~groan], color="#cccccc", s=10, edgecolors="none")
        if fnorm is not None and groan.any():
            mesh = ax_freq.scatter(x[groan], y[groan], c=f[groan], cmap="viridis", norm=fnorm,
                                   s=14, edgecolors="none")
    return mesh


def heatmap(rows: list, a: str, b: str, others: list, path: pathlib.Path, grid: bool,
            title: str, description=None) -> pathlib.Path:
    """Class map and frequency map of a x b; one row of panels per combination of the values
    of `others` (the other swept names of a grid)."""
    cmap = ListedColormap([COLORS[c] for c in CLASSES])
    norm = BoundaryNorm(np.arange(len(CLASSES) + 1) - 0.5, cmap.N)
    fnorm = _frequency_norm(rows)
    combos = sorted({tuple(r[o] for o in others) for r in rows}, key=_order) if others \
        else [()]
    n = len(combos)
    fig, axes = plt.subplots(n, 2, figsize=(11.5, 1.0 + 3.9 * n), squeeze=False,
                             sharex=True, sharey=True, layout="constrained")
    mesh = None
    for (ax_class, ax_freq), combo in zip(axes, combos):
        sel = [r for r in rows if tuple(r[o] for o in others) == combo]
        panel = _grid_panel if grid else _sample_panel
        mesh = panel(ax_class, ax_freq, sel, a, b, cmap, norm, fnorm) or mesh
        where = ", ".join(f"{o} = {_value(v)}" for o, v in zip(others, combo))
        ax_class.set_title(f"class{': ' + where if where else ''} ({len(sel)} runs)",
                           fontsize=9)
        ax_freq.set_title("stick-slip frequency" + (f": {where}" if where else ""), fontsize=9)
        ax_class.set_ylabel(label(b, description))
        for ax in (ax_class, ax_freq):
            ax.tick_params(labelbottom=True)
            ax.set_xlabel(label(a, description))
    present = sorted({r["class"] for r in rows}, key=CLASSES.index)
    fig.legend(handles=[Patch(color=COLORS[c], label=c) for c in present],
               loc="outside lower left", ncol=len(present), fontsize=8, frameon=False,
               title="class", title_fontsize=8)
    if mesh is not None:
        fig.colorbar(mesh, ax=list(axes[:, 1]),
                     label="stick-slip frequency of the sustained groan [Hz]\n"
                           "(grey: no sustained groan)")
    fig.suptitle(title, fontsize=11)
    return _save(fig, path)


def _save(fig, path: pathlib.Path) -> pathlib.Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=100, bbox_inches="tight")
    plt.close(fig)
    return path


def _order(v):
    """Numbers in numeric order; names (vehicle) in alphabetical order; tuples by element."""
    if isinstance(v, tuple):
        return tuple(_order(x) for x in v)
    return (isinstance(v, str), v if isinstance(v, str) else "",
            0 if isinstance(v, str) else v)


def _value(v) -> str:
    return f'"{v}"' if isinstance(v, str) else f"{v:.4g}"


def strip(rows: list, a: str, path: pathlib.Path, title: str, description=None) -> pathlib.Path:
    """One swept name: the class of each run as a coloured mark along it (top) and the
    stick-slip frequency of the sustained-groan runs (bottom)."""
    fig, (top, bottom) = plt.subplots(2, 1, sharex=True, figsize=(7.5, 4.2),
                                      gridspec_kw={"height_ratios": (1, 4)})
    present = sorted({r["class"] for r in rows}, key=CLASSES.index)
    values = [r[a] for r in rows]
    names = sorted({v for v in values if isinstance(v, str)})
    x = np.array([names.index(v) if isinstance(v, str) else v for v in values], dtype=float)
    if names:                                     # vehicle: one position per preset
        bottom.set_xticks(range(len(names)), names)
    top.scatter(x, np.zeros_like(x), c=[COLORS[r["class"]] for r in rows], marker="|", s=400)
    top.set_yticks([])
    top.set_title(title)
    groan = np.array([r["class"] == "sustained groan" for r in rows])
    f = np.array([r["stick_slip_frequency"] for r in rows], dtype=float)
    bottom.plot(x[groan], f[groan], "o", color=COLORS["sustained groan"], ms=4)
    bottom.set(xlabel=label(a, description) if not names else a,
               ylabel="stick-slip frequency [Hz]")
    if not groan.any():
        bottom.text(0.5, 0.5, "no run groans steadily", ha="center", va="center",
                    transform=bottom.transAxes, color="0.4")
    top.legend(handles=[Patch(color=COLORS[c], label=c) for c in present], loc="upper left",
               bbox_to_anchor=(1.01, 1.0), fontsize=8, title="class", title_fontsize=7)
    return _save(fig, path)


def heatmaps(rows: list, spec, out: pathlib.Path, description=None, echo=print) -> list:
    names = spec.swept
    grid = spec.samples is None
    fixed = "" if "vehicle" in names else f'vehicle "{spec.scenario["vehicle"]}", '
    numeric = [n for n in names if n != "vehicle"]
    paths = []
    if len(names) == 1 or (not numeric and names):
        a = names[0]
        title = f"groan map over {a}: {fixed}{len(rows)} runs"
        paths.append(strip(rows, a, out / f"groan-{a}.png", title, description))
        return paths
    if len(numeric) == 1:       # one numeric name and the vehicle: a strip per vehicle
        a = numeric[0]
        for vehicle in sorted({r["vehicle"] for r in rows}):
            sel = [r for r in rows if r["vehicle"] == vehicle]
            title = f'groan map over {a}: vehicle "{vehicle}", {len(sel)} runs'
            paths.append(strip(sel, a, out / f"groan-{a}-{vehicle}.png", title, description))
        return paths
    for a, b in itertools.combinations(numeric, 2):
        others = [n for n in names if n not in (a, b)] if grid else []
        panels = len({tuple(r[o] for o in others) for r in rows})
        if panels > MAX_PANELS:
            echo(f"groan map of {a} x {b} not drawn: {panels} panels, one per value of "
                 f"{', '.join(others)} (at most {MAX_PANELS})")
            continue
        what = (f"one row per value of {', '.join(others)}" if others else
                "" if grid else f"{len(names)} sampled names, projected" if len(names) > 2
                else "random samples")
        title = (f"groan map of {a} x {b}: {fixed}{len(rows)} runs"
                 + (f"; {what}" if what else ""))
        paths.append(heatmap(rows, a, b, others, out / f"heatmap-{a}-{b}.png", grid, title,
                             description))
    return paths
