"""gcfseg.compare (the Princeton benchmark's measures) and the automatic k (k=0)."""

import math

import numpy as np
import pytest

import gcfseg
from conftest import data_meshes, load_arrays


@pytest.fixture()
def bunny():
    return load_arrays(data_meshes()[0])  # tests/data/bunny.off


def grid(n=5):
    """n x n vertices, (n-1)^2 unit squares of two faces; square (x, y) holds faces
    2 ((n-1) y + x) and the next."""
    xs, ys = np.meshgrid(np.arange(n), np.arange(n))
    v = np.c_[xs.ravel(), ys.ravel(), np.zeros(n * n)]
    f = []
    for i in range(n - 1):
        for j in range(n - 1):
            a = i * n + j
            f += [[a, a + 1, a + n + 1], [a, a + n + 1, a + n]]
    return v, np.array(f)


def column_labels(cut, n=5):
    x = (np.arange(2 * (n - 1) ** 2) // 2) % (n - 1)
    return (x >= cut).astype(np.int64)


def test_hand_computed_values():
    mesh = gcfseg.Mesh(*grid())
    a, b = column_labels(1), column_labels(2)
    same = gcfseg.compare(mesh, b, 1000 - b)  # renamed labels
    assert same.rand_index_error == same.gce == same.lce == same.cut_discrepancy == 0.0
    assert same.hamming_distance == 0.0 and same.n_segments_a == 2
    q = gcfseg.compare(mesh, a, b)
    assert q.missing_rate == pytest.approx(0.25) and q.false_alarm_rate == pytest.approx(0.25)
    assert q.gce == pytest.approx(0.25)
    assert q.cut_discrepancy * q.average_radius == pytest.approx(1.0)
    one = gcfseg.compare(mesh, b, np.zeros_like(b))
    assert one.rand_index_error == pytest.approx(256 / 496)
    assert one.missing_rate == pytest.approx(0.5) and one.false_alarm_rate == 0.0
    assert math.isinf(one.cut_discrepancy)


def test_rejected_labelings():
    mesh = gcfseg.Mesh(*grid())
    with pytest.raises(ValueError, match="labels_b has shape"):
        mesh.compare(column_labels(1), column_labels(1)[:-1])
    with pytest.raises(ValueError, match="integers"):
        mesh.compare(column_labels(1).astype(float), column_labels(1))
    with pytest.raises(ValueError, match="uint32"):
        mesh.compare(column_labels(1) - 1, column_labels(1))


def test_automatic_k_and_its_evidence(bunny):
    mesh = gcfseg.Mesh(*bunny)
    labels = mesh.fiedler_segment(k=0)
    peaks = mesh.fiedler_peaks()
    assert mesh.segment_count == peaks.automatic_k == len(np.unique(labels))
    assert peaks.floor_ratio == 1.0 and peaks.gap_ratio == 2.0 and peaks.level > 0
    assert np.all(np.diff(peaks.prominences) <= 0)
    assert peaks.peak_rule_k >= 1
    cuts = peaks.peak_rule_k - 1
    if cuts > 0:  # the peak rule's necks stand above the floor, and a gap follows the last one
        assert peaks.prominences[cuts - 1] >= peaks.floor_ratio * peaks.level
        if cuts < len(peaks.prominences):
            gap = peaks.prominences[cuts - 1] / peaks.prominences[cuts]
            assert gap >= peaks.gap_ratio
    # A given k keeps the same peaks and peak rule, and runs no automatic count.
    mesh.fiedler_segment(k=4)
    again = mesh.fiedler_peaks()
    np.testing.assert_array_equal(again.positions, peaks.positions)
    assert again.peak_rule_k == peaks.peak_rule_k and again.automatic_k == 0


def test_gcf_automatic_k_and_its_evidence(bunny):
    mesh = gcfseg.Mesh(*bunny)
    with pytest.raises(gcfseg.NotReadyError, match="gcfseg_gcf_segment"):
        mesh.gcf_spectrum()
    fast = dict(mode="landmark", landmarks=24, iterations=10)
    labels = mesh.gcf_segment(k=0, **fast)
    assert mesh.gcf_component_count == 1
    sp = mesh.gcf_spectrum()
    assert sp.max_k == 10 and sp.epsilon == 0.01 and sp.n_vertices == mesh.n_vertices
    assert len(sp.eigenvalues) == len(sp.gaps) == sp.max_k + 1
    assert np.all(np.diff(sp.eigenvalues) <= 1e-12) and abs(sp.eigenvalues[0] - 1) < 0.05
    # The documented rule, recomputed: clamped logits, 0 past the last eigenvalue, the first
    # largest gap among k = 2 .. max_k.
    logit = lambda x: np.log(np.clip(x, sp.epsilon, 1 - sp.epsilon)
                             / (1 - np.clip(x, sp.epsilon, 1 - sp.epsilon)))
    ev = np.append(sp.eigenvalues, 0.0)
    np.testing.assert_allclose(sp.gaps, logit(ev[:-1]) - logit(ev[1:]), rtol=0, atol=1e-12)
    assert sp.eigengap_k == 2 + int(np.argmax(sp.gaps[1:sp.max_k]))
    # The automatic count: the segments the merge of 15 clusters left.
    assert sp.k == 15
    assert 2 <= sp.automatic_k == mesh.segment_count == len(np.unique(labels)) <= sp.k
    # A given k keeps the spectrum (k above max_k + 1 reports k eigenvalues, the first
    # max_k + 1 the same), reports its own k and no automatic count.
    mesh.gcf_segment(k=sp.automatic_k + 1, **fast)
    again = mesh.gcf_spectrum()
    assert len(again.eigenvalues) == max(len(sp.eigenvalues), sp.automatic_k + 1)
    np.testing.assert_array_equal(again.eigenvalues[:len(sp.eigenvalues)], sp.eigenvalues)
    assert (again.automatic_k, again.k, again.eigengap_k) == (0, sp.automatic_k + 1,
                                                               sp.eigengap_k)
    with pytest.raises(gcfseg.InvalidArgumentError, match="component 1 does not exist"):
        mesh.gcf_spectrum(1)
    # A Fiedler segmentation replaces the GCF one: its evidence is gone.
    mesh.fiedler_segment(k=2)
    with pytest.raises(gcfseg.NotReadyError, match="not made by gcfseg_gcf_segment"):
        mesh.gcf_component_count
