"""A picture of a skill's net with matplotlib (no Graphviz binary needed).

The layout is compskill's own layered one (:mod:`compskill.petri._layout`): a breadth-first
search from the initially marked places gives the columns. Places are circles with their tokens
(dots, or a number above three; terminal places drawn with a double ring, green for success and
red for failure), transitions black bars labelled with their name, lambda and condition, arcs
arrows (self-loops drawn as a loop above the transition, weights other than 1 written on the
arc). matplotlib is imported only when a picture is drawn, and pyplot never (no global figure
state, any backend).
"""

from __future__ import annotations

import os
import textwrap
from pathlib import Path
from typing import Any

from compskill._io import atomic_path
from compskill.petri._layout import positions
from compskill.petri.apn import AdaptivePetriNet
from compskill.petri.definition import SkillDefinition

__all__ = ["draw_net", "write_png"]

_R = 0.32  # place radius
_BAR = (0.09, 0.55)  # transition bar width, height
_COLOURS = {"normal": "black", "success": "#1b7a1b", "failure": "#b22222"}


def _as_net(skill: Any) -> tuple[AdaptivePetriNet, str]:
    if isinstance(skill, SkillDefinition):
        return skill.net, skill.name
    if isinstance(skill, AdaptivePetriNet):
        return skill, "net"
    raise TypeError(f"skill: expected a SkillDefinition or AdaptivePetriNet, got {skill!r}")


def _edge(ax: Any, a: tuple[float, float], b: tuple[float, float], w: int) -> None:
    from matplotlib.patches import FancyArrowPatch

    rad = 0.0 if a[0] < b[0] else 0.35
    arrow = FancyArrowPatch(
        a,
        b,
        arrowstyle="-|>",
        mutation_scale=10,
        lw=0.9,
        color="0.25",
        connectionstyle=f"arc3,rad={rad}",
        shrinkA=0,
        shrinkB=0,
        zorder=1,
    )
    ax.add_patch(arrow)
    if w != 1:
        ax.text((a[0] + b[0]) / 2, (a[1] + b[1]) / 2 + 0.08, str(w), fontsize=7, ha="center")


def _toward(a: tuple[float, float], b: tuple[float, float], r: float) -> tuple[float, float]:
    dx, dy = b[0] - a[0], b[1] - a[1]
    n = max((dx * dx + dy * dy) ** 0.5, 1e-9)
    return a[0] + dx / n * r, a[1] + dy / n * r


def draw_net(skill: SkillDefinition | AdaptivePetriNet, ax: Any = None, marking: Any = None) -> Any:
    """Draw the net on a matplotlib axes (a new figure if ``ax`` is None); return the figure.

    Parameters
    ----------
    skill : SkillDefinition or AdaptivePetriNet
    ax : matplotlib.axes.Axes, optional
    marking : array-like of int, shape (n_p,), optional
        Tokens to draw; default the initial marking.
    """
    from matplotlib.figure import Figure
    from matplotlib.patches import Circle, Rectangle

    net, name = _as_net(skill)
    m = net.initial_marking if marking is None else net.check_marking(marking)
    pos = positions(net)
    xs = [p[0] for p in pos.values()]
    ys = [p[1] for p in pos.values()]
    if ax is None:
        width = 2.2 + 1.3 * (max(xs) - min(xs))
        height = 2.4 + 1.1 * (max(ys) - min(ys))
        ax = Figure(figsize=(min(width, 30), min(height, 20))).subplots()
    fig = ax.figure
    for j, t in enumerate(net.transitions):
        tx, ty = pos[("transition", t)]
        for p, w in net.inputs(t).items():
            if p in net.outputs(t):
                continue  # a self-loop, drawn with the outputs
            px, py = pos[("place", p)]
            _edge(ax, _toward((px, py), (tx, ty), _R), _toward((tx, ty), (px, py), 0.06), w)
        for p, w in net.outputs(t).items():
            px, py = pos[("place", p)]
            if p in net.inputs(t):  # self-loop: an arc over the top
                top = (tx, ty + _BAR[1] / 2)
                _edge(ax, (px + 0.15, py + _R * 0.9), top, w)
                _edge(ax, top, (px - 0.15, py + _R * 0.9), w)
                continue
            _edge(ax, _toward((tx, ty), (px, py), 0.06), _toward((px, py), (tx, ty), _R), w)
        ax.add_patch(
            Rectangle((tx - _BAR[0] / 2, ty - _BAR[1] / 2), *_BAR, color="black", zorder=3)
        )
        cond = textwrap.shorten(net.condition(t).describe(), width=34, placeholder="...")
        label = f"{t}  \u03bb={net.fire_prob(j):.3g}\n{cond}"
        ax.text(tx, ty - _BAR[1] / 2 - 0.06, label, fontsize=7, ha="center", va="top", zorder=4)
    for i, p in enumerate(net.places):
        px, py = pos[("place", p)]
        role = net.place_info(p).role
        colour = _COLOURS[role]
        ax.add_patch(Circle((px, py), _R, fill=True, fc="white", ec=colour, lw=1.6, zorder=2))
        if role != "normal":
            ax.add_patch(Circle((px, py), _R * 0.82, fill=False, ec=colour, lw=1.0, zorder=2))
        k = int(m[i])
        if 0 < k <= 3:
            offs = {1: [0.0], 2: [-0.09, 0.09], 3: [-0.12, 0.0, 0.12]}[k]
            for o in offs:
                ax.add_patch(Circle((px + o, py), 0.055, color="black", zorder=3))
        elif k > 3:
            ax.text(px, py, str(k), ha="center", va="center", fontsize=9, zorder=3)
        ax.text(px, py + _R + 0.06, p, ha="center", va="bottom", fontsize=8, color=colour)
    ax.set_xlim(min(xs) - 1.0, max(xs) + 1.0)
    ax.set_ylim(min(ys) - 1.1, max(ys) + 0.9)
    ax.set_aspect("equal")
    ax.axis("off")
    ax.set_title(name, fontsize=10)
    return fig


def write_png(
    skill: SkillDefinition | AdaptivePetriNet,
    path: str | os.PathLike[str],
    *,
    dpi: int = 150,
    marking: Any = None,
) -> Path:
    """Draw the net (see `draw_net`) and save it as a PNG at ``path``, atomically."""
    fig = draw_net(skill, marking=marking)
    with atomic_path(path, suffix=".png") as tmp:
        fig.savefig(tmp, dpi=dpi, bbox_inches="tight", format="png")
    return Path(path)
