/* Reads a mesh with OpenMesh (OFF, OBJ, PLY, STL), segments it with the GCF method (k = 0:
 * the number of segments chosen automatically) through include/gcfseg_openmesh.hpp, and writes
 * it with a colour per segment. From the repository root, with g++ and libopenmesh-dev:
 *
 *   cargo build --release -p gcfseg-capi
 *   g++ -std=c++17 examples/cpp/openmesh_segment.cpp -Iinclude -Ltarget/release -lgcfseg \
 *       -lOpenMeshCore -Wl,-rpath,$PWD/target/release -o openmesh_segment
 *   ./openmesh_segment tests/data/decimated-knight.off knight_segments.ply
 *
 * With CMake: find_package(gcfseg COMPONENTS openmesh) and the target gcfseg::openmesh
 * (docs/cpp-openmesh.md). */
#include "gcfseg_openmesh.hpp"

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

#include <cstdio>

int main(int argc, char **argv) {
    const char *input = argc > 1 ? argv[1] : "tests/data/decimated-knight.off";
    const char *output = argc > 2 ? argv[2] : "openmesh_segment.ply";

    OpenMesh::TriMesh_ArrayKernelT<> mesh; // any OpenMesh TriMesh or PolyMesh works
    if (!OpenMesh::IO::read_mesh(mesh, input)) {
        std::fprintf(stderr, "cannot read %s\n", input);
        return 1;
    }
    std::printf("%s: %zu vertices, %zu faces\n", input, mesh.n_vertices(), mesh.n_faces());

    try {
        // All in one: converts the mesh, segments it, and writes the int properties "segment"
        // (per vertex and per face, -1 for none) and the vertex and face colours into it.
        gcfseg::GcfParams params; // the library's defaults
        params.k = 0;             // automatic
        std::size_t count = gcfseg::openmesh::gcf_segment(mesh, params);
        std::printf("GCF: %zu segments\n", count);

        // Step by step, to keep the gcfseg mesh (its labels, profile, warnings...): the
        // Fiedler method with cotangent weights, k = 0 (automatic).
        gcfseg::openmesh::Converted converted = gcfseg::openmesh::to_gcfseg(mesh);
        gcfseg::FiedlerParams fiedler;
        fiedler.k = 0;
        fiedler.weights = gcfseg::Weights::Cotangent;
        converted.mesh.fiedler_segment(fiedler);
        std::printf("Fiedler: %zu segments, lambda2 = %g\n", converted.mesh.segment_count(),
                    converted.mesh.fiedler_profile(0).lambda2);
        // One label per OpenMesh face (a polygon takes the label of most of its area).
        std::vector<std::uint32_t> labels = gcfseg::openmesh::face_labels(converted.mesh, converted.map);
        std::printf("face 0 is in Fiedler segment %u\n", labels.at(0));

        if (count == 0 || converted.mesh.segment_count() == 0) {
            std::fprintf(stderr, "no segment found\n");
            return 1;
        }
    } catch (const gcfseg::Error &e) { // e.status() and e.message() say what went wrong
        std::fprintf(stderr, "gcfseg: %s\n", e.what());
        return 1;
    }

    // The GCF segmentation's colours (written by gcf_segment above) go to the file.
    OpenMesh::IO::Options colours = OpenMesh::IO::Options::VertexColor;
    colours += OpenMesh::IO::Options::FaceColor;
    if (!OpenMesh::IO::write_mesh(mesh, output, colours)) {
        std::fprintf(stderr, "cannot write %s\n", output);
        return 1;
    }
    std::printf("wrote %s\n", output);
    return 0;
}
