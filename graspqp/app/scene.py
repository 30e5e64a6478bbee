"""The 3-D view of grasps: the object, contacts, their paths and normals, friction cones, a hand.

Drawing helpers for :mod:`graspqp.app.plots`, on a matplotlib 3-D axes given by the caller;
matplotlib is imported when something is drawn, so importing this module costs nothing.
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np
from numpy.typing import NDArray

from ..surfaces.base import Surface

__all__ = [
    "MAX_DRAWN_FACES",
    "PATH_SAMPLES",
    "trial_colors",
    "display_mesh",
    "draw_grasps",
    "grasp_legend",
    "draw_friction_cones",
    "contact_paths",
]

#: Meshes with more triangles than this are decimated (vertex clustering) for display only.
MAX_DRAWN_FACES = 20000
#: Points per drawn contact path (trajectories are subsampled to this).
PATH_SAMPLES = 200

_OBJECT_COLOR = np.array([0.72, 0.76, 0.82])
_LIGHT = np.array([0.4, -0.5, 0.77]) / np.linalg.norm([0.4, -0.5, 0.77])


def trial_colors(count: int) -> list[Any]:
    from matplotlib import colormaps

    # tab10 without its grey (index 7): grey marks the trials that are not drawn in 3-D.
    colours = [colormaps["tab10"](index) for index in (0, 1, 2, 3, 4, 5, 6, 8, 9)]
    return [colours[index % len(colours)] for index in range(count)]


# --------------------------------------------------------------------------- the object


def display_mesh(surface: Surface, max_faces: int = MAX_DRAWN_FACES) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """(vertices, faces) of the object for drawing: its mesh, decimated if it is large.

    Analytic surfaces give their ``to_mesh()`` (the object itself, not the offset
    surface); an :class:`~graspqp.surfaces.offset.OffsetSurface` gives the mesh it offsets.
    A mesh with more than ``max_faces`` triangles is simplified by vertex clustering on a
    grid (display only: the computation always uses the full mesh).
    """
    mesh = surface.to_mesh()  # type: ignore[attr-defined]
    vertices = np.asarray(mesh.vertices, dtype=np.float64)
    faces = np.asarray(mesh.faces, dtype=np.int64)
    if faces.shape[0] <= max_faces:
        return vertices, faces
    extent = float(np.max(vertices.max(axis=0) - vertices.min(axis=0)))
    # A triangle count scales with (extent / cell)^2; start from that guess and refine.
    cell = extent * np.sqrt(2.0 * faces.shape[0] / max_faces) / np.sqrt(faces.shape[0])
    for _ in range(12):
        keys = np.floor((vertices - vertices.min(axis=0)) / cell).astype(np.int64)
        _, cluster, counts = np.unique(keys, axis=0, return_inverse=True, return_counts=True)
        cluster = cluster.reshape(-1)
        merged = np.zeros((counts.shape[0], 3))
        np.add.at(merged, cluster, vertices)
        merged /= counts[:, None]
        remapped = cluster[faces]
        keep = (remapped[:, 0] != remapped[:, 1]) & (remapped[:, 1] != remapped[:, 2]) & (remapped[:, 0] != remapped[:, 2])
        simplified = np.unique(np.sort(remapped[keep], axis=1), axis=0, return_index=True)[1]
        result = remapped[keep][np.sort(simplified)]
        if result.shape[0] <= max_faces:
            return merged, result
        cell *= 1.25
    return merged, result


def _draw_object(ax: Any, surface: Surface) -> None:
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    vertices, faces = display_mesh(surface)
    triangles = vertices[faces]
    normals = np.cross(triangles[:, 1] - triangles[:, 0], triangles[:, 2] - triangles[:, 0])
    lengths = np.linalg.norm(normals, axis=1, keepdims=True)
    normals = normals / np.where(lengths > 0, lengths, 1.0)
    # Two-sided Lambert shading with a floor, so the far side is not black.
    shade = 0.55 + 0.45 * np.abs(normals @ _LIGHT)
    colors = np.clip(shade[:, None] * _OBJECT_COLOR, 0.0, 1.0)
    collection = Poly3DCollection(triangles, facecolors=colors, edgecolors="none", alpha=0.35, zorder=0)
    ax.add_collection3d(collection)


def _set_limits(ax: Any, lower: NDArray[np.float64], upper: NDArray[np.float64]) -> None:
    centre = (lower + upper) / 2.0
    half = np.maximum((upper - lower) / 2.0, 1e-9)
    # Equal scale on every axis: a cube around the scene would waste space on long objects,
    # so keep each axis's own range and tell matplotlib the true aspect.
    ax.set_xlim(centre[0] - half[0], centre[0] + half[0])
    ax.set_ylim(centre[1] - half[1], centre[1] + half[1])
    ax.set_zlim(centre[2] - half[2], centre[2] + half[2])
    ax.set_box_aspect(tuple(half / half.max()))
    ax.set_xlabel("x (m)", labelpad=6)
    ax.set_ylabel("y (m)", labelpad=6)
    ax.set_zlabel("z (m)", labelpad=6)
    ax.tick_params(labelsize=7)
    for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
        axis.pane.set_alpha(0.15)


# --------------------------------------------------------------------------- hands


def _box_faces(corners: NDArray[np.float64]) -> list[NDArray[np.float64]]:
    # Corners come ordered by signs (x, y, z) in {-1, 1}^3, z fastest (see hands.base.Body).
    quads = [(0, 1, 3, 2), (4, 5, 7, 6), (0, 1, 5, 4), (2, 3, 7, 6), (0, 2, 6, 4), (1, 3, 7, 5)]
    return [corners[list(quad)] for quad in quads]


def _draw_hand(ax: Any, bodies: Sequence[Any], color: Any, alpha: float) -> list[NDArray[np.float64]]:
    """Draw a hand's bodies (boxes as faces, spheres as wireframes); return their points for limits."""
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    points = []
    for body in bodies:
        if body.shape == "box":
            corners = body.vertices()
            ax.add_collection3d(
                Poly3DCollection(_box_faces(corners), facecolors=color, edgecolors="0.25", linewidths=0.5, alpha=alpha)
            )
            points.append(corners)
        else:
            radius = float(body.size[0])
            u, v = np.meshgrid(np.linspace(0, 2 * np.pi, 16), np.linspace(0, np.pi, 9))
            sphere = np.stack([np.cos(u) * np.sin(v), np.sin(u) * np.sin(v), np.cos(v)], axis=-1) * radius + body.translation
            ax.plot_wireframe(sphere[..., 0], sphere[..., 1], sphere[..., 2], color=color, linewidth=0.4, alpha=min(1.0, 2 * alpha))
            points.append(body.translation + np.array([[-radius] * 3, [radius] * 3]))
    return points


# --------------------------------------------------------------------------- the 3-D view


def _subsample(path: NDArray[np.float64], samples: int) -> NDArray[np.float64]:
    if path.shape[0] <= samples:
        return path
    index = np.unique(np.linspace(0, path.shape[0] - 1, samples).round().astype(int))
    return path[index]


def draw_grasps(
    ax: Any,
    surface: Surface,
    grasps: Sequence[dict[str, Any]],
    colors: Sequence[Any],
    hand: Any = None,
) -> None:
    """Object, and per grasp: start (hollow), path, end (filled) with normals, contact polygon.

    Each grasp dict has ``final_contacts``, ``final_normals`` and optionally
    ``initial_contacts``, ``paths`` ((k, T, 3) contact paths) and ``configuration`` (the
    final hand configuration, drawn with ``hand``).
    """
    _draw_object(ax, surface)
    length = surface.characteristic_length
    arrow = 0.3 * length
    extents: list[NDArray[np.float64]] = [surface.bounds]
    for grasp, color in zip(grasps, colors):
        final = np.asarray(grasp["final_contacts"])
        normals = np.asarray(grasp["final_normals"])
        for path in grasp.get("paths", ()):
            ax.plot(path[:, 0], path[:, 1], path[:, 2], color=color, linewidth=1.4, alpha=0.9, zorder=3)
        if "initial_contacts" in grasp:
            start = np.asarray(grasp["initial_contacts"])
            ax.scatter(start[:, 0], start[:, 1], start[:, 2], s=36, facecolors="white", edgecolors=[color], linewidths=1.5, depthshade=False, zorder=4)
        polygon = np.vstack([final, final[:1]])
        ax.plot(polygon[:, 0], polygon[:, 1], polygon[:, 2], color=color, linewidth=0.8, linestyle=":", zorder=3)
        ax.scatter(final[:, 0], final[:, 1], final[:, 2], s=55, color=[color], edgecolors="black", linewidths=0.8, depthshade=False, zorder=5)
        ax.quiver(
            final[:, 0], final[:, 1], final[:, 2], normals[:, 0], normals[:, 1], normals[:, 2],
            length=arrow, color=color, linewidth=1.6, arrow_length_ratio=0.25, zorder=5,
        )
        extents.append(final + arrow * normals)
        if hand is not None and "configuration" in grasp:
            extents += _draw_hand(ax, hand.bodies(grasp["configuration"], include_fingertips=True), color, 0.18)
    stacked = np.vstack(extents)
    margin = 0.05 * length
    _set_limits(ax, stacked.min(axis=0) - margin, stacked.max(axis=0) + margin)
    ax.view_init(elev=22, azim=-58)


def grasp_legend(ax: Any, labels: Sequence[str] = ("start", "contact path", "end"), cones: bool = False) -> None:
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    start, path, end = labels
    handles = [
        Line2D([], [], marker="o", linestyle="none", markerfacecolor="white", markeredgecolor="0.2", label=start),
        Line2D([], [], color="0.2", linewidth=1.4, label=path),
        Line2D([], [], marker="o", linestyle="none", markerfacecolor="0.2", markeredgecolor="black", label=end),
        Line2D([], [], color="0.2", linewidth=1.6, marker=">", markersize=5, label="outward normal n̂"),
    ]
    if cones:
        handles.append(Patch(facecolor="0.5", alpha=0.3, label="friction cone (half-angle atan μ)"))
    ax.legend(handles=handles, loc="upper left", fontsize=8, framealpha=0.8)


def draw_friction_cones(ax: Any, contacts: NDArray[np.float64], normals: NDArray[np.float64], mu: float, height: float, color: Any) -> None:
    """Each contact's friction cone: apex at the contact, axis n̂, half-angle atan μ.

    The fingertip pushes along −n̂ with a tangential part of at most μ times the normal
    part, so the lines of action of the admissible forces fill this cone.
    """
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    from ..surfaces.base import tangent_frame

    tangent1, tangent2 = tangent_frame(normals)
    angles = np.linspace(0.0, 2.0 * np.pi, 25)
    radius = mu * height
    for point, normal, t1, t2 in zip(contacts, normals, tangent1, tangent2):
        rim = point + height * normal + radius * (np.cos(angles)[:, None] * t1 + np.sin(angles)[:, None] * t2)
        sides = [np.stack([point, rim[i], rim[i + 1]]) for i in range(len(angles) - 1)]
        ax.add_collection3d(Poly3DCollection(sides, facecolors=color, edgecolors="none", alpha=0.18))
        ax.plot(rim[:, 0], rim[:, 1], rim[:, 2], color=color, linewidth=0.6, alpha=0.6)


def contact_paths(surface: Surface, trajectory: NDArray[np.float64]) -> NDArray[np.float64]:
    """(k, T', 3) physical contact points along a (T, k, 3) fingertip-centre trajectory."""
    sampled = _subsample(trajectory, PATH_SAMPLES)
    contacts = surface.query(sampled.reshape(-1, 3)).contact.reshape(sampled.shape)
    return np.transpose(contacts, (1, 0, 2))
