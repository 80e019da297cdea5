"""What a camera tracks: named segments, each two end points of a MuJoCo model.

A task declares what its camera sees as a list of :class:`Segment`: a stick is a segment whose
end points are the ends of a capsule's (or cylinder's) axis,

    p_0 = x_g + h z_g,        p_1 = x_g - h z_g,

with ``x_g`` the geom's centre (``geom_xpos``), ``z_g`` its axis (the third column of
``geom_xmat``) and ``h`` its half-length (``geom_size[1]``), so that a ``fromto`` geom's end 0
is its ``from`` point and end 1 its ``to`` point (MuJoCo points such a geom's z axis from ``to``
to ``from``); or two sites' positions (``site_xpos``). The geoms of each end point's own body
never hide it (``mj_ray``'s ``bodyexclude``); ``ignore`` names further geoms that never hide the
segment (e.g. the thin chain links attached at a stick's end).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np

__all__ = ["Segment"]

_AXIAL = frozenset({int(mujoco.mjtGeom.mjGEOM_CAPSULE), int(mujoco.mjtGeom.mjGEOM_CYLINDER)})


def _names(value: Any, field: str) -> tuple[str, ...]:
    if isinstance(value, str) or not isinstance(value, Sequence):
        raise TypeError(f"{field}: expected a sequence of names, got {value!r}")
    for v in value:
        if not isinstance(v, str) or not v:
            raise TypeError(f"{field}: expected non-empty strings, got {v!r}")
    return tuple(value)


@dataclass(frozen=True)
class Segment:
    """A tracked segment: a name and where its two end points come from.

    Give exactly one of ``geom`` and ``sites``.

    Parameters
    ----------
    name : str
        The segment's name (unique among a camera's segments).
    geom : str, optional
        A capsule or cylinder geom; the end points are its axis ends (module docstring), end 0
        at ``+z`` (a ``fromto`` geom's ``from``), end 1 at ``-z`` (its ``to``).
    sites : tuple of two str, optional
        Two sites; end ``i`` is ``sites[i]``.
    ignore : tuple of str, default ()
        Geoms that never hide this segment's end points, beside those of each point's own body.

    Raises
    ------
    TypeError, ValueError
        If a field is of the wrong type, or neither or both of ``geom`` and ``sites`` is given.
    """

    name: str
    geom: str | None = None
    sites: tuple[str, str] | None = None
    ignore: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise TypeError(f"name: expected a non-empty string, got {self.name!r}")
        where = f"segment {self.name!r}"
        if (self.geom is None) == (self.sites is None):
            raise ValueError(
                f"{where}: give exactly one of geom and sites, got geom={self.geom!r}, "
                f"sites={self.sites!r}"
            )
        if self.geom is not None and (not isinstance(self.geom, str) or not self.geom):
            raise TypeError(f"{where}.geom: expected a geom name, got {self.geom!r}")
        if self.sites is not None:
            sites = _names(self.sites, f"{where}.sites")
            if len(sites) != 2:
                raise ValueError(f"{where}.sites: expected two site names, got {len(sites)}")
            object.__setattr__(self, "sites", sites)
        object.__setattr__(self, "ignore", _names(self.ignore, f"{where}.ignore"))


_GEOM = mujoco.mjtObj.mjOBJ_GEOM


def _id(model: mujoco.MjModel, obj: mujoco.mjtObj, name: str, field: str) -> int:
    i = mujoco.mj_name2id(model, obj, name)
    if i < 0:
        kind = "geom" if obj == mujoco.mjtObj.mjOBJ_GEOM else "site"
        raise ValueError(f"{field}: no {kind} named {name!r} in the model")
    return int(i)


@dataclass(frozen=True)
class _Resolved:
    """Segments as model ids: how to compute their end points quickly."""

    geom_rows: tuple[int, ...]  # segment index of each geom segment
    geom_ids: np.ndarray  # (n_g,)
    half: tuple[float, ...]  # (n_g,) half-lengths
    site_rows: tuple[int, ...]
    site_ids: np.ndarray  # (2 n_s,): the sites of each site segment, end 0 then end 1
    body: tuple[tuple[int, int], ...]  # per segment, the body excluded for each end point
    ignore: tuple[frozenset[int], ...]  # per segment
    n: int

    def points(self, data: mujoco.MjData) -> list[tuple[float, float, float]]:
        """End points (m) from ``data``'s kinematics: segment 0 end 0, end 1, segment 1 ..."""
        out: list = [None] * (2 * self.n)
        if self.geom_rows:
            centres = data.geom_xpos[self.geom_ids].tolist()
            # geom_xmat is row-major: column 2 (the local z axis) is entries 2, 5, 8.
            axes = data.geom_xmat[self.geom_ids][:, 2::3].tolist()
            for k, (x, y, z), (a, b, c), h in zip(
                self.geom_rows, centres, axes, self.half, strict=True
            ):
                out[2 * k] = (x + h * a, y + h * b, z + h * c)
                out[2 * k + 1] = (x - h * a, y - h * b, z - h * c)
        if self.site_rows:
            sites = data.site_xpos[self.site_ids].tolist()
            for i, k in enumerate(self.site_rows):
                out[2 * k], out[2 * k + 1] = tuple(sites[2 * i]), tuple(sites[2 * i + 1])
        return out


def resolve_segments(model: mujoco.MjModel, segments: Sequence[Segment]) -> _Resolved:
    """Look the segments' geoms and sites up in ``model``; errors name the segment and the name."""
    if isinstance(segments, Segment) or not isinstance(segments, Sequence) or not segments:
        raise ValueError(f"segments: expected a non-empty sequence of Segment, got {segments!r}")
    names = []
    geom_rows, geom_ids, half, site_rows, site_ids, bodies, ignores = [], [], [], [], [], [], []
    for k, seg in enumerate(segments):
        if not isinstance(seg, Segment):
            raise TypeError(f"segments[{k}]: expected a Segment, got {seg!r}")
        if seg.name in names:
            raise ValueError(f"segments[{k}]: the name {seg.name!r} is used twice")
        names.append(seg.name)
        where = f"segments[{k}] ({seg.name!r})"
        if seg.geom is not None:
            g = _id(model, mujoco.mjtObj.mjOBJ_GEOM, seg.geom, f"{where}.geom")
            gtype = int(model.geom_type[g])
            if gtype not in _AXIAL:
                raise ValueError(
                    f"{where}.geom: expected a capsule or cylinder geom, got "
                    f"{mujoco.mjtGeom(gtype).name.removeprefix('mjGEOM_').lower()} {seg.geom!r}"
                )
            geom_rows.append(k)
            geom_ids.append(g)
            half.append(float(model.geom_size[g, 1]))
            bodies.append([int(model.geom_bodyid[g])] * 2)
        else:
            ids = [_id(model, mujoco.mjtObj.mjOBJ_SITE, s, f"{where}.sites") for s in seg.sites]
            site_rows.append(k)
            site_ids.append(ids)
            bodies.append([int(model.site_bodyid[i]) for i in ids])
        field = f"{where}.ignore"
        ignores.append(frozenset(_id(model, _GEOM, g, field) for g in seg.ignore))
    return _Resolved(
        geom_rows=tuple(geom_rows),
        geom_ids=np.array(geom_ids, dtype=int),
        half=tuple(half),
        site_rows=tuple(site_rows),
        site_ids=np.array(site_ids, dtype=int).reshape(-1),
        body=tuple((a, b) for a, b in bodies),
        ignore=tuple(ignores),
        n=len(segments),
    )
