"""Shared fixtures of the Python binding's tests.

Meshes: the project's tests/data, the shared collection ../shared/meshes beside the repository
(when present: CI lays it there), and pymeshlab's sample meshes (inside its wheel). All are
read with pymeshlab, so both sides of every comparison get the very same arrays.

The C reference: tests/python/c_reference.c, compiled against include/gcfseg.h and linked
with the libgcfseg.so the installed package bundles, runs the same segmentation through the C
API in another process; its results are compared bit for bit with the binding's.
"""

from __future__ import annotations

import functools
import os
import shutil
import signal
import struct
import subprocess
from pathlib import Path
from typing import Dict, List, Optional, Tuple

import numpy as np
import pytest

import gcfseg

# A shell starts background jobs (`cmd &`, nohup, some CI runners) with SIGINT ignored, and
# Python then installs no KeyboardInterrupt handler: the Ctrl-C tests would see nothing. The
# suite restores Python's default handler so they test the binding, not how it was launched.
if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)

REPO_ROOT = Path(__file__).resolve().parents[2]
DATA_DIR = REPO_ROOT / "tests" / "data"
SHARED_DIR = REPO_ROOT.parent / "shared" / "meshes"
HEADER_DIR = REPO_ROOT / "include"


def pymeshlab_samples_dir() -> Optional[Path]:
    try:
        import pymeshlab
    except ImportError:
        return None
    d = Path(pymeshlab.__file__).parent / "tests" / "sample_meshes"
    return d if d.is_dir() else None


def data_meshes() -> List[Path]:
    return sorted(p for p in DATA_DIR.iterdir() if p.suffix in (".off", ".obj", ".ply"))


def shared_meshes() -> List[Path]:
    if not SHARED_DIR.is_dir():
        return []
    out = [p for p in SHARED_DIR.iterdir() if p.suffix in (".off", ".obj", ".ply")]
    out += [p for p in (SHARED_DIR / "edge-cases").glob("*") if p.suffix in (".off", ".obj", ".ply", ".stl")]
    return sorted(out)


SAMPLE_NAMES = ["bunny.obj", "cow.obj", "bone.ply", "airplane.obj", "bunny10k_textured.obj", "cube.obj"]


def sample_meshes() -> List[Path]:
    d = pymeshlab_samples_dir()
    return [d / n for n in SAMPLE_NAMES if d is not None and (d / n).is_file()]


def mesh_id(path: Path) -> str:
    if path.parent == DATA_DIR:
        return f"data/{path.name}"
    if SHARED_DIR in path.parents:
        return f"shared/{path.relative_to(SHARED_DIR)}"
    return f"pymeshlab/{path.name}"


@functools.lru_cache(maxsize=None)
def load_arrays(path: Path) -> Tuple[np.ndarray, np.ndarray]:
    """Vertices (float64) and faces (int32) of a mesh file, as pymeshlab reads it."""
    import pymeshlab

    ms = pymeshlab.MeshSet()
    ms.load_new_mesh(str(path))
    m = ms.current_mesh()
    v, f = m.vertex_matrix(), m.face_matrix()
    v.flags.writeable = False
    f.flags.writeable = False
    return v, f


def box_mesh() -> Tuple[np.ndarray, np.ndarray]:
    """The README's closed 2 x 1 x 1 box: 12 vertices, 20 triangles."""
    pos = []
    for x in range(3):
        for j in range(4):
            pos.append((x, 1.0 if j in (1, 2) else 0.0, 1.0 if j >= 2 else 0.0))
    tris = [(0, 2, 1), (0, 3, 2), (8, 9, 10), (8, 10, 11)]
    for x in range(2):
        for j in range(4):
            a, b = 4 * x + j, 4 * x + (j + 1) % 4
            tris += [(a, b, b + 4), (a, b + 4, a + 4)]
    return np.array(pos), np.array(tris)


@functools.lru_cache(maxsize=None)
def big_mesh() -> Tuple[np.ndarray, np.ndarray]:
    """pymeshlab's 28k-vertex bunny, midpoint-subdivided once: 112k vertices (about 1.5 s to
    segment on the project's machines): long enough to interrupt or to overlap threads."""
    import pymeshlab

    d = pymeshlab_samples_dir()
    ms = pymeshlab.MeshSet()
    ms.load_new_mesh(str(d / "bunny.obj"))
    ms.meshing_surface_subdivision_midpoint(iterations=1, threshold=pymeshlab.PercentageValue(0))
    m = ms.current_mesh()
    return m.vertex_matrix(), m.face_matrix()


# -- the C reference program -------------------------------------------------------------------

@pytest.fixture(scope="session")
def c_reference(tmp_path_factory) -> Path:
    cc = os.environ.get("CC") or shutil.which("cc") or shutil.which("gcc")
    if cc is None:
        pytest.fail("no C compiler (cc) to build tests/python/c_reference.c: "
                    "tests/run_python_tests.sh installs one")
    out = tmp_path_factory.mktemp("c_reference") / "c_reference"
    libdir = Path(gcfseg.library_path).parent
    cmd = [cc, "-std=c99", "-O1", "-Wall", "-Werror", f"-I{HEADER_DIR}",
           str(Path(__file__).with_name("c_reference.c")), "-o", str(out),
           f"-L{libdir}", "-lgcfseg", f"-Wl,-rpath,{libdir}"]
    subprocess.run(cmd, check=True)
    return out


@pytest.fixture(scope="session")
def c_layout(c_reference) -> Dict[str, str]:
    text = subprocess.run([str(c_reference), "layout"], check=True, capture_output=True,
                          text=True).stdout
    return dict(line.split(" ", 1) for line in text.splitlines())


class CResult:
    """What c_reference wrote: status, message or the results."""

    def __init__(self, data: bytes):
        self._data, self._at = data, 0
        self.status = self._take("<i4", 1)[0]
        if self.status != 0:
            n = int(self._take("<u8", 1)[0])
            self.message = self._data[self._at:self._at + n].decode()
            return
        self.message = ""
        counts = self._take("<u8", 10)
        names = ["n_vertices", "n_faces", "n_edges", "n_components", "n_boundary_edges",
                 "n_nonmanifold_edges", "n_nonmanifold_vertices", "n_degenerate_faces",
                 "n_duplicate_faces", "n_unreferenced_vertices"]
        self.info = {n: int(c) for n, c in zip(names, counts)}
        self.info["surface_area"], self.info["bbox_diagonal"] = self._take("<f8", 2)
        nv, nf = self.info["n_vertices"], self.info["n_faces"]
        self.count = int(self._take("<u8", 1)[0])
        self.vertex_labels = self._take("<u4", nv)
        self.face_labels = self._take("<u4", nf)
        self.fiedler = self._take("<f8", nv)
        self.profiles = []
        for _ in range(int(self._take("<u8", 1)[0])):
            n, window, n_cuts = (int(x) for x in self._take("<u8", 3))
            lambda2, lambda3 = self._take("<f8", 2)
            multiplicity = int(self._take("<u4", 1)[0])
            self.profiles.append(dict(
                window=window, lambda2=lambda2, lambda3=lambda3, multiplicity=multiplicity,
                vertices=self._take("<u4", n), sorted=self._take("<f8", n),
                second_diff=self._take("<f8", n), filtered=self._take("<f8", n),
                cut_positions=self._take("<u4", n_cuts), thresholds=self._take("<f8", n_cuts)))
        assert self._at == len(self._data), "c_reference output not fully read"

    def _take(self, dtype: str, n: int) -> np.ndarray:
        a = np.frombuffer(self._data, dtype=dtype, count=n, offset=self._at)
        self._at += a.nbytes
        return a


class CGcfResult:
    """What ``c_reference gcf`` wrote: status and message, then labels or a distance field."""

    def __init__(self, data: bytes, n_vertices: int, n_faces: int, distance: bool):
        self.status = int(np.frombuffer(data, "<i4", 1)[0])
        at = 4
        self.message = ""
        if self.status != 0:
            n = int(np.frombuffer(data, "<u8", 1, at)[0])
            self.message = data[at + 8:at + 8 + n].decode()
            return
        if distance:
            self.field = np.frombuffer(data, "<f8", n_vertices, at)
            at += 8 * n_vertices
        else:
            self.count = int(np.frombuffer(data, "<u8", 1, at)[0])
            at += 8
            self.vertex_labels = np.frombuffer(data, "<u4", n_vertices, at)
            at += 4 * n_vertices
            self.face_labels = np.frombuffer(data, "<u4", n_faces, at)
            at += 4 * n_faces
        assert at == len(data), "c_reference gcf output not fully read"


def _c_runner(c_reference, workdir, command):
    counter = [0]

    def run(vertices: np.ndarray, faces: np.ndarray, **keys):
        counter[0] += 1
        mesh_bin = workdir / f"{command}{counter[0]}.bin"
        out_bin = workdir / f"{command}{counter[0]}.out"
        v = np.ascontiguousarray(vertices, dtype="<f8")
        f = np.ascontiguousarray(faces, dtype="<u4")
        mesh_bin.write_bytes(struct.pack("<QQ", v.shape[0], f.shape[0]) + v.tobytes() + f.tobytes())
        args = []
        for key, value in keys.items():
            if key == "thresholds":
                value = ",".join(repr(float(t)) for t in value)
            elif isinstance(value, float):
                value = repr(value)
            args.append(f"{key}={value}")
        subprocess.run([str(c_reference), command, str(mesh_bin), str(out_bin), *args],
                       check=True)
        data = out_bin.read_bytes()
        mesh_bin.unlink()
        out_bin.unlink()
        if command == "segment":
            return CResult(data)
        return CGcfResult(data, v.shape[0], f.shape[0], "distance" in keys)

    return run


@pytest.fixture(scope="session")
def run_c(c_reference, tmp_path_factory):
    """run_c(vertices, faces, **keys) -> CResult: the C API's result on the same arrays
    (``gcf.FIELD=value`` keys: compute the GCF metric first)."""
    return _c_runner(c_reference, tmp_path_factory.mktemp("c_runs"), "segment")


@pytest.fixture(scope="session")
def run_c_gcf(c_reference, tmp_path_factory):
    """run_c_gcf(vertices, faces, **gcf_fields) -> CGcfResult: gcfseg_gcf_segment (or, with
    distance=SOURCE, gcfseg_gcf_distance) through the C API on the same arrays."""
    return _c_runner(c_reference, tmp_path_factory.mktemp("c_gcf_runs"), "gcf")
