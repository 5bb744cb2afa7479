"""Plots (needs matplotlib: ``pip install matplotlib``).

* :func:`plot_fiedler_profile`: the paper's Fig. 8 from a :class:`FiedlerProfile`: (a) the
  sorted Fiedler vector, (b) its second differences, (c) the filtered second differences, with
  red lines at the cuts;
* :func:`plot_segmentation`: a few views of a mesh with one colour per segment
  (``mpl_toolkits.mplot3d``, flat shaded).

Both draw only what the C API returned.
"""

from __future__ import annotations

from typing import Any, Optional, Sequence, Tuple

import numpy as np

from .colors import label_colors
from .mesh import FiedlerProfile, Mesh

__all__ = ["plot_fiedler_profile", "plot_segmentation"]


def _pyplot():
    try:
        import matplotlib.pyplot as plt
    except ImportError as e:
        raise ImportError("gcfseg.plot needs matplotlib: pip install matplotlib") from e
    return plt


def plot_fiedler_profile(profile: FiedlerProfile, ax: Optional[Sequence[Any]] = None,
                         title: Optional[str] = None) -> Sequence[Any]:
    """Draws a Fiedler profile as the paper's Fig. 8, in three panels over the re-labelled
    vertices (x axis): (a) sorted Fiedler vector, (b) second differences, (c) filtered second
    differences; red vertical lines at ``profile.cut_positions`` (and, in (a), dotted
    horizontal lines at the thresholds).

    Args:
        profile: from :meth:`Mesh.fiedler_profile`.
        ax: three matplotlib Axes to draw into; None makes a new figure.
        title: figure title (default: λ2, window and cut count).

    Returns:
        The three Axes (``ax[0].figure`` is the figure).
    """
    plt = _pyplot()
    if ax is None:
        fig, ax = plt.subplots(3, 1, figsize=(7.5, 7.5), sharex=True)
    else:
        ax = list(ax)
        if len(ax) != 3:
            raise ValueError(f"ax must hold three Axes (one per panel), got {len(ax)}")
        fig = ax[0].figure
    x = np.arange(profile.n_vertices)
    panels = (
        (profile.sorted, "(a) Fiedler vector, sorted", "u'_2"),
        (profile.second_diff, "(b) second differences", "|d|"),
        (profile.filtered, f"(c) filtered differences (window {profile.window} vertices)", "d'"),
    )
    for a, (y, name, ylabel) in zip(ax, panels):
        a.plot(x, y, color="#1f4e9c", linewidth=0.9)
        for c in profile.cut_positions:
            a.axvline(int(c), color="red", linewidth=1.2)
        a.set_title(name, fontsize=10, loc="left")
        a.set_ylabel(ylabel)
        a.grid(True, alpha=0.3)
        a.set_xlim(0, max(profile.n_vertices - 1, 1))
    for t in profile.thresholds:
        ax[0].axhline(float(t), color="red", linewidth=0.8, linestyle=":")
    ax[2].set_xlabel("re-labelled vertices (increasing Fiedler value)")
    if title is None:
        title = (f"Fiedler profile of component {profile.component}: λ2 = {profile.lambda2:.4g}, "
                 f"{profile.n_cuts} cut(s)"
                 + (f", λ2 multiplicity {profile.multiplicity}" if profile.multiplicity > 1
                    else ""))
    fig.suptitle(title, fontsize=11)
    fig.tight_layout()
    return ax


def _view_dir(elev: float, azim: float) -> np.ndarray:
    e, a = np.radians(elev), np.radians(azim)
    return np.array([np.cos(e) * np.cos(a), np.cos(e) * np.sin(a), np.sin(e)])


def plot_segmentation(mesh: Mesh, labels: Optional[Any] = None,
                      views: Sequence[Tuple[float, float]] = ((20, -60), (20, 30), (20, 120),
                                                              (80, -90)),
                      up: str = "z",
                      cull_back_faces: bool = True,
                      figsize: Optional[Tuple[float, float]] = None,
                      title: Optional[str] = None) -> Any:
    """Renders a segmented mesh from a few viewpoints, one colour per segment, flat shaded.

    Args:
        mesh: the mesh.
        labels: per-face labels (default: the mesh's current ones, ``mesh.labels("face")``).
        views: ``(elevation, azimuth)`` pairs in degrees, one panel each.
        up: the mesh's vertical axis, ``"x"``, ``"y"`` (most scanned meshes) or ``"z"``.
        cull_back_faces: leave out faces whose normal points away from the viewer (cleaner
            and faster on closed, consistently oriented meshes; set False for open or
            unoriented ones).
        figsize: figure size in inches (default: 4 per view, by 4.4).
        title: figure title (default: the segment count).

    Returns:
        The matplotlib Figure.
    """
    plt = _pyplot()
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    labels = mesh.labels("face") if labels is None else np.asarray(labels)
    if labels.shape != (mesh.n_faces,):
        raise ValueError(f"labels must be per face, shape ({mesh.n_faces},), got {labels.shape}")
    axes_order = {"z": [0, 1, 2], "y": [2, 0, 1], "x": [1, 2, 0]}  # cyclic: keeps handedness
    if up not in axes_order:
        raise ValueError(f"up={up!r}: use 'x', 'y' or 'z'")
    v, f = mesh.vertices[:, axes_order[up]], mesh.faces.astype(np.int64)
    tris = v[f]
    normals = np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0])
    norm = np.linalg.norm(normals, axis=1, keepdims=True)
    normals = np.divide(normals, norm, out=np.zeros_like(normals), where=norm > 0)
    base = label_colors(labels)
    used = v[np.unique(f)] if f.size else v
    lo, hi = used.min(axis=0), used.max(axis=0)
    centre, radius = (lo + hi) / 2, max(float((hi - lo).max()) / 2, 1e-12)

    n = len(views)
    fig = plt.figure(figsize=figsize or (4.0 * n, 4.4))
    for i, (elev, azim) in enumerate(views):
        ax = fig.add_subplot(1, n, i + 1, projection="3d")
        facing = normals @ _view_dir(elev, azim)
        keep = facing >= 0 if cull_back_faces else np.ones(len(tris), dtype=bool)
        colors = base[keep].copy()
        colors[:, :3] *= (0.35 + 0.65 * np.abs(facing[keep]))[:, None]
        # Edges in the face colour close the anti-aliasing seams between triangles.
        ax.add_collection3d(Poly3DCollection(tris[keep], facecolors=colors, edgecolors=colors,
                                             linewidths=0.3))
        for setter, c in zip((ax.set_xlim, ax.set_ylim, ax.set_zlim), centre):
            setter(c - radius, c + radius)
        ax.set_box_aspect((1, 1, 1))
        ax.view_init(elev=elev, azim=azim)
        ax.set_axis_off()
        ax.set_title(f"elev {elev:g}°, azim {azim:g}°", fontsize=9)
    count = int(len(np.unique(labels[labels != 0xFFFFFFFF])))
    fig.suptitle(title or f"{count} segments, {mesh.n_faces} faces", fontsize=11)
    fig.tight_layout()
    return fig
