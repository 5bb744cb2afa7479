// Cross-check of the OpenMesh adapter on a real mesh file: OpenMesh reads it, the adapter
// hands it to gcfseg and writes the labels back as OpenMesh properties; the reference is
// pymeshlab reading the same file and the Python binding (the C API through ctypes)
// segmenting it, in another process (tests/cpp/reference_labels.py). No label is stored.
//
//   openmesh_crosscheck PYTHON REFERENCE_PY MESH WORKDIR [--kernel=tri|poly]
//                       [--point=float|double] [--expect=same|split] [key=value...]
//
// What the two loaders hold differs in known ways; the test finds out which, says so, and
// fails unless it is the one --expect names:
// - positions: OpenMesh's readers parse coordinates as floats (even into a double mesh),
//   pymeshlab (2025) keeps doubles. When OpenMesh's values are pymeshlab's rounded to float,
//   the reference is pymeshlab's arrays rounded to float (key float=1): the very arrays the
//   adapter built, so the labels must be identical; with unit weights (topology only) they
//   must also equal those of pymeshlab's unrounded arrays.
// --expect=same: the same vertices in the same order and the same triangles (OFF, PLY, OBJ,
//   STL on manifold meshes): labels equal vertex for vertex and face for face.
//   STL stores corners per triangle: both loaders merge them, in the same first-seen order.
// --expect=split: OpenMesh cannot hold a non-manifold edge or vertex (or a non-orientable
//   strip), so its reader re-adds such faces on fresh copies of their corners, appended after
//   the file's vertices. Such a mesh is another mesh (the detached faces are components of
//   their own) and its labels cannot equal those of the file's mesh. The test checks that
//   the copies are the only difference (each extra vertex has the coordinates of a file
//   vertex and, mapped back to it, the triangles are the file's), then compares the labels
//   with the C API's on OpenMesh's own arrays (reference_labels.py raw).
// Keys (both sides): k=U weights=unit|cotangent window=F split=0|1 filter=NAME.
#include "gcfseg_openmesh.hpp"

#include "check.hpp"

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <iterator>
#include <map>
#include <string>
#include <vector>

namespace {

struct DoubleTraits : OpenMesh::DefaultTraits {
    typedef OpenMesh::Vec3d Point;
};

struct Options {
    std::string python, script, mesh, workdir;
    std::string kernel = "tri", point = "float", expect = "same";
    std::vector<std::string> keys;
    gcfseg::FiedlerParams params;
};

/// What reference_labels.py wrote (see its docstring).
struct Reference {
    std::vector<double> positions;
    std::vector<std::uint32_t> triangles;
    int status = -1;
    std::string message;
    std::size_t count = 0;
    std::vector<std::uint32_t> vertex_labels, face_labels;
};

template <class T>
void take(const std::string &data, std::size_t &at, T *out, std::size_t n) {
    if (at + n * sizeof(T) > data.size()) {
        std::cerr << "reference file too short\n";
        std::exit(2);
    }
    std::memcpy(out, data.data() + at, n * sizeof(T));
    at += n * sizeof(T);
}

Reference read_reference(const std::string &path) {
    std::ifstream in(path, std::ios::binary);
    std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    Reference r;
    std::size_t at = 0;
    std::uint64_t nv = 0, nf = 0;
    take(data, at, &nv, 1);
    take(data, at, &nf, 1);
    r.positions.resize(3 * nv);
    r.triangles.resize(3 * nf);
    take(data, at, r.positions.data(), r.positions.size());
    take(data, at, r.triangles.data(), r.triangles.size());
    std::int32_t status = 0;
    take(data, at, &status, 1);
    r.status = status;
    std::uint64_t n = 0;
    take(data, at, &n, 1);
    if (status != 0) {
        r.message = data.substr(at, n);
        return r;
    }
    r.count = n;
    r.vertex_labels.resize(nv);
    r.face_labels.resize(nf);
    take(data, at, r.vertex_labels.data(), nv);
    take(data, at, r.face_labels.data(), nf);
    return r;
}

void write_raw(const std::string &path, const std::vector<double> &positions,
               const std::vector<std::uint32_t> &triangles) {
    std::ofstream out(path, std::ios::binary);
    const std::uint64_t nv = positions.size() / 3, nf = triangles.size() / 3;
    out.write(reinterpret_cast<const char *>(&nv), sizeof nv);
    out.write(reinterpret_cast<const char *>(&nf), sizeof nf);
    out.write(reinterpret_cast<const char *>(positions.data()), positions.size() * sizeof(double));
    out.write(reinterpret_cast<const char *>(triangles.data()),
              triangles.size() * sizeof(std::uint32_t));
}

/// Runs reference_labels.py MODE INPUT OUT with the keys; the result it wrote.
Reference run_reference(const Options &o, const char *mode, const std::string &input,
                        const std::string &out) {
    std::string command = "'" + o.python + "' '" + o.script + "' " + mode + " '" + input +
                          "' '" + out + "'";
    for (const std::string &k : o.keys) command += " " + k;
    if (std::system(command.c_str()) != 0) {
        std::cerr << "failed: " << command << "\n";
        std::exit(2);
    }
    return read_reference(out);
}

Options parse(int argc, char **argv) {
    if (argc < 5) {
        std::cerr << "usage: openmesh_crosscheck PYTHON REFERENCE_PY MESH WORKDIR [options] "
                     "[key=value...]\n";
        std::exit(2);
    }
    Options o;
    o.python = argv[1];
    o.script = argv[2];
    o.mesh = argv[3];
    o.workdir = argv[4];
    for (int i = 5; i < argc; i++) {
        const std::string a = argv[i];
        const std::size_t eq = a.find('=');
        const std::string key = a.substr(0, eq), value = eq == std::string::npos ? "" : a.substr(eq + 1);
        if (key == "--kernel") o.kernel = value;
        else if (key == "--point") o.point = value;
        else if (key == "--expect") o.expect = value;
        else {
            o.keys.push_back(a);
            if (key == "k") o.params.k = static_cast<std::uint32_t>(std::stoul(value));
            else if (key == "weights") o.params.weights = value == "cotangent" ? gcfseg::Weights::Cotangent : gcfseg::Weights::Unit;
            else if (key == "window") o.params.window = std::stod(value);
            else if (key == "split") o.params.split_connected = value == "1";
            else if (key == "filter") o.params.filter = value == "average_then_absolute" ? gcfseg::ProfileFilter::AverageThenAbsolute : gcfseg::ProfileFilter::AbsoluteThenAverage;
            else {
                std::cerr << "unknown argument " << a << "\n";
                std::exit(2);
            }
        }
    }
    return o;
}

std::uint32_t from_property(int label) {
    return label < 0 ? gcfseg::no_label : static_cast<std::uint32_t>(label);
}

/// A key for "the same coordinates", bitwise.
std::array<std::uint64_t, 3> position_key(const double *p) {
    std::array<std::uint64_t, 3> key;
    std::memcpy(key.data(), p, sizeof key);
    return key;
}

std::vector<double> rounded_to_float(const std::vector<double> &v) {
    std::vector<double> out(v.size());
    for (std::size_t i = 0; i < v.size(); i++) out[i] = static_cast<float>(v[i]);
    return out;
}

/// The fraction of elements on which labels a and b agree once b's segments are renamed to
/// a's by majority (1: the same partition).
double agreement(const std::vector<std::uint32_t> &a, const std::vector<std::uint32_t> &b) {
    std::map<std::uint32_t, std::map<std::uint32_t, std::size_t>> votes;
    for (std::size_t i = 0; i < a.size(); i++) votes[b[i]][a[i]]++;
    std::size_t agree = 0;
    for (const auto &entry : votes) {
        std::size_t best = 0;
        for (const auto &count : entry.second) best = std::max(best, count.second);
        agree += best;
    }
    return a.empty() ? 1.0 : double(agree) / double(a.size());
}

template <class OMesh>
int crosscheck(const Options &o) {
    OMesh om;
    OpenMesh::IO::Options read_options;
    if (!OpenMesh::IO::read_mesh(om, o.mesh, read_options)) {
        std::cerr << "OpenMesh cannot read " << o.mesh << "\n";
        return 2;
    }
    const gcfseg::openmesh::TriangleArrays arrays = gcfseg::openmesh::triangle_arrays(om);
    gcfseg::openmesh::Converted converted = gcfseg::openmesh::to_gcfseg(om);
    converted.mesh.fiedler_segment(o.params);
    gcfseg::openmesh::write_segments(om, converted.mesh, converted.map);

    // What the OpenMesh user gets: the "segment" properties.
    auto vprop = OpenMesh::getProperty<OpenMesh::VertexHandle, int>(om, "segment");
    auto fprop = OpenMesh::getProperty<OpenMesh::FaceHandle, int>(om, "segment");
    std::vector<std::uint32_t> om_vertex_labels, om_face_labels;
    for (auto v : om.all_vertices()) om_vertex_labels.push_back(from_property(vprop[v]));
    for (auto f : om.all_faces()) om_face_labels.push_back(from_property(fprop[f]));
    const std::vector<std::uint32_t> triangle_labels = converted.mesh.face_labels();
    const std::size_t nv = arrays.positions.size() / 3, nt = arrays.triangles.size() / 3;
    std::printf("OpenMesh (%s mesh, %s points): %zu vertices, %zu faces -> %zu triangles, "
                "%zu segments\n",
                o.kernel.c_str(), o.point.c_str(), nv, static_cast<std::size_t>(om.n_faces()),
                nt, converted.mesh.segment_count());
    // Polygons: the face property follows the documented rule from the triangles'.
    CHECK(om_face_labels == gcfseg::openmesh::face_labels_of_triangles(triangle_labels, converted.map));

    const Reference ref = run_reference(o, "file", o.mesh, o.workdir + "/reference.bin");
    const std::size_t rv = ref.positions.size() / 3, rt = ref.triangles.size() / 3;
    std::printf("pymeshlab: %zu vertices, %zu triangles; binding: status %d, %zu segments\n",
                rv, rt, ref.status, ref.count);
    CHECK_EQ(ref.status, 0);
    if (ref.status != 0) {
        std::printf("reference failed: %s\n", ref.message.c_str());
        return check::finish();
    }

    // Which pymeshlab vertex each OpenMesh vertex is (by coordinates, exact or as floats).
    const std::vector<double> ref_float = rounded_to_float(ref.positions);
    std::map<std::array<std::uint64_t, 3>, std::uint32_t> exact_vertex, float_vertex;
    for (std::uint32_t v = 0; v < rv; v++) {
        exact_vertex.emplace(position_key(&ref.positions[3 * v]), v);
        float_vertex.emplace(position_key(&ref_float[3 * v]), v);
    }
    std::vector<char> referenced(nv, 0);
    for (std::uint32_t i : arrays.triangles) referenced[i] = 1;
    const std::uint32_t none = gcfseg::no_label;
    std::vector<std::uint32_t> original(nv, none);
    std::size_t n_exact = 0, n_float = 0, n_unmatched_referenced = 0, n_unreferenced = 0;
    for (std::uint32_t v = 0; v < nv; v++) {
        // The same index first (a file may hold two vertices at one position), then any.
        const auto key = position_key(&arrays.positions[3 * v]);
        auto e = exact_vertex.find(key);
        auto f = float_vertex.find(key);
        if (v < rv && key == position_key(&ref.positions[3 * v])) { original[v] = v; n_exact++; }
        else if (v < rv && key == position_key(&ref_float[3 * v])) { original[v] = v; n_float++; }
        else if (e != exact_vertex.end()) { original[v] = e->second; n_exact++; }
        else if (f != float_vertex.end()) { original[v] = f->second; n_float++; }
        if (!referenced[v]) n_unreferenced++;
        else if (original[v] == none) n_unmatched_referenced++;
    }
    const bool as_floats = n_float > 0;
    std::printf("positions: %zu equal to pymeshlab's, %zu equal to pymeshlab's rounded to float, "
                "%zu referenced without a match, %zu unreferenced\n",
                n_exact, n_float, n_unmatched_referenced, n_unreferenced);
    CHECK_EQ(n_unmatched_referenced, static_cast<std::size_t>(0));
    // A coordinate read as float is the nearest float: then all are (or are exact as floats).
    if (as_floats) CHECK(arrays.positions == rounded_to_float(arrays.positions));

    // The class of difference.
    bool identity = nv == rv, prefix = nv >= rv;
    for (std::uint32_t v = 0; v < nv; v++) {
        identity = identity && original[v] == v;
        if (v < rv) prefix = prefix && original[v] == v;
    }
    std::vector<std::uint32_t> mapped(arrays.triangles.size());
    for (std::size_t i = 0; i < mapped.size(); i++) mapped[i] = original[arrays.triangles[i]];
    std::string found;
    // (Any other difference, say another vertex order, is not one these files show: it fails.)
    if (identity) found = "same";
    else if (prefix) found = "split";
    else found = "another vertex order or count";
    std::printf("loaders: %s (expected %s); positions %s\n", found.c_str(), o.expect.c_str(),
                as_floats ? "as floats (the reference rounds pymeshlab's to float)" : "identical");
    CHECK_EQ(found, o.expect);
    CHECK_EQ(nt, rt);
    CHECK(mapped == ref.triangles);

    if (found == "same") {
        // The reference on the arrays OpenMesh holds: pymeshlab's rounded to float when
        // OpenMesh read floats: the adapter's very arrays.
        Options fo = o;
        if (as_floats) fo.keys.push_back("float=1");
        const Reference same_precision =
            as_floats ? run_reference(fo, "file", o.mesh, o.workdir + "/reference_float.bin") : ref;
        CHECK_EQ(same_precision.status, 0);
        CHECK(arrays.positions.size() == same_precision.positions.size() &&
              std::memcmp(arrays.positions.data(), same_precision.positions.data(),
                          arrays.positions.size() * sizeof(double)) == 0);
        CHECK(arrays.triangles == same_precision.triangles);
        CHECK_EQ(converted.mesh.segment_count(), same_precision.count);
        CHECK(om_vertex_labels == same_precision.vertex_labels);
        CHECK(triangle_labels == same_precision.face_labels);
        if (o.kernel == "tri") CHECK(om_face_labels == same_precision.face_labels);
        std::printf("compared: identical arrays, identical labels (vertex and face)\n");
        if (as_floats && o.params.weights == gcfseg::Weights::Unit) {
            CHECK(om_vertex_labels == ref.vertex_labels);
            CHECK(triangle_labels == ref.face_labels);
            std::printf("compared: unit weights ignore positions: also equal to the labels of "
                        "pymeshlab's double positions\n");
        } else if (as_floats) {
            // Informative only: how much float rounding moves geometric weights' labels.
            std::printf("for information: against pymeshlab's double positions, the same "
                        "partition on %.4f%% of faces\n",
                        100 * agreement(triangle_labels, ref.face_labels));
        }
    } else if (found == "split") {
        // The C API on OpenMesh's own arrays, exactly.
        write_raw(o.workdir + "/openmesh_arrays.bin", arrays.positions, arrays.triangles);
        const Reference own = run_reference(o, "raw", o.workdir + "/openmesh_arrays.bin",
                                            o.workdir + "/reference_openmesh.bin");
        CHECK_EQ(own.status, 0);
        CHECK_EQ(converted.mesh.segment_count(), own.count);
        CHECK(om_vertex_labels == own.vertex_labels);
        CHECK(triangle_labels == own.face_labels);
        std::printf("compared: labels equal to the C API's on OpenMesh's arrays\n");
        std::printf("OpenMesh added %zu copies of file vertices; mapped back, its "
                    "triangles are the file's\n", nv - rv);
    }
    return check::finish();
}

} // namespace

int main(int argc, char **argv) {
    const Options o = parse(argc, argv);
    check::section(o.mesh.c_str());
    if (o.kernel == "tri" && o.point == "float") return crosscheck<OpenMesh::TriMesh_ArrayKernelT<>>(o);
    if (o.kernel == "tri") return crosscheck<OpenMesh::TriMesh_ArrayKernelT<DoubleTraits>>(o);
    if (o.point == "float") return crosscheck<OpenMesh::PolyMesh_ArrayKernelT<>>(o);
    return crosscheck<OpenMesh::PolyMesh_ArrayKernelT<DoubleTraits>>(o);
}
