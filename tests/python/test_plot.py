"""The plot helpers draw what the C API returned. Set GCFSEG_PLOT_DIR to keep the PNGs."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

import gcfseg

from conftest import data_meshes, load_arrays

matplotlib = pytest.importorskip("matplotlib")
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


@pytest.fixture()
def out_dir(tmp_path) -> Path:
    d = os.environ.get("GCFSEG_PLOT_DIR")
    if d:
        Path(d).mkdir(parents=True, exist_ok=True)
        return Path(d)
    return tmp_path


def segmented(name="bunny.off", k=4):
    path = next(p for p in data_meshes() if p.name == name)
    mesh = gcfseg.Mesh(*load_arrays(path))
    mesh.fiedler_segment(k=k)
    return mesh


def test_plot_fiedler_profile(out_dir):
    mesh = segmented()
    profile = mesh.fiedler_profile()
    axes = gcfseg.plot.plot_fiedler_profile(profile)
    assert len(axes) == 3
    for ax, y in zip(axes, (profile.sorted, profile.second_diff, profile.filtered)):
        np.testing.assert_array_equal(ax.lines[0].get_ydata(), y)
        red = [ln for ln in ax.lines[1:] if ln.get_color() == "red"
               and ln.get_xdata()[0] == ln.get_xdata()[1]]
        assert sorted(int(ln.get_xdata()[0]) for ln in red)[:profile.n_cuts] == \
            sorted(int(c) for c in profile.cut_positions)
    png = out_dir / "fiedler_profile_bunny.png"
    axes[0].figure.savefig(png, dpi=110)
    assert png.stat().st_size > 10_000 and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    plt.close(axes[0].figure)
    # Drawing into the caller's axes.
    fig, own = plt.subplots(1, 3)
    assert list(gcfseg.plot.plot_fiedler_profile(profile, ax=own)) == list(own)
    with pytest.raises(ValueError, match="three Axes"):
        gcfseg.plot.plot_fiedler_profile(profile, ax=own[:2])
    plt.close(fig)


def test_plot_segmentation(out_dir):
    mesh = segmented()
    everything = gcfseg.plot.plot_segmentation(mesh, up="y", cull_back_faces=False)
    assert len(everything.axes) == 4
    assert len(everything.axes[0].collections[0].get_facecolor()) == mesh.n_faces
    plt.close(everything)
    fig = gcfseg.plot.plot_segmentation(mesh, up="y")
    drawn = len(fig.axes[0].collections[0].get_facecolor())
    assert 0.3 * mesh.n_faces < drawn < 0.7 * mesh.n_faces  # about the half facing the viewer
    png = out_dir / "segmentation_bunny.png"
    fig.savefig(png, dpi=100)
    assert png.stat().st_size > 10_000
    plt.close(fig)
    with pytest.raises(ValueError, match="per face"):
        gcfseg.plot.plot_segmentation(mesh, labels=mesh.labels("vertex"))
    with pytest.raises(ValueError, match="up="):
        gcfseg.plot.plot_segmentation(mesh, up="w")
