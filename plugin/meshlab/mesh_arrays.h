// MeshLab's mesh as the flat arrays gcfseg's C API takes, and the way back.
#ifndef GCFSEG_MESHLAB_MESH_ARRAYS_H
#define GCFSEG_MESHLAB_MESH_ARRAYS_H

#include "meshlab_api.h"

#include <cstdint>
#include <vector>

// MeshLab keeps deleted vertices and faces in its vectors until the mesh is compacted, so the
// arrays hold the live elements only, densely numbered, and `vertices` / `faces` lead from a
// dense index back to MeshLab's element.
struct MeshArrays {
    std::vector<Scalarm> positions;   // x, y, z per live vertex, as MeshLab stores them
    std::vector<uint32_t> triangles;  // three dense vertex indices per live face
    std::vector<CVertexO *> vertices;
    std::vector<CFaceO *> faces;

    size_t vertexCount() const { return vertices.size(); }
    size_t faceCount() const { return faces.size(); }
};

// Copies the live vertices and faces of `mesh`.
MeshArrays meshArraysOf(CMeshO &mesh);

// True when both hold the same positions (bit for bit) and triangles: the test that a cached
// gcfseg handle still describes MeshLab's mesh.
bool sameGeometry(const MeshArrays &a, const MeshArrays &b);

#endif
