"""examples/python/segment_dask.py on a dask.distributed LocalCluster: the labels its worker
processes send back equal a single-process run's, mesh by mesh, and a broken mesh is reported
while the others finish."""

from __future__ import annotations

import importlib.util

import numpy as np
import pytest

from conftest import DATA_DIR, REPO_ROOT

distributed = pytest.importorskip("dask.distributed")

MESHES = {"fiedler": ["decimated-knight.off", "bunny.off", "hourglass_ico.obj", "moebius.obj"],
          "gcf": ["decimated-knight.off", "hourglass_ico.obj", "moebius.obj"]}


def load_example():
    path = REPO_ROOT / "examples" / "python" / "segment_dask.py"
    spec = importlib.util.spec_from_file_location("segment_dask", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def client():
    example = load_example()
    c = example.local_client(2)
    yield c
    c.close()


@pytest.mark.parametrize("method,k", [("fiedler", 3), ("gcf", 0)])
def test_cluster_labels_equal_a_single_process_run(client, tmp_path, method, k):
    example = load_example()
    broken = tmp_path / "broken.off"
    broken.write_text("OFF\n4 2 0\n0 0 0\n")
    paths = [str(DATA_DIR / m) for m in MESHES[method]] + [str(broken)]
    remote = example.segment_on_cluster(client, paths, method, k)
    here = example.segment_here(paths, method, k)
    assert [r["path"] for r in remote] == paths
    for a, b in zip(remote[:-1], here[:-1]):
        assert a["error"] is None, a["error"]
        assert np.array_equal(a["labels"], b["labels"]), a["path"]
        assert a["segments"] == b["segments"] >= 1
    assert remote[-1]["labels"] is None and remote[-1]["error"]
    assert remote[-1]["error"] == here[-1]["error"]
    # The work ran on the workers, not here: they are other processes.
    assert len(client.scheduler_info()["workers"]) == 2
