"""Fingertip contacts of a hand model: named sites, geoms or bodies, alone or grouped.

Each contact is one name, or a group of names acting as one *virtual finger* (the paper's
two-contact grasps with a Barrett hand: two fingers grouped as one contact, Section VII-B,
after Arbib and Iberall). A group's contact is the mean of its members' fingertip centres,

    x_c = (1/g) Σᵢ xᵢ,        J_c = (1/g) Σᵢ Jᵢ,

and the law sees one contact there. A name is looked up as a site, then a geom, then a
body; the fingertip centre is the site's or geom's centre, or the body's origin. The
radius ρ is the one given, or else the common radius of sphere sites/geoms.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np
from numpy.typing import NDArray

from ..errors import HandModelError

__all__ = ["FingertipPoint", "resolve_fingertips"]

Array = NDArray[np.float64]

_SPHERE = 2


@dataclass(frozen=True)
class FingertipPoint:
    """A real fingertip: its name, the body it rides on, its centre in that body's frame,
    the geom it is (−1 for a site or body), and its sphere radius if it has one (else None)."""

    name: str
    body: int
    local: Array
    geom: int
    radius: float | None


def _lookup(model: Any, name: str, label: str) -> FingertipPoint:
    import mujoco

    obj = mujoco.mjtObj
    site = mujoco.mj_name2id(model, obj.mjOBJ_SITE, name)
    if site >= 0:
        body = int(model.site_bodyid[site])
        radius = float(model.site_size[site, 0]) if int(model.site_type[site]) == _SPHERE else None
        return FingertipPoint(name, body, np.array(model.site_pos[site], dtype=np.float64), -1, radius)
    geom = mujoco.mj_name2id(model, obj.mjOBJ_GEOM, name)
    if geom >= 0:
        body = int(model.geom_bodyid[geom])
        radius = float(model.geom_size[geom, 0]) if int(model.geom_type[geom]) == _SPHERE else None
        return FingertipPoint(name, body, np.array(model.geom_pos[geom], dtype=np.float64), geom, radius)
    body = mujoco.mj_name2id(model, obj.mjOBJ_BODY, name)
    if body >= 0:
        return FingertipPoint(name, body, np.zeros(3), -1, None)
    sites = [mujoco.mj_id2name(model, obj.mjOBJ_SITE, i) for i in range(model.nsite)]
    bodies = [mujoco.mj_id2name(model, obj.mjOBJ_BODY, i) for i in range(1, model.nbody)]
    known = ", ".join([n for n in sites + bodies if n][:24]) or "none"
    raise HandModelError(label, f"unknown fingertip {name!r}: not a site, geom or body (sites and bodies: {known})")


def resolve_fingertips(model: Any, fingertips: Sequence[str | Sequence[str]], radius: float | None,
                       label: str) -> tuple[list[list[FingertipPoint]], float]:
    """(the contacts as groups of real fingertips, ρ).

    Raises:
        HandModelError: an unknown name, a name used twice, fewer than two contacts, or no
            radius (none given and the fingertips are not spheres of one radius).
    """
    if isinstance(fingertips, str):
        fingertips = [part for part in fingertips.split(",") if part]
    groups = [[entry] if isinstance(entry, str) else list(entry) for entry in fingertips]
    names = [name for group in groups for name in group]
    if len(groups) < 2 or any(not group for group in groups):
        raise HandModelError(label, f"needs at least two fingertip contacts, got {len(groups)} ({names})")
    if len(set(names)) != len(names):
        raise HandModelError(label, f"a fingertip is named twice in {names}")
    contacts = [[_lookup(model, name, label) for name in group] for group in groups]
    if radius is None:
        radii = {point.radius for group in contacts for point in group}
        if None in radii or len(radii) != 1:
            raise HandModelError(label, "give fingertip_radius: the fingertips are not sphere sites/geoms of one radius "
                                        f"(radii: {sorted(r for r in radii if r is not None)})")
        radius = radii.pop()
    if not (np.isfinite(radius) and radius >= 0.0):
        raise HandModelError(label, f"fingertip radius must be finite and >= 0, got {radius!r}")
    return contacts, float(radius)
