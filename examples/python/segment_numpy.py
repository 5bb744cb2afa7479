"""Segments a mesh given as numpy arrays: gcfseg.read_mesh reads a file into them (here;
any (n, 3) vertex and (m, 3) face arrays do), gcfseg.Mesh takes them, the methods give
labels. From the repository root, with the binding installed (pip install ./bindings/python):

    python examples/python/segment_numpy.py tests/data/decimated-knight.off knight.labels
"""
import sys

import numpy as np

import gcfseg

path = sys.argv[1] if len(sys.argv) > 1 else "tests/data/decimated-knight.off"
out = sys.argv[2] if len(sys.argv) > 2 else "segment_numpy.labels"

# (n, 3) float64 vertices and (m, 3) uint32 triangles; polygons are split into triangles.
vertices, faces = gcfseg.read_mesh(path)
print(f"{path}: {len(vertices)} vertices, {len(faces)} triangles")

with gcfseg.Mesh(vertices, faces) as mesh:  # the library copies the arrays
    # The Fiedler method, k = 0: the number of cuts chosen per connected component.
    labels = mesh.fiedler_segment(k=0, weights="cotangent")
    print(f"Fiedler: {mesh.segment_count} segments, sizes {np.bincount(labels).tolist()}")

    # The GCF method, automatic k; its result replaces the Fiedler one on the mesh.
    labels = mesh.gcf_segment(k=0)
    vertex_labels = mesh.labels(per="vertex")  # NO_LABEL for vertices no face uses
    count = mesh.segment_count
    print(f"GCF: {count} segments, sizes {np.bincount(labels).tolist()}")

np.savetxt(out, labels, fmt="%d")  # one label per triangle, in the file's order
print(f"wrote {out}")
if count == 0 or len(labels) != len(faces):
    sys.exit("no segmentation")
