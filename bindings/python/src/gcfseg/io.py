"""Mesh files to arrays: :func:`read_mesh` and :func:`load`. ::

    import gcfseg
    mesh = gcfseg.load("tests/data/decimated-knight.off")
    print(mesh.fiedler_segment(k=0), mesh.segment_count)

Files are read by trimesh (``process=False``: the file's vertex and face order is kept) or, when
trimesh is missing, by meshio; without either, or when they fail, by a small reader built in
here for OFF, OBJ, PLY (ASCII, binary little- and big-endian) and STL (ASCII and binary). OBJ
files go to the built-in reader first: trimesh splits an OBJ's vertices where texture
coordinates or normals differ, which would cut the surface along its seams.

The arrays follow the command line's rules (``cli/src/io.rs``): vertices in file order,
unreferenced ones kept; polygons split into triangles (fans); STL corners, which the format
stores per triangle, merged by value (-0 equals +0) and numbered in order of first appearance,
so that the mesh is connected. The built-in reader puts a polygon's triangles in the polygon's
place; external readers may order them otherwise (trimesh puts the second triangles of all
quads after the first ones), so for files with polygons the face order depends on the reader.
"""

from __future__ import annotations

import os
import re
import struct
import warnings
from typing import Any, List, Tuple

import numpy as np

from .mesh import Mesh

__all__ = ["read_mesh", "load", "BUILTIN_FORMATS", "READERS"]

#: The extensions the built-in reader knows.
BUILTIN_FORMATS = (".off", ".obj", ".ply", ".stl")
#: The values of ``read_mesh``'s ``reader`` argument.
READERS = ("auto", "trimesh", "meshio", "builtin")

PathLike = Any  # str or os.PathLike


def read_mesh(path: PathLike, *, reader: str = "auto") -> Tuple[np.ndarray, np.ndarray]:
    """Reads a triangle mesh file: ``(vertices, faces)``, an ``(n, 3)`` float64 and an
    ``(m, 3)`` uint32 array, ready for :class:`gcfseg.Mesh`.

    Args:
        path: the file; its extension names the format.
        reader: ``"auto"`` (trimesh, else meshio, else the built-in reader; the built-in
            reader also when the external one fails on a format it knows, and first for OBJ,
            whose vertices trimesh splits along texture and normal seams), or one of
            ``"trimesh"``, ``"meshio"``, ``"builtin"`` to use only that one.

    Raises:
        OSError: the file cannot be opened (``FileNotFoundError`` and so on, with the path).
        ValueError: the file is not a mesh the reader understands, has no triangle, or a face
            refers to a vertex that does not exist; the message names the path.
        ImportError: ``reader`` names a package that is not installed.
    """
    if reader not in READERS:
        raise ValueError(f"reader must be one of {READERS}, got {reader!r}")
    path = os.fspath(path)
    with open(path, "rb"):  # the OSError (missing, a directory, no permission) names the path
        pass
    ext = os.path.splitext(path)[1].lower()
    errors: List[str] = []
    tried = []
    if reader in ("auto", "trimesh"):
        tried.append(("trimesh", _read_trimesh))
    if reader in ("auto", "meshio"):
        tried.append(("meshio", _read_meshio))
    if reader in ("auto", "builtin"):
        # OBJ: the built-in reader first. trimesh splits an OBJ's vertices along its texture
        # and normal seams (and drops unreferenced ones), which cuts the surface apart.
        tried.insert(0 if ext == ".obj" else len(tried), ("builtin", _read_builtin))
    for name, read in tried:
        try:
            vertices, faces = read(path, ext)
        except ImportError:
            if reader == name:
                raise
            continue  # not installed: the next reader
        except (ValueError, OSError, KeyError, IndexError, struct.error) as e:
            errors.append(f"{name}: {e}")
            continue
        except Exception as e:  # external readers raise what they like
            if name == "builtin":
                raise
            errors.append(f"{name}: {type(e).__name__}: {e}")
            continue
        if reader == "auto" and name == "trimesh" and len(faces) == 0:
            errors.append("trimesh: no triangle")
            continue
        try:
            return _checked(vertices, faces, weld=(ext == ".stl"))
        except ValueError as e:
            errors.append(f"{name}: {e}")
            continue
    if not errors:
        raise ValueError(f"{path}: no reader for {ext or 'a file without extension'!r}")
    raise ValueError(f"{path}: cannot read it as a mesh ({'; '.join(errors)})")


def load(path: PathLike, *, reader: str = "auto") -> Mesh:
    """A :class:`gcfseg.Mesh` of the mesh file at ``path`` (:func:`read_mesh`'s arrays)."""
    vertices, faces = read_mesh(path, reader=reader)
    return Mesh(vertices, faces)


# -- shared checks -------------------------------------------------------------------------------
def _checked(vertices: Any, faces: Any, weld: bool) -> Tuple[np.ndarray, np.ndarray]:
    v = np.asarray(vertices, dtype=np.float64)
    if v.ndim != 2 or v.shape[1] < 3:
        raise ValueError(f"vertices of shape {v.shape}, not (n, 3)")
    v = np.ascontiguousarray(v[:, :3])
    f = np.asarray(faces)
    if f.size == 0:
        raise ValueError("no triangle in the file")
    f = f.reshape(-1, 3).astype(np.int64)
    if f.min() < 0 or f.max() >= len(v):
        bad = int(f[(f < 0) | (f >= len(v))][0])
        raise ValueError(f"a face refers to vertex {bad}; the file has {len(v)} vertices")
    if weld:
        v, f = _weld(v, f)
    return v, np.ascontiguousarray(f, dtype=np.uint32)


def _weld(v: np.ndarray, f: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
    """Merges equal positions (-0 equals +0), numbered in order of first appearance among the
    corners of ``f``; vertices no face refers to are dropped (STL has none)."""
    corners = v[f.reshape(-1)] + 0.0  # + 0.0 turns -0.0 into +0.0
    _, first, inverse = np.unique(corners, axis=0, return_index=True, return_inverse=True)
    order = np.argsort(first)  # unique positions by first appearance
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    return corners[first[order]], rank[inverse.reshape(-1)].reshape(-1, 3)


def _fan(polygons: List[List[int]]) -> np.ndarray:
    """Triangles of polygons, each polygon's in its place: (a, b, c), (a, c, d), ..."""
    out = [(p[0], p[i], p[i + 1]) for p in polygons for i in range(1, len(p) - 1)]
    return np.array(out, dtype=np.int64).reshape(-1, 3)


# -- external readers ----------------------------------------------------------------------------
def _read_trimesh(path: str, ext: str):
    import trimesh  # ImportError: not installed

    loaded = trimesh.load(path, process=False, force="mesh")
    return np.asarray(loaded.vertices), np.asarray(loaded.faces)


def _read_meshio(path: str, ext: str):
    import meshio  # ImportError: not installed

    try:
        with warnings.catch_warnings():  # meshio's STL size check overflows on text files
            warnings.simplefilter("ignore", RuntimeWarning)
            m = meshio.read(path)
    except SystemExit as e:  # meshio 5 exits on some files it cannot read
        raise ValueError(f"meshio gave up (exit {e.code})") from None
    polygons: List[np.ndarray] = []
    for block in m.cells:
        data = np.asarray(block.data)
        if block.type == "triangle":
            polygons.append(data)
        elif block.type == "quad" or block.type.startswith("polygon"):
            n = data.shape[1]
            polygons.append(np.stack([data[:, [0, i, i + 1]] for i in range(1, n - 1)],
                                     axis=1).reshape(-1, 3))
    faces = np.concatenate(polygons) if polygons else np.zeros((0, 3), np.int64)
    return np.asarray(m.points), faces


# -- the built-in reader -------------------------------------------------------------------------
def _read_builtin(path: str, ext: str):
    readers = {".off": _read_off, ".obj": _read_obj, ".ply": _read_ply, ".stl": _read_stl}
    if ext not in readers:
        raise ValueError(f"the built-in reader knows {', '.join(BUILTIN_FORMATS)}, not {ext!r}")
    with open(path, "rb") as fh:
        data = fh.read()
    return readers[ext](data)


def _text_lines(data: bytes) -> List[List[str]]:
    """The file's lines as tokens, without comments (#) and empty lines."""
    out = []
    for line in data.decode("utf-8", errors="replace").splitlines():
        tokens = line.split("#", 1)[0].split()
        if tokens:
            out.append(tokens)
    return out


def _read_off(data: bytes):
    lines = _text_lines(data)
    if not lines or not lines[0][0].endswith("OFF"):
        raise ValueError("no OFF header")
    header = lines[0][0]  # OFF, COFF, NOFF, STOFF...: extra values after x y z are skipped
    if len(lines[0]) > 1 and lines[0][1] == "BINARY":
        raise ValueError("binary OFF is not supported by the built-in reader")
    counts = lines[0][1:] if len(lines[0]) > 1 else lines[1]
    start = 1 if len(lines[0]) > 1 else 2
    if header.startswith("4") or header.startswith("n"):
        raise ValueError(f"{header} (not 3-dimensional) is not supported")
    nv, nf = int(counts[0]), int(counts[1])
    vlines = lines[start:start + nv]
    flines = lines[start + nv:start + nv + nf]
    if len(vlines) < nv or len(flines) < nf:
        raise ValueError(f"the header says {nv} vertices and {nf} faces; the file ends early")
    vertices = np.array([[float(t) for t in line[:3]] for line in vlines], dtype=np.float64)
    polygons = []
    for line in flines:
        n = int(line[0])
        if n < 3 or len(line) < n + 1:
            raise ValueError(f"bad face line: {' '.join(line)}")
        polygons.append([int(t) for t in line[1:n + 1]])
    return vertices.reshape(-1, 3), _fan(polygons)


def _read_obj(data: bytes):
    vertices: List[List[float]] = []
    polygons: List[List[int]] = []
    for tokens in _text_lines(data):
        if tokens[0] == "v":
            vertices.append([float(t) for t in tokens[1:4]])
        elif tokens[0] == "f":
            face = []
            for t in tokens[1:]:
                i = int(t.split("/", 1)[0])
                face.append(i - 1 if i > 0 else len(vertices) + i)  # negative: relative
            if len(face) < 3:
                raise ValueError(f"a face with {len(face)} corners")
            polygons.append(face)
    if not vertices:
        raise ValueError("no 'v' line")
    return np.array(vertices, dtype=np.float64).reshape(-1, 3), _fan(polygons)


_PLY_TYPES = {
    "char": "i1", "int8": "i1", "uchar": "u1", "uint8": "u1",
    "short": "i2", "int16": "i2", "ushort": "u2", "uint16": "u2",
    "int": "i4", "int32": "i4", "uint": "u4", "uint32": "u4",
    "float": "f4", "float32": "f4", "double": "f8", "float64": "f8",
}


def _read_ply(data: bytes):
    end = data.find(b"end_header")
    if not data.startswith(b"ply") or end < 0:
        raise ValueError("no PLY header (ply ... end_header)")
    body_start = data.index(b"\n", end) + 1
    fmt = None
    elements: List[Tuple[str, int, List[Tuple]]] = []  # name, count, properties
    for line in data[:end].decode("ascii", errors="replace").splitlines()[1:]:
        t = line.split()
        if not t or t[0] in ("comment", "obj_info"):
            continue
        if t[0] == "format":
            fmt = t[1]
        elif t[0] == "element":
            elements.append((t[1], int(t[2]), []))
        elif t[0] == "property" and elements:
            if t[1] == "list":  # ("list", name, count type, item type)
                elements[-1][2].append(("list", t[4], _PLY_TYPES[t[2]], _PLY_TYPES[t[3]]))
            else:
                elements[-1][2].append(("scalar", t[2], _PLY_TYPES[t[1]]))
    if fmt not in ("ascii", "binary_little_endian", "binary_big_endian"):
        raise ValueError(f"PLY format {fmt!r}")
    read = _ply_ascii if fmt == "ascii" else _ply_binary
    values = read(data[body_start:], elements, "<" if fmt == "binary_little_endian" else ">")
    if "vertex" not in values:
        raise ValueError("no vertex element")
    vert = values["vertex"]
    vertices = np.stack([np.asarray(vert[c], dtype=np.float64) for c in "xyz"], axis=1)
    faces = values.get("face", {})
    lists = faces.get("vertex_indices", faces.get("vertex_index"))
    if lists is None:
        return vertices, np.zeros((0, 3), np.int64)
    if isinstance(lists, np.ndarray):  # all triangles (the fast path)
        return vertices, lists.astype(np.int64)
    return vertices, _fan([list(map(int, p)) for p in lists])


def _ply_ascii(body: bytes, elements, _endian):
    tokens = body.decode("ascii", errors="replace").split()
    pos = 0
    values = {}
    for name, count, props in elements:
        columns = {p[1]: [] for p in props}
        for _ in range(count):
            for p in props:
                if p[0] == "scalar":
                    columns[p[1]].append(float(tokens[pos]))
                    pos += 1
                else:
                    n = int(tokens[pos])
                    columns[p[1]].append([int(float(x)) for x in tokens[pos + 1:pos + 1 + n]])
                    pos += 1 + n
        if pos > len(tokens):
            raise ValueError(f"the file ends inside element {name!r}")
        values[name] = columns
    return values


def _ply_binary(body: bytes, elements, endian: str):
    pos = 0
    values = {}
    for name, count, props in elements:
        if all(p[0] == "scalar" for p in props):  # fixed-size records: one numpy read
            dtype = np.dtype([(p[1], endian + p[2]) for p in props])
            if pos + count * dtype.itemsize > len(body):
                raise ValueError(f"the file ends inside element {name!r}")
            rec = np.frombuffer(body, dtype=dtype, count=count, offset=pos)
            pos += count * dtype.itemsize
            values[name] = {p[1]: rec[p[1]] for p in props}
            continue
        # Records with lists: try "every list has 3 items" in one read, else record by record.
        dtype = np.dtype([(p[1], endian + p[2]) if p[0] == "scalar"
                          else (p[1], [("n", endian + p[2]), ("items", endian + p[3], (3,))])
                          for p in props])
        if pos + count * dtype.itemsize <= len(body):
            rec = np.frombuffer(body, dtype=dtype, count=count, offset=pos)
            if all((rec[p[1]]["n"] == 3).all() for p in props if p[0] == "list"):
                pos += count * dtype.itemsize
                values[name] = {p[1]: (rec[p[1]]["items"] if p[0] == "list" else rec[p[1]])
                                for p in props}
                continue
        columns = {p[1]: [] for p in props}
        for _ in range(count):
            for p in props:
                if p[0] == "scalar":
                    size = np.dtype(p[2]).itemsize
                    columns[p[1]].append(np.frombuffer(body, endian + p[2], 1, pos)[0])
                    pos += size
                else:
                    n = int(np.frombuffer(body, endian + p[2], 1, pos)[0])
                    pos += np.dtype(p[2]).itemsize
                    columns[p[1]].append(np.frombuffer(body, endian + p[3], n, pos))
                    pos += n * np.dtype(p[3]).itemsize
        values[name] = columns
    return values


def _read_stl(data: bytes):
    if len(data) >= 84:
        (n,) = struct.unpack_from("<I", data, 80)
        if len(data) == 84 + 50 * n:  # binary: the size matches the triangle count
            rec = np.frombuffer(data, dtype=np.dtype([("normal", "<f4", (3,)),
                                                      ("corners", "<f4", (3, 3)),
                                                      ("attr", "<u2")]), count=n, offset=84)
            corners = rec["corners"].reshape(-1, 3).astype(np.float64)
            return corners, np.arange(3 * n).reshape(-1, 3)
    text = data.decode("ascii", errors="replace")
    if not text.lstrip().lower().startswith("solid"):
        raise ValueError("neither ASCII STL (solid ...) nor binary STL (84 + 50 n bytes)")
    number = r"([-+0-9.eEinfINFaA]+)"
    found = re.findall(r"vertex\s+" + r"\s+".join([number] * 3), text)
    if not found or len(found) % 3:
        raise ValueError(f"{len(found)} 'vertex' lines, not a positive multiple of 3")
    corners = np.array(found, dtype=np.float64)
    return corners, np.arange(len(corners)).reshape(-1, 3)
