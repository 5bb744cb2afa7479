#include "mesh_arrays.h"

#include <cstring>

namespace {

// Dense index of every live vertex; deleted ones keep UINT32_MAX (no live face uses them).
std::vector<uint32_t> denseVertexIndices(CMeshO &mesh, MeshArrays &arrays)
{
    std::vector<uint32_t> dense(mesh.vert.size(), UINT32_MAX);
    arrays.positions.reserve(3 * size_t(mesh.vn));
    arrays.vertices.reserve(size_t(mesh.vn));
    for (size_t i = 0; i < mesh.vert.size(); ++i) {
        CVertexO &v = mesh.vert[i];
        if (v.IsD())
            continue;
        dense[i] = uint32_t(arrays.vertices.size());
        arrays.vertices.push_back(&v);
        for (int axis = 0; axis < 3; ++axis)
            arrays.positions.push_back(v.P()[axis]);
    }
    return dense;
}

void copyLiveFaces(CMeshO &mesh, const std::vector<uint32_t> &dense, MeshArrays &arrays)
{
    arrays.triangles.reserve(3 * size_t(mesh.fn));
    arrays.faces.reserve(size_t(mesh.fn));
    for (CFaceO &f : mesh.face) {
        if (f.IsD())
            continue;
        arrays.faces.push_back(&f);
        // A corner on a deleted vertex, or on none of the mesh's vertices (a reader that let an
        // out-of-range index through), becomes UINT32_MAX, which gcfseg_mesh_new rejects naming
        // the face; it is never read out of `dense`.
        for (int corner = 0; corner < 3; ++corner) {
            const size_t index = size_t(vcg::tri::Index(mesh, f.V(corner)));
            arrays.triangles.push_back(index < dense.size() ? dense[index] : UINT32_MAX);
        }
    }
}

}  // namespace

MeshArrays meshArraysOf(CMeshO &mesh)
{
    MeshArrays arrays;
    std::vector<uint32_t> dense = denseVertexIndices(mesh, arrays);
    copyLiveFaces(mesh, dense, arrays);
    return arrays;
}

bool sameGeometry(const MeshArrays &a, const MeshArrays &b)
{
    // memcmp rather than ==: a NaN coordinate must compare equal to itself.
    return a.positions.size() == b.positions.size() && a.triangles == b.triangles &&
           std::memcmp(a.positions.data(), b.positions.data(), a.positions.size() * sizeof(Scalarm)) == 0;
}
