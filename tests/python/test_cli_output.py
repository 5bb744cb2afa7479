"""The command line's PLY read back by MeshLab's own reader (pymeshlab): the segment id it
stores as vertex and face quality must equal the labels the CLI wrote to .seg and
vertex_labels.txt, and those must equal the binding's (the same core) on the same mesh."""

from __future__ import annotations

import subprocess
from pathlib import Path

import numpy as np
import pytest

import gcfseg

from conftest import DATA_DIR, REPO_ROOT


def cli_binary() -> Path:
    subprocess.run(
        ["cargo", "build", "--release", "-q", "-p", "gcfseg-cli"], cwd=REPO_ROOT, check=True
    )
    return REPO_ROOT / "target" / "release" / "gcfseg"


@pytest.mark.parametrize("k", [2, 4])
def test_cli_ply_labels_read_by_pymeshlab(tmp_path, k):
    pymeshlab = pytest.importorskip("pymeshlab")
    src = DATA_DIR / "bunny.off"
    subprocess.run(
        [str(cli_binary()), "segment", str(src), "--method", "fiedler", "-k", str(k),
         "--out", str(tmp_path), "-q"],
        check=True,
    )
    face_labels = np.loadtxt(tmp_path / "labels.seg", dtype=np.int64)
    vertex_labels = np.loadtxt(tmp_path / "vertex_labels.txt", dtype=np.int64)
    ms = pymeshlab.MeshSet()
    ms.load_new_mesh(str(tmp_path / "segmented.ply"))
    m = ms.current_mesh()
    assert m.face_number() == len(face_labels)
    assert np.array_equal(m.face_scalar_array().astype(np.int64), face_labels)
    assert np.array_equal(m.vertex_scalar_array().astype(np.int64), vertex_labels)
    assert len(np.unique(face_labels)) == k

    # The same labels from the binding, on the same arrays as the CLI read them.
    ref = pymeshlab.MeshSet()
    ref.load_new_mesh(str(src))
    rm = ref.current_mesh()
    mesh = gcfseg.Mesh(rm.vertex_matrix(), rm.face_matrix())
    mesh.fiedler_segment(k=k)
    assert np.array_equal(mesh.labels(per="face").astype(np.int64), face_labels)
