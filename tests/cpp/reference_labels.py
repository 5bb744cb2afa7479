"""The independent side of the C++ suite's OpenMesh cross-checks (run in the project's .venv).

    python reference_labels.py file MESH OUT.bin [key=value...]
        reads MESH with pymeshlab (not OpenMesh), segments it with the Python binding
        (bindings/python: the C API through ctypes) and writes OUT.bin;
    python reference_labels.py raw IN.bin OUT.bin [key=value...]
        the same on raw arrays (u64 n_vertices, u64 n_faces, f64 xyz[], u32 tri[]): for meshes
        OpenMesh holds differently from the file, the C API's labels on OpenMesh's own arrays;
    python reference_labels.py convert MESH OUT [MESH OUT...]
        rewrites each MESH in its OUT's format with pymeshlab (binary PLY, binary STL, OBJ):
        the real meshes as PLY, STL and OBJ files for OpenMesh's readers.

OUT.bin, little-endian: u64 n_vertices, u64 n_faces, f64 xyz[3 n_vertices] (what pymeshlab
read: pymeshlab 2025 stores doubles; with float=1, those rounded to float), u32 tri[3 n_faces], i32 status (0: ok), then
u64 segment count, u32 vertex labels[n_vertices], u32 face labels[n_faces]; or, on failure,
u64 length and the message. Keys: k=U weights=unit|cotangent window=F split=0|1
filter=absolute_then_average|average_then_absolute, and float=1: round the positions to float
before segmenting (what OpenMesh holds: its readers parse coordinates as floats, where
pymeshlab keeps doubles).
"""

from __future__ import annotations

import struct
import sys
from pathlib import Path

import numpy as np

import gcfseg


def parse_params(args: list[str]) -> dict:
    params: dict = {}
    for arg in args:
        key, _, value = arg.partition("=")
        if key == "float":
            params["float"] = value == "1"
        elif key == "k":
            params["k"] = int(value)
        elif key == "weights":
            params["weights"] = value
        elif key == "window":
            params["window"] = float(value)
        elif key == "split":
            params["split_connected"] = value == "1"
        elif key == "filter":
            params["filter"] = value
        else:
            raise SystemExit(f"reference_labels.py: unknown key {key!r}")
    return params


def read_with_pymeshlab(path: str) -> tuple[np.ndarray, np.ndarray]:
    import pymeshlab

    ms = pymeshlab.MeshSet()
    ms.load_new_mesh(path)
    m = ms.current_mesh()
    return m.vertex_matrix().astype("<f8"), m.face_matrix().astype("<u4")


def read_raw(path: str) -> tuple[np.ndarray, np.ndarray]:
    data = Path(path).read_bytes()
    nv, nf = struct.unpack_from("<QQ", data)
    v = np.frombuffer(data, "<f8", 3 * nv, 16).reshape(nv, 3)
    f = np.frombuffer(data, "<u4", 3 * nf, 16 + 24 * nv).reshape(nf, 3)
    return v, f


def segment_and_write(v: np.ndarray, f: np.ndarray, out: str, params: dict) -> None:
    params = dict(params)
    if params.pop("float", False):
        v = v.astype("<f4")
    v = np.ascontiguousarray(v, "<f8")
    f = np.ascontiguousarray(f, "<u4")
    parts = [struct.pack("<QQ", len(v), len(f)), v.tobytes(), f.tobytes()]
    try:
        mesh = gcfseg.Mesh(v, f)
        mesh.fiedler_segment(**params)
        vl = np.ascontiguousarray(mesh.labels(per="vertex"), "<u4")
        fl = np.ascontiguousarray(mesh.labels(per="face"), "<u4")
        parts += [struct.pack("<iQ", 0, mesh.segment_count), vl.tobytes(), fl.tobytes()]
    except gcfseg.GcfsegError as e:  # the binding's base error: status and message
        message = e.message.encode()
        parts += [struct.pack("<iQ", int(e.status), len(message)), message]
    Path(out).write_bytes(b"".join(parts))


def convert(src: str, dst: str) -> None:
    import pymeshlab

    ms = pymeshlab.MeshSet()
    ms.load_new_mesh(src)
    # Binary, positions only: what a CAD tool would hand over.
    if dst.endswith(".obj"):  # text
        ms.save_current_mesh(dst, save_vertex_color=False, save_vertex_normal=False)
    elif dst.endswith(".stl"):
        ms.save_current_mesh(dst, binary=True, save_face_color=False)
    else:
        ms.save_current_mesh(dst, binary=True, save_vertex_color=False, save_face_color=False,
                             save_vertex_normal=False)


def main(argv: list[str]) -> int:
    if len(argv) >= 3 and argv[0] == "file":
        v, f = read_with_pymeshlab(argv[1])
        segment_and_write(v, f, argv[2], parse_params(argv[3:]))
    elif len(argv) >= 3 and argv[0] == "raw":
        v, f = read_raw(argv[1])
        segment_and_write(v, f, argv[2], parse_params(argv[3:]))
    elif len(argv) >= 3 and len(argv) % 2 == 1 and argv[0] == "convert":
        for src, dst in zip(argv[1::2], argv[2::2]):
            convert(src, dst)
    else:
        print(__doc__, file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
