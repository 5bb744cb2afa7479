"""gcfseg.read_mesh and gcfseg.load (bindings/python/src/gcfseg/io.py): the built-in reader
gives the same arrays as trimesh on every format it knows (OFF, OBJ, PLY ASCII and binary, STL
ASCII and binary), and a bad file raises an error that names it."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import gcfseg

DATA_DIR = Path(__file__).resolve().parents[2] / "tests" / "data"
SMALL_FILES = ["decimated-knight.off", "fan3.obj", "hourglass_ico.obj", "moebius.obj",
               "stl_box_ascii.stl", "stl_box_binary.stl"]


def canonical(faces: np.ndarray) -> np.ndarray:
    """The triangles as a sorted set, each rotated to start at its smallest index (keeping
    its orientation): for comparing readers that order a polygon's triangles differently."""
    f = np.asarray(faces, dtype=np.int64)
    rolled = np.stack([np.roll(t, -int(np.argmin(t))) for t in f])
    return rolled[np.lexsort(rolled.T[::-1])]


def has_polygons(path: Path) -> bool:
    return path.suffix == ".obj" and any(
        line.startswith("f ") and len(line.split()) > 4 for line in path.read_text().splitlines())


def write_ply(path: Path, vertices: np.ndarray, faces: np.ndarray, fmt: str) -> None:
    """A PLY file with an extra vertex property and a face property around the lists, so the
    reader has to walk the records rather than guess their layout."""
    header = (f"ply\nformat {fmt} 1.0\ncomment written by test_io.py\n"
              f"element vertex {len(vertices)}\nproperty double x\nproperty double y\n"
              f"property double z\nproperty uchar red\n"
              f"element face {len(faces)}\nproperty list uchar int vertex_indices\n"
              f"property float weight\nend_header\n")
    with open(path, "wb") as fh:
        fh.write(header.encode())
        if fmt == "ascii":
            for v in vertices:
                fh.write(" ".join(repr(float(c)) for c in v).encode() + b" 7\n")
            for f in faces:
                fh.write((f"{len(f)} " + " ".join(map(str, f)) + " 0.5\n").encode())
            return
        e = "<" if fmt == "binary_little_endian" else ">"
        vrec = np.zeros(len(vertices), dtype=[("p", e + "f8", (3,)), ("red", "u1")])
        vrec["p"] = vertices
        fh.write(vrec.tobytes())
        for f in faces:
            fh.write(np.array([len(f)], "u1").tobytes() + np.asarray(f, e + "i4").tobytes()
                     + np.array([0.5], e + "f4").tobytes())


@pytest.mark.parametrize("name", SMALL_FILES)
def test_builtin_reader_gives_well_formed_arrays(name):
    vertices, faces = gcfseg.read_mesh(DATA_DIR / name, reader="builtin")
    assert vertices.dtype == np.float64 and vertices.ndim == 2 and vertices.shape[1] == 3
    assert faces.dtype == np.uint32 and faces.ndim == 2 and faces.shape[1] == 3
    assert vertices.flags.c_contiguous and faces.flags.c_contiguous
    assert len(faces) > 0 and faces.max() < len(vertices)


@pytest.mark.parametrize("name", SMALL_FILES)
def test_builtin_reader_agrees_with_trimesh(name):
    pytest.importorskip("trimesh")
    path = DATA_DIR / name
    v_builtin, f_builtin = gcfseg.read_mesh(path, reader="builtin")
    v_trimesh, f_trimesh = gcfseg.read_mesh(path, reader="trimesh")
    np.testing.assert_array_equal(v_builtin, v_trimesh)
    if has_polygons(path):  # the same triangles; trimesh orders a quad's two otherwise
        np.testing.assert_array_equal(canonical(f_builtin), canonical(f_trimesh))
    else:
        np.testing.assert_array_equal(f_builtin, f_trimesh)


def test_auto_reader_is_trimesh_when_installed():
    pytest.importorskip("trimesh")
    path = DATA_DIR / "decimated-knight.off"
    for a, b in zip(gcfseg.read_mesh(path), gcfseg.read_mesh(path, reader="trimesh")):
        np.testing.assert_array_equal(a, b)


def test_obj_with_texture_coordinates_keeps_its_vertices(tmp_path):
    """The default reader keeps an OBJ's vertices whole (trimesh would split them where the
    texture coordinates differ, and drop the unreferenced one)."""
    path = tmp_path / "uv.obj"
    path.write_text("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 5 5 5\n"
                    "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvt 0.5 0.5\n"
                    "f 1/1 2/2 3/3\nf 1/5 3/3 4/4\nf -5/1 -3/3 -2/4\n")
    vertices, faces = gcfseg.read_mesh(path)
    assert len(vertices) == 5
    np.testing.assert_array_equal(faces, [[0, 1, 2], [0, 2, 3], [0, 2, 3]])


def test_off_counts_match_the_header():
    vertices, faces = gcfseg.read_mesh(DATA_DIR / "decimated-knight.off", reader="builtin")
    assert vertices.shape == (502, 3) and faces.shape == (1000, 3)


def test_stl_corners_are_merged_and_both_encodings_agree():
    va, fa = gcfseg.read_mesh(DATA_DIR / "stl_box_ascii.stl", reader="builtin")
    vb, fb = gcfseg.read_mesh(DATA_DIR / "stl_box_binary.stl", reader="builtin")
    assert len(va) == 8 and len(fa) == 12  # a box: 8 corners, 12 triangles
    np.testing.assert_array_equal(va, vb)
    np.testing.assert_array_equal(fa, fb)
    # Merged in order of first appearance: the first triangle is 0 1 2.
    np.testing.assert_array_equal(fa[0], [0, 1, 2])


@pytest.mark.parametrize("fmt", ["ascii", "binary_little_endian", "binary_big_endian"])
def test_ply_round_trip(tmp_path, fmt):
    vertices, faces = gcfseg.read_mesh(DATA_DIR / "decimated-knight.off", reader="builtin")
    path = tmp_path / f"knight_{fmt}.ply"
    write_ply(path, vertices, faces, fmt)
    v, f = gcfseg.read_mesh(path, reader="builtin")
    np.testing.assert_array_equal(v, vertices)
    np.testing.assert_array_equal(f, faces)
    try:
        import trimesh  # noqa: F401
    except ImportError:
        return
    vt, ft = gcfseg.read_mesh(path, reader="trimesh")
    np.testing.assert_array_equal(vt, vertices)
    np.testing.assert_array_equal(ft, faces)


def test_ply_polygons_are_fanned_in_place(tmp_path):
    vertices = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [2, 0, 0]], float)
    path = tmp_path / "quad.ply"
    write_ply(path, vertices, [[0, 1, 2, 3], [1, 4, 2]], "binary_little_endian")
    _, f = gcfseg.read_mesh(path, reader="builtin")
    np.testing.assert_array_equal(f, [[0, 1, 2], [0, 2, 3], [1, 4, 2]])


@pytest.mark.parametrize("name", SMALL_FILES)
def test_meshio_reader_when_installed(name):
    pytest.importorskip("meshio")  # not installed by tests/run_python_tests.sh
    v, f = gcfseg.read_mesh(DATA_DIR / name, reader="meshio")
    vb, fb = gcfseg.read_mesh(DATA_DIR / name, reader="builtin")
    np.testing.assert_array_equal(v, vb)
    np.testing.assert_array_equal(f, fb)


def test_load_segments():
    with gcfseg.load(DATA_DIR / "decimated-knight.off") as mesh:
        assert (mesh.n_vertices, mesh.n_faces) == (502, 1000)
        labels = mesh.fiedler_segment(k=3)
        assert labels.shape == (1000,) and mesh.segment_count == 3


def test_missing_file_is_an_oserror_naming_it(tmp_path):
    path = tmp_path / "nosuch.off"
    with pytest.raises(FileNotFoundError) as info:
        gcfseg.read_mesh(path)
    assert info.value.filename == str(path)
    with pytest.raises(OSError):
        gcfseg.load(tmp_path)  # a directory


@pytest.mark.parametrize("reader", ["auto", "builtin"])
@pytest.mark.parametrize("name, content", [
    ("garbage.off", b"this is not a mesh\n"),
    ("short.off", b"OFF\n4 2 0\n0 0 0\n1 0 0\n"),
    ("out_of_range.off", b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n"),
    ("nofaces.obj", b"v 0 0 0\nv 1 0 0\n"),
    ("bad.ply", b"ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nend_header\n1\n"),
    ("bad.stl", b"not an stl"),
    ("mesh.xyz", b"0 0 0\n"),
])
def test_bad_file_is_a_value_error_naming_it(tmp_path, reader, name, content):
    path = tmp_path / name
    path.write_bytes(content)
    with pytest.raises(ValueError) as info:
        gcfseg.read_mesh(path, reader=reader)
    assert str(path) in str(info.value)


def test_unknown_reader_is_refused():
    with pytest.raises(ValueError, match="reader must be one of"):
        gcfseg.read_mesh(DATA_DIR / "decimated-knight.off", reader="vtk")
