"""Best effort: a k above what the mesh allows segments with the most it allows, succeeds, and
says so with a GcfsegWarning (also in Mesh.warnings, read through gcfseg_warning_count and
gcfseg_get_warning)."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import gcfseg

from conftest import DATA_DIR, box_mesh, load_arrays

KNIGHT = DATA_DIR / "decimated-knight.off"  # 502 vertices, 1000 faces, closed
FAST = dict(mode="landmark", landmarks=24, iterations=2)


def test_gcfseg_warning_is_a_user_warning_exported_from_the_package():
    assert issubclass(gcfseg.GcfsegWarning, UserWarning)
    assert "GcfsegWarning" in gcfseg.__all__
    assert gcfseg.errors.GcfsegWarning is gcfseg.GcfsegWarning


def test_a_normal_segmentation_has_no_warning():
    m = gcfseg.Mesh(*box_mesh())
    assert m.warnings == []  # before any segmentation
    with warnings.catch_warnings():
        warnings.simplefilter("error", gcfseg.GcfsegWarning)
        m.fiedler_segment(k=2)
    assert m.warnings == []


def test_fiedler_k_too_large_is_clamped_with_a_warning():
    v, f = load_arrays(KNIGHT)
    m = gcfseg.Mesh(v, f)
    with pytest.warns(gcfseg.GcfsegWarning, match="k = 400 is more than the mesh allows") as rec:
        labels = m.fiedler_segment(k=400)
    texts = [str(w.message) for w in rec if issubclass(w.category, gcfseg.GcfsegWarning)]
    assert len(texts) == 1
    count = m.segment_count
    assert 2 <= count < 400
    assert texts[0].endswith(f"segmented with k = {count}")
    assert labels.shape == (f.shape[0],) and int(labels.max()) == count - 1
    # The property holds the same text; the warning points at this file, not the binding.
    assert m.warnings == texts
    assert rec[0].filename == __file__
    # A later call that does as asked clears them.
    with warnings.catch_warnings():
        warnings.simplefilter("error", gcfseg.GcfsegWarning)
        m.fiedler_segment(k=2)
    assert m.warnings == []


def test_refine_k_too_large_is_clamped_with_a_warning():
    m = gcfseg.Mesh(*load_arrays(KNIGHT))
    m.fiedler_segment(k=2)
    with pytest.warns(gcfseg.GcfsegWarning, match="^refining segment 0: k = 900 is more"):
        m.refine(0, k=900)
    assert len(m.warnings) == 1 and m.warnings[0].startswith("refining segment 0: ")


def test_vertex_count_and_gcf_k_too_large_are_clamped_with_a_warning():
    m = gcfseg.Mesh(*box_mesh())  # 12 vertices
    with pytest.warns(gcfseg.GcfsegWarning, match="k = 50 is more than the mesh allows"):
        m.fiedler_segment(k=50)
    assert m.segment_count < 50
    with pytest.warns(gcfseg.GcfsegWarning, match="k = 50 is more than the mesh allows"):
        m.gcf_segment(k=50, **FAST)
    assert m.segment_count <= 12
    assert m.warnings and all("k = 50" in w for w in m.warnings)


def test_homogenised_k_too_large_is_clamped_with_a_warning():
    m = gcfseg.Mesh(*box_mesh())
    with pytest.warns(gcfseg.GcfsegWarning, match="more than the mesh allows"):
        m.fiedler_segment_homogenised(k=100000)
    assert m.warnings
    assert np.all(m.labels() < m.segment_count)


def test_warnings_as_errors_still_leave_the_segmentation():
    m = gcfseg.Mesh(*box_mesh())
    with warnings.catch_warnings():
        warnings.simplefilter("error", gcfseg.GcfsegWarning)
        with pytest.raises(gcfseg.GcfsegWarning, match="more than the mesh allows"):
            m.fiedler_segment(k=50)
    # The call itself succeeded: its result and its warning are on the mesh.
    assert m.segment_count >= 1 and m.warnings
