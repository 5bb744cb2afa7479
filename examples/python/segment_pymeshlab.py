"""Segments a mesh loaded by pymeshlab and saves it with pymeshlab: the labels go to face
quality and to face colours (one colour per segment). From the repository root, with the
binding and pymeshlab installed (pip install ./bindings/python pymeshlab):

    python examples/python/segment_pymeshlab.py tests/data/decimated-knight.off knight.ply
"""
import sys

import pymeshlab

import gcfseg

path = sys.argv[1] if len(sys.argv) > 1 else "tests/data/decimated-knight.off"
out = sys.argv[2] if len(sys.argv) > 2 else "segment_pymeshlab.ply"

ms = pymeshlab.MeshSet()
ms.load_new_mesh(path)
mesh = gcfseg.from_pymeshlab(ms)  # the current mesh's vertex and face matrices
print(f"{path}: {mesh.n_vertices} vertices, {mesh.n_faces} faces")

labels = mesh.gcf_segment(k=0)  # the GCF method, automatic k; a label per face
print(f"GCF: {mesh.segment_count} segments")

# A new pymeshlab mesh with the labels in face and vertex quality and colours (and the
# custom scalar attributes "gcfseg_label"), added to the MeshSet and saved.
ms.add_mesh(gcfseg.to_pymeshlab(mesh), "segmented")
ms.save_current_mesh(out, save_face_color=True, save_face_quality=True)
print(f"wrote {out}")

# Check: pymeshlab reads the labels back from the saved face quality.
check = pymeshlab.MeshSet()
check.load_new_mesh(out)
quality = check.current_mesh().face_scalar_array()
if mesh.segment_count == 0 or not (quality.astype(int) == labels).all():
    sys.exit("the saved face quality differs from the labels")
