// Tests of include/gcfseg_openmesh.hpp on OpenMesh meshes built in memory: the arrays the
// adapter hands to gcfseg (vertices by idx, faces fan-triangulated, deleted faces skipped),
// labels equal to direct C calls on those arrays, the results written back as OpenMesh
// properties and colours, polygons labelled by the documented area rule, errors, progress.
#include "gcfseg_openmesh.hpp"

#include "check.hpp"
#include "meshes.hpp"

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include <unistd.h>

namespace {

struct DoubleTraits : OpenMesh::DefaultTraits {
    typedef OpenMesh::Vec3d Point;
};
/// Float RGBA colours instead of the default Vec3uc.
struct Rgba4fTraits : OpenMesh::DefaultTraits {
    typedef OpenMesh::Vec4f Color;
};
using TriMesh = OpenMesh::TriMesh_ArrayKernelT<>;
using TriMeshD = OpenMesh::TriMesh_ArrayKernelT<DoubleTraits>;
using PolyMeshD = OpenMesh::PolyMesh_ArrayKernelT<DoubleTraits>;
using TriMesh4f = OpenMesh::TriMesh_ArrayKernelT<Rgba4fTraits>;

template <class OMesh>
OMesh from_arrays(const meshes::Arrays &m) {
    OMesh om;
    std::vector<typename OMesh::VertexHandle> vh;
    for (std::size_t v = 0; v < m.n_vertices(); v++) {
        const double *p = &m.positions[3 * v];
        vh.push_back(om.add_vertex(typename OMesh::Point(p[0], p[1], p[2])));
    }
    for (std::size_t t = 0; t < m.n_triangles(); t++)
        om.add_face(vh[m.triangles[3 * t]], vh[m.triangles[3 * t + 1]], vh[m.triangles[3 * t + 2]]);
    return om;
}

/// Labels by direct C calls on flat arrays.
struct CLabels {
    std::size_t count = 0;
    std::vector<std::uint32_t> vertex, face;
};
CLabels c_labels(const std::vector<double> &positions, const std::vector<std::uint32_t> &triangles,
                 std::uint32_t k) {
    CLabels r;
    gcfseg_mesh *h = nullptr;
    const std::size_t nv = positions.size() / 3, nt = triangles.size() / 3;
    if (gcfseg_mesh_new(positions.data(), nv, triangles.data(), nt, &h) != GCFSEG_OK) return r;
    gcfseg_fiedler_params p;
    gcfseg_fiedler_params_default(&p);
    p.k = k;
    if (gcfseg_fiedler_segment(h, &p) == GCFSEG_OK) {
        r.vertex.resize(nv);
        r.face.resize(nt);
        gcfseg_segment_count(h, &r.count);
        gcfseg_get_labels(h, GCFSEG_VERTEX, r.vertex.data(), nv);
        gcfseg_get_labels(h, GCFSEG_FACE, r.face.data(), nt);
    }
    gcfseg_mesh_free(h);
    return r;
}

gcfseg::FiedlerParams params_k(std::uint32_t k) {
    gcfseg::FiedlerParams p;
    p.k = k;
    return p;
}

template <class OMesh>
std::vector<int> vertex_property(OMesh &om, const char *name) {
    auto prop = OpenMesh::getProperty<OpenMesh::VertexHandle, int>(om, name);
    std::vector<int> out;
    for (auto v : om.all_vertices()) out.push_back(prop[v]);
    return out;
}
template <class OMesh>
std::vector<int> face_property(OMesh &om, const char *name) {
    auto prop = OpenMesh::getProperty<OpenMesh::FaceHandle, int>(om, name);
    std::vector<int> out;
    for (auto f : om.all_faces()) out.push_back(prop[f]);
    return out;
}
std::vector<int> as_ints(const std::vector<std::uint32_t> &labels) {
    std::vector<int> out;
    for (std::uint32_t l : labels) out.push_back(l == gcfseg::no_label ? -1 : static_cast<int>(l));
    return out;
}

// -------------------------------------------------------------------------------------------

void triangle_mesh_arrays_and_labels() {
    check::section("TriMesh: arrays, labels equal to the C API's, properties, colours");
    const meshes::Arrays bell = meshes::dumbbell();
    TriMeshD om = from_arrays<TriMeshD>(bell);
    const gcfseg::openmesh::TriangleArrays a = gcfseg::openmesh::triangle_arrays(om);
    // Double points: the arrays are the input, bit for bit, in the same order.
    CHECK(a.positions.size() == bell.positions.size() &&
          std::memcmp(a.positions.data(), bell.positions.data(),
                      bell.positions.size() * sizeof(double)) == 0);
    CHECK(a.triangles == bell.triangles);
    CHECK_EQ(a.map.n_faces(), bell.n_triangles());
    CHECK_EQ(a.map.n_triangles(), bell.n_triangles());
    CHECK_EQ(a.map.first_triangle.back(), static_cast<std::uint32_t>(bell.n_triangles()));

    gcfseg::openmesh::Converted c = gcfseg::openmesh::to_gcfseg(om);
    c.mesh.fiedler_segment(params_k(3));
    gcfseg::openmesh::write_segments(om, c.mesh, c.map);
    const CLabels ref = c_labels(bell.positions, bell.triangles, 3);
    CHECK_EQ(c.mesh.segment_count(), ref.count);
    CHECK_EQ(ref.count, static_cast<std::size_t>(3));
    CHECK(vertex_property(om, "segment") == as_ints(ref.vertex));
    CHECK(face_property(om, "segment") == as_ints(ref.face));
    CHECK(gcfseg::openmesh::face_labels(c.mesh, c.map) == ref.face);
    // Colours: requested, one per label (the palette), equal within a segment.
    CHECK(om.has_vertex_colors() && om.has_face_colors());
    bool colours = true;
    for (auto f : om.faces())
        colours = colours && om.color(f) == gcfseg::openmesh::detail::to_mesh_color<TriMeshD>(ref.face[f.idx()]);
    CHECK(colours);
    const auto f0 = om.color(om.face_handle(0));
    const auto flast = om.color(om.face_handle(static_cast<int>(om.n_faces() - 1)));
    CHECK(f0 != flast); // the two ends are different segments
    // The properties are persistent (OpenMesh's writers may store them).
    OpenMesh::FPropHandleT<int> handle;
    CHECK(om.get_property_handle(handle, "segment") && om.property(handle).persistent());

    // Float points (the default TriMesh): the arrays hold the floats, widened.
    TriMesh omf = from_arrays<TriMesh>(bell);
    const auto af = gcfseg::openmesh::triangle_arrays(omf);
    bool widened = true;
    for (std::size_t i = 0; i < bell.positions.size(); i++)
        widened = widened && af.positions[i] == static_cast<double>(static_cast<float>(bell.positions[i]));
    CHECK(widened);
    const std::size_t n = gcfseg::openmesh::fiedler_segment(omf, params_k(3));
    const CLabels reff = c_labels(af.positions, af.triangles, 3);
    CHECK_EQ(n, reff.count);
    CHECK(face_property(omf, "segment") == as_ints(reff.face));
    CHECK(vertex_property(omf, "segment") == as_ints(reff.vertex));
}

void polygon_mesh() {
    check::section("PolyMesh: fan triangulation, map, polygon labels by area");
    // The dumbbell's rings as quads and its caps as one 24-gon each.
    const int rings = 60, around = 24;
    const meshes::Arrays bell = meshes::dumbbell(rings, around);
    PolyMeshD om;
    std::vector<PolyMeshD::VertexHandle> vh;
    for (std::size_t v = 0; v < bell.n_vertices(); v++)
        vh.push_back(om.add_vertex(PolyMeshD::Point(&bell.positions[3 * v])));
    const auto ring = [&](int i, int j) { return vh[i * around + j % around]; };
    for (int i = 0; i + 1 < rings; i++)
        for (int j = 0; j < around; j++)
            om.add_face(ring(i, j), ring(i + 1, j), ring(i + 1, j + 1), ring(i, j + 1));
    std::vector<PolyMeshD::VertexHandle> cap0, cap1;
    for (int j = 0; j < around; j++) {
        cap0.push_back(ring(0, j));
        cap1.push_back(ring(rings - 1, around - j));
    }
    om.add_face(cap0);
    om.add_face(cap1);
    const std::size_t n_quads = std::size_t(rings - 1) * around;
    CHECK_EQ(om.n_faces(), n_quads + 2);

    const auto a = gcfseg::openmesh::triangle_arrays(om);
    CHECK_EQ(a.map.n_triangles(), 2 * n_quads + 2 * (around - 2));
    CHECK_EQ(a.map.first_triangle[1], 2u);
    CHECK_EQ(a.map.first_triangle[n_quads + 1] - a.map.first_triangle[n_quads],
             static_cast<std::uint32_t>(around - 2));
    // Face 0 = (c0, c1, c2, c3) -> (c0, c1, c2), (c0, c2, c3).
    std::vector<std::uint32_t> quad;
    for (auto v : om.fv_range(om.face_handle(0))) quad.push_back(v.idx());
    const std::vector<std::uint32_t> first2(a.triangles.begin(), a.triangles.begin() + 6);
    CHECK(first2 == (std::vector<std::uint32_t>{quad[0], quad[1], quad[2], quad[0], quad[2], quad[3]}));
    bool faces_ok = true;
    for (std::size_t t = 0; t < a.map.n_triangles(); t++) {
        const std::uint32_t f = a.map.face_of_triangle[t];
        faces_ok = faces_ok && a.map.first_triangle[f] <= t && t < a.map.first_triangle[f + 1];
    }
    CHECK(faces_ok);

    gcfseg::openmesh::Converted c = gcfseg::openmesh::to_gcfseg(om);
    c.mesh.fiedler_segment(params_k(3));
    gcfseg::openmesh::write_segments(om, c.mesh, c.map);
    const CLabels ref = c_labels(a.positions, a.triangles, 3);
    CHECK(c.mesh.face_labels() == ref.face);
    CHECK(vertex_property(om, "segment") == as_ints(ref.vertex));
    // Per polygon: the label covering the largest part of its area (recomputed here).
    std::vector<int> expected;
    for (std::size_t f = 0; f < a.map.n_faces(); f++) {
        std::vector<double> area(ref.count, 0.0);
        for (std::uint32_t t = a.map.first_triangle[f]; t < a.map.first_triangle[f + 1]; t++)
            area[ref.face[t]] += a.map.triangle_area[t];
        std::size_t best = ref.face[a.map.first_triangle[f]];
        for (std::size_t l = 0; l < area.size(); l++)
            if (area[l] > area[best]) best = l;
        expected.push_back(static_cast<int>(best));
    }
    CHECK(face_property(om, "segment") == expected);

    // The rule on a hand-made map: a quad split 1 : 2 by area takes the larger label; a tie
    // takes the first triangle's.
    gcfseg::openmesh::TriangleMap map;
    map.first_triangle = {0, 2, 4};
    map.face_of_triangle = {0, 0, 1, 1};
    map.triangle_area = {1.0, 2.0, 1.5, 1.5};
    CHECK(gcfseg::openmesh::face_labels_of_triangles({4, 7, 5, 2}, map) ==
          (std::vector<std::uint32_t>{7, 5}));
}

void deleted_faces_and_options() {
    check::section("deleted faces, property names, RGBA float colours");
    const meshes::Arrays bell = meshes::dumbbell();
    TriMesh4f om = from_arrays<TriMesh4f>(bell);
    om.request_face_status();
    om.request_edge_status();
    om.request_halfedge_status();
    om.request_vertex_status();
    om.delete_face(om.face_handle(7), false);
    const auto a = gcfseg::openmesh::triangle_arrays(om);
    CHECK_EQ(a.map.n_faces(), bell.n_triangles());
    CHECK_EQ(a.map.n_triangles(), bell.n_triangles() - 1);
    CHECK_EQ(a.map.first_triangle[7], a.map.first_triangle[8]);

    gcfseg::openmesh::WriteOptions options;
    options.vertex_property = "";
    options.face_property = "part";
    options.vertex_colors = false;
    CHECK_EQ(gcfseg::openmesh::fiedler_segment(om, params_k(2), options), static_cast<std::size_t>(2));
    CHECK(!OpenMesh::hasProperty<OpenMesh::VertexHandle, int>(om, "segment"));
    CHECK(!OpenMesh::hasProperty<OpenMesh::FaceHandle, int>(om, "segment"));
    CHECK(!om.has_vertex_colors() && om.has_face_colors());
    const std::vector<int> part = face_property(om, "part");
    CHECK_EQ(part[7], -1);
    const CLabels ref = c_labels(a.positions, a.triangles, 2);
    std::vector<int> expected = as_ints(ref.face);
    expected.insert(expected.begin() + 7, -1);
    CHECK(part == expected);
    CHECK(om.color(om.face_handle(7)) == OpenMesh::Vec4f(0.6f, 0.6f, 0.6f, 1.0f));
    CHECK(om.color(om.face_handle(0))[3] == 1.0f);
}

void errors_and_progress() {
    check::section("errors: exceptions and Results; progress through the adapter's mesh");
    TriMesh empty;
    auto r = gcfseg::openmesh::try_to_gcfseg(empty);
    CHECK(r.status() == gcfseg::Status::InvalidMesh);
    bool thrown = false;
    try {
        gcfseg::openmesh::fiedler_segment(empty);
    } catch (const gcfseg::Error &e) {
        thrown = e.status() == gcfseg::Status::InvalidMesh;
    }
    CHECK(thrown);

    const meshes::Arrays bell = meshes::dumbbell(), box = meshes::box();
    TriMesh om = from_arrays<TriMesh>(bell), other = from_arrays<TriMesh>(box);
    auto c = gcfseg::openmesh::to_gcfseg(om);
    // Results asked for before a segmentation.
    CHECK(gcfseg::openmesh::try_write_segments(om, c.mesh, c.map).status() == gcfseg::Status::NotReady);
    // A bad window: the C API's InvalidArgument, through the all-in-one form (a k too large
    // for the mesh is best effort).
    gcfseg::FiedlerParams bad_window = params_k(3);
    bad_window.window = 1.5;
    auto too_many = gcfseg::openmesh::try_fiedler_segment(other, bad_window);
    CHECK(too_many.status() == gcfseg::Status::InvalidArgument && !too_many.message().empty());
    CHECK(!OpenMesh::hasProperty<OpenMesh::FaceHandle, int>(other, "segment"));

    int calls = 0;
    c.mesh.set_progress([&calls](float, const char *) { return ++calls < 2; });
    CHECK(c.mesh.try_fiedler_segment(params_k(3)).status() == gcfseg::Status::Cancelled);
    c.mesh.clear_progress();
    c.mesh.fiedler_segment(params_k(3));
    // Results written into another mesh than the one they were made from: refused.
    auto wrong = gcfseg::openmesh::try_write_segments(other, c.mesh, c.map);
    CHECK(wrong.status() == gcfseg::Status::InvalidArgument);
    CHECK(wrong.message().find("not the mesh it was made from") != std::string::npos);
    gcfseg::openmesh::write_segments(om, c.mesh, c.map);
    CHECK(OpenMesh::hasProperty<OpenMesh::FaceHandle, int>(om, "segment"));
}

void best_effort_warnings() {
    check::section("best effort: a k too large, the warnings of the all-in-one forms");
    const meshes::Arrays bell = meshes::dumbbell(), box = meshes::box();
    TriMesh om = from_arrays<TriMesh>(bell);
    std::vector<std::string> said{"left from before"};
    const std::size_t n = gcfseg::openmesh::fiedler_segment(om, params_k(100000), {}, &said);
    CHECK(n >= 2 && n < 100000);
    CHECK(OpenMesh::hasProperty<OpenMesh::FaceHandle, int>(om, "segment"));
    CHECK_EQ(said.size(), static_cast<std::size_t>(1));
    CHECK(!said.empty() && said[0].find("k = 100000 is more than the mesh allows") == 0 &&
          said[0].find("segmented with k = " + std::to_string(n)) != std::string::npos);
    // As asked: none (the list is cleared first).
    CHECK_EQ(gcfseg::openmesh::fiedler_segment(om, params_k(3), {}, &said), static_cast<std::size_t>(3));
    CHECK(said.empty());
    // Without the pointer: as before.
    CHECK(gcfseg::openmesh::try_fiedler_segment(om, params_k(100000)).ok());

    const gcfseg::GcfParams fast = gcfseg::GcfParams()
                                       .with_mode(gcfseg::MetricMode::Exact)
                                       .with_iterations(2)
                                       .with_k(50);
    TriMesh small = from_arrays<TriMesh>(box); // 12 vertices
    auto gcf = gcfseg::openmesh::try_gcf_segment(small, fast, {}, &said);
    CHECK(gcf.ok() && *gcf <= box.n_vertices());
    CHECK(!said.empty() && said[0].find("k = 50 is more than the mesh allows") != std::string::npos);
    gcfseg::RemeshParams remesh;
    auto homogenised = gcfseg::openmesh::try_fiedler_segment_homogenised(small, params_k(100000), remesh, {}, &said);
    CHECK(homogenised.ok());
    CHECK(!said.empty() && said[0].find("more than the mesh allows") != std::string::npos);
    // A failure leaves the list empty.
    gcfseg::FiedlerParams bad_window = params_k(3);
    bad_window.window = 1.5;
    CHECK(gcfseg::openmesh::try_fiedler_segment(small, bad_window, {}, &said).status() ==
          gcfseg::Status::InvalidArgument);
    CHECK(said.empty());
}

void write_and_read_back() {
    check::section("a coloured PLY written by OpenMesh, read back");
    const meshes::Arrays bell = meshes::dumbbell();
    TriMesh om = from_arrays<TriMesh>(bell);
    gcfseg::openmesh::fiedler_segment(om, params_k(3));
    // Per process: the plain, ASan and valgrind runs may run at once.
    const std::string path = "test_openmesh_out_" + std::to_string(getpid()) + ".ply";
    OpenMesh::IO::Options wopt = OpenMesh::IO::Options::VertexColor | OpenMesh::IO::Options::FaceColor;
    CHECK(OpenMesh::IO::write_mesh(om, path, wopt));
    TriMesh back;
    back.request_vertex_colors();
    back.request_face_colors();
    OpenMesh::IO::Options ropt = wopt;
    CHECK(OpenMesh::IO::read_mesh(back, path, ropt));
    CHECK_EQ(back.n_faces(), om.n_faces());
    bool same = back.n_faces() == om.n_faces() && ropt.face_has_color();
    for (auto f : om.faces())
        same = same && back.color(back.face_handle(f.idx())) == om.color(f);
    CHECK(same);
    std::remove(path.c_str());
}

void gcf_segment_and_distance() {
    check::section("GCF through the adapter: labels and distance as properties, equal to C calls");
    // The knight read by OpenMesh (OFF, float points): compared with C calls on the arrays
    // the adapter gives gcfseg (the floats, widened).
    TriMesh om;
    CHECK(OpenMesh::IO::read_mesh(om, GCFSEG_TEST_DATA "/decimated-knight.off"));
    CHECK_EQ(om.n_vertices(), static_cast<std::size_t>(502));
    const auto a = gcfseg::openmesh::triangle_arrays(om);
    const gcfseg::GcfParams fast = gcfseg::GcfParams()
                                       .with_k(4)
                                       .with_mode(gcfseg::MetricMode::Landmark)
                                       .with_landmarks(16)
                                       .with_iterations(10);
    const gcfseg_gcf_params c_fast = fast.to_c();

    gcfseg_mesh *h = nullptr;
    CHECK_EQ(gcfseg_mesh_new(a.positions.data(), a.positions.size() / 3, a.triangles.data(),
                             a.triangles.size() / 3, &h),
             GCFSEG_OK);
    CHECK_EQ(gcfseg_gcf_segment(h, &c_fast), GCFSEG_OK);
    std::size_t count = 0;
    gcfseg_segment_count(h, &count);
    std::vector<std::uint32_t> vertex(om.n_vertices()), face(om.n_faces());
    gcfseg_get_labels(h, GCFSEG_VERTEX, vertex.data(), vertex.size());
    gcfseg_get_labels(h, GCFSEG_FACE, face.data(), face.size());
    std::vector<double> distance(om.n_vertices());
    CHECK_EQ(gcfseg_gcf_distance(h, 17, &c_fast, distance.data(), distance.size()), GCFSEG_OK);
    // Fiedler with GCF weights after the metric (gcf_segment stored it).
    gcfseg_fiedler_params fp;
    gcfseg_fiedler_params_default(&fp);
    fp.k = 3;
    fp.weights = GCFSEG_WEIGHTS_GCF;
    CHECK_EQ(gcfseg_fiedler_segment(h, &fp), GCFSEG_OK);
    std::vector<std::uint32_t> gcf_weight_faces(om.n_faces());
    gcfseg_get_labels(h, GCFSEG_FACE, gcf_weight_faces.data(), gcf_weight_faces.size());
    gcfseg_mesh_free(h);

    // All in one: properties and colours, as fiedler_segment writes them.
    CHECK_EQ(gcfseg::openmesh::gcf_segment(om, fast), count);
    CHECK(count >= 4);
    CHECK(vertex_property(om, "segment") == as_ints(vertex));
    CHECK(face_property(om, "segment") == as_ints(face));
    CHECK(om.has_face_colors() && om.has_vertex_colors());
    CHECK(om.color(om.face_handle(0)) == gcfseg::openmesh::detail::to_mesh_color<TriMesh>(face[0]));

    // The distance as a persistent double vertex property, bit for bit the C one.
    const std::vector<double> r = gcfseg::openmesh::gcf_distance(om, om.vertex_handle(17), fast);
    CHECK(r.size() == distance.size() &&
          std::memcmp(r.data(), distance.data(), r.size() * sizeof(double)) == 0);
    auto prop = OpenMesh::getProperty<OpenMesh::VertexHandle, double>(om, "gcf_distance");
    bool same = true;
    for (auto v : om.all_vertices())
        same = same && std::memcmp(&prop[v], &distance[v.idx()], sizeof(double)) == 0;
    CHECK(same);
    OpenMesh::VPropHandleT<double> dh;
    CHECK(om.get_property_handle(dh, "gcf_distance") && om.property(dh).persistent());
    // Another name; the Result form.
    auto named = gcfseg::openmesh::try_gcf_distance(om, om.vertex_handle(17), fast, "r17");
    CHECK(named.ok() && OpenMesh::hasProperty<OpenMesh::VertexHandle, double>(om, "r17"));

    // Fiedler with GCF weights through the adapter: a metric on the converted mesh first.
    auto c = gcfseg::openmesh::to_gcfseg(om);
    gcfseg::FiedlerParams gcf_weights;
    gcf_weights.k = 3;
    gcf_weights.weights = gcfseg::Weights::Gcf;
    CHECK(c.mesh.try_fiedler_segment(gcf_weights).status() == gcfseg::Status::NotReady);
    CHECK(gcfseg::openmesh::try_fiedler_segment(om, gcf_weights).status() == gcfseg::Status::NotReady);
    c.mesh.compute_gcf_metric(fast);
    c.mesh.fiedler_segment(gcf_weights);
    gcfseg::openmesh::write_segments(om, c.mesh, c.map);
    CHECK(face_property(om, "segment") == as_ints(gcf_weight_faces));

    // Errors: bad parameters, a bad source handle, values of the wrong length.
    TriMesh other = from_arrays<TriMesh>(meshes::box());
    auto bad = gcfseg::openmesh::try_gcf_segment(other, gcfseg::GcfParams(fast).with_time_step(0));
    CHECK(bad.status() == gcfseg::Status::InvalidArgument && !bad.message().empty());
    CHECK(!OpenMesh::hasProperty<OpenMesh::FaceHandle, int>(other, "segment"));
    // A k above the 12 vertices: best effort (the most the mesh allows, with a warning).
    std::vector<std::string> said;
    CHECK(gcfseg::openmesh::gcf_segment(other, gcfseg::GcfParams(fast).with_k(13), {}, &said) <= 12u);
    CHECK(!said.empty() && said[0].find("k = 13 is more than the mesh allows") != std::string::npos);
    auto no_vertex = gcfseg::openmesh::try_gcf_distance(other, OpenMesh::VertexHandle(), fast);
    CHECK(no_vertex.status() == gcfseg::Status::InvalidArgument);
    CHECK(gcfseg::openmesh::try_gcf_distance(other, OpenMesh::VertexHandle(12), fast).status() ==
          gcfseg::Status::InvalidArgument);
    CHECK(gcfseg::openmesh::try_gcf_distance(other, other.vertex_handle(0),
                                             gcfseg::GcfParams().with_time_step(-1))
              .status() == gcfseg::Status::InvalidArgument);
    CHECK(!OpenMesh::hasProperty<OpenMesh::VertexHandle, double>(other, "gcf_distance"));
    CHECK(gcfseg::openmesh::try_write_vertex_values(other, std::vector<double>(3, 0.0)).status() ==
          gcfseg::Status::InvalidArgument);
    gcfseg::openmesh::write_vertex_values(other, std::vector<double>(12, 1.5), "ones");
    CHECK(OpenMesh::getProperty<OpenMesh::VertexHandle, double>(other, "ones")[other.vertex_handle(11)] == 1.5);
}

void homogenised_all_in_one() {
    check::section("homogenised segmentations through the adapter: the labels of C calls on the same arrays");
    TriMesh om;
    CHECK(OpenMesh::IO::read_mesh(om, GCFSEG_TEST_DATA "/decimated-knight.off"));
    const auto a = gcfseg::openmesh::triangle_arrays(om);
    gcfseg::FiedlerParams fiedler;
    fiedler.k = 3;
    const gcfseg::GcfParams gcf = gcfseg::GcfParams()
                                      .with_k(3)
                                      .with_mode(gcfseg::MetricMode::Landmark)
                                      .with_landmarks(16)
                                      .with_iterations(10);
    const gcfseg::RemeshParams remesh = gcfseg::RemeshParams().with_iterations(5);
    const gcfseg_remesh_params c_remesh = remesh.to_c();
    for (int method = 0; method < 2; ++method) {
        gcfseg_mesh *h = nullptr;
        CHECK_EQ(gcfseg_mesh_new(a.positions.data(), a.positions.size() / 3, a.triangles.data(),
                                 a.triangles.size() / 3, &h),
                 GCFSEG_OK);
        gcfseg_fiedler_params c_fiedler;
        gcfseg_fiedler_params_default(&c_fiedler);
        c_fiedler.k = 3;
        const gcfseg_gcf_params c_gcf = gcf.to_c();
        CHECK_EQ(method == 0 ? gcfseg_fiedler_segment_homogenised(h, &c_fiedler, &c_remesh)
                             : gcfseg_gcf_segment_homogenised(h, &c_gcf, &c_remesh),
                 GCFSEG_OK);
        std::size_t count = 0;
        gcfseg_segment_count(h, &count);
        std::vector<std::uint32_t> vertex(om.n_vertices()), face(om.n_faces());
        gcfseg_get_labels(h, GCFSEG_VERTEX, vertex.data(), vertex.size());
        gcfseg_get_labels(h, GCFSEG_FACE, face.data(), face.size());
        gcfseg_mesh_free(h);
        TriMesh copy = om;
        const std::size_t got = method == 0
                                    ? gcfseg::openmesh::fiedler_segment_homogenised(copy, fiedler, remesh)
                                    : gcfseg::openmesh::gcf_segment_homogenised(copy, gcf, remesh);
        CHECK_EQ(got, count);
        CHECK(count >= 2);
        CHECK(vertex_property(copy, "segment") == as_ints(vertex));
        CHECK(face_property(copy, "segment") == as_ints(face));
    }
    // A bad remeshing value is refused before anything is written.
    TriMesh other = om;
    auto bad = gcfseg::openmesh::try_gcf_segment_homogenised(
        other, gcf, gcfseg::RemeshParams().with_target_edge_length(-1.0));
    CHECK(bad.status() == gcfseg::Status::InvalidArgument && !bad.message().empty());
    auto bad_fiedler = gcfseg::openmesh::try_fiedler_segment_homogenised(
        other, fiedler, gcfseg::RemeshParams().with_iterations(0));
    CHECK(bad_fiedler.status() == gcfseg::Status::InvalidArgument);
    CHECK(!OpenMesh::hasProperty<OpenMesh::FaceHandle, int>(other, "segment"));
}

void export_and_cut_curves() {
    check::section("segment_mesh and cut_curves through the adapter: the C calls' segments and curves");
    TriMesh om;
    CHECK(OpenMesh::IO::read_mesh(om, GCFSEG_TEST_DATA "/decimated-knight.off"));
    auto converted = gcfseg::openmesh::to_gcfseg(om);
    converted.mesh.fiedler_segment(params_k(3));
    const auto a = gcfseg::openmesh::triangle_arrays(om);
    gcfseg_mesh *h = nullptr;
    CHECK_EQ(gcfseg_mesh_new(a.positions.data(), a.positions.size() / 3, a.triangles.data(),
                             a.triangles.size() / 3, &h),
             GCFSEG_OK);
    gcfseg_fiedler_params c;
    gcfseg_fiedler_params_default(&c);
    c.k = 3;
    CHECK_EQ(gcfseg_fiedler_segment(h, &c), GCFSEG_OK);
    std::size_t count = 0;
    gcfseg_segment_count(h, &count);
    CHECK_EQ(converted.mesh.segment_count(), count);
    std::size_t faces = 0;
    for (std::uint32_t s = 0; s < count; ++s) {
        gcfseg_segment_mesh cs{};
        cs.struct_size = sizeof cs;
        CHECK_EQ(gcfseg_get_segment_mesh(h, s, &cs), GCFSEG_OK);
        std::vector<std::uint32_t> vertices(cs.n_vertices), ids(cs.n_faces), triangles(3 * cs.n_faces);
        cs.vertex_capacity = cs.n_vertices;
        cs.face_capacity = cs.n_faces;
        cs.vertices = vertices.data();
        cs.faces = ids.data();
        cs.triangles = triangles.data();
        CHECK_EQ(gcfseg_get_segment_mesh(h, s, &cs), GCFSEG_OK);
        TriMesh part = gcfseg::openmesh::segment_mesh(om, converted.mesh, s);
        CHECK_EQ(part.n_vertices(), vertices.size());
        CHECK_EQ(part.n_faces(), ids.size());
        bool same = true;
        for (std::size_t v = 0; v < vertices.size(); ++v)
            same = same && part.point(part.vertex_handle(int(v))) == om.point(om.vertex_handle(int(vertices[v])));
        for (std::size_t t = 0; t < ids.size(); ++t) {
            std::vector<std::uint32_t> corners;
            for (auto v : part.fv_range(part.face_handle(int(t)))) corners.push_back(std::uint32_t(v.idx()));
            same = same && corners.size() == 3 && corners[0] == triangles[3 * t] &&
                   corners[1] == triangles[3 * t + 1] && corners[2] == triangles[3 * t + 2];
        }
        CHECK(same);
        faces += part.n_faces();
        // What a user does with it: write it, read it back.
        const std::string path = "openmesh_segment_" + std::to_string(s) + "_" + std::to_string(getpid()) + ".off";
        CHECK(OpenMesh::IO::write_mesh(part, path));
        TriMesh back;
        CHECK(OpenMesh::IO::read_mesh(back, path));
        CHECK_EQ(back.n_faces(), part.n_faces());
        std::remove(path.c_str());
    }
    CHECK_EQ(faces, om.n_faces());

    const auto curves = gcfseg::openmesh::cut_curves(om, converted.mesh);
    gcfseg_boundaries cb{};
    cb.struct_size = sizeof cb;
    CHECK_EQ(gcfseg_get_boundaries(h, &cb), GCFSEG_OK);
    std::vector<std::uint32_t> points(cb.n_points), labels(2 * cb.n_curves), closed(cb.n_curves);
    std::vector<std::size_t> counts(cb.n_curves);
    cb.curve_capacity = cb.n_curves;
    cb.point_capacity = cb.n_points;
    cb.points = points.data();
    cb.labels = labels.data();
    cb.closed = closed.data();
    cb.point_counts = counts.data();
    CHECK_EQ(gcfseg_get_boundaries(h, &cb), GCFSEG_OK);
    gcfseg_mesh_free(h);
    CHECK_EQ(curves.size(), cb.n_curves);
    CHECK(!curves.empty());
    std::vector<std::uint32_t> all;
    for (std::size_t i = 0; i < curves.size(); ++i) {
        CHECK_EQ(curves[i].labels[0], labels[2 * i]);
        CHECK_EQ(curves[i].labels[1], labels[2 * i + 1]);
        CHECK_EQ(curves[i].closed, closed[i] != 0);
        for (auto v : curves[i].vertices) all.push_back(std::uint32_t(v.idx()));
    }
    CHECK(all == points);

    // Another mesh than the one segmented, and a segment that does not exist, are refused.
    TriMesh other = from_arrays<TriMesh>(meshes::box());
    CHECK(gcfseg::openmesh::try_segment_mesh(other, converted.mesh, 0).status() == gcfseg::Status::InvalidArgument);
    CHECK(gcfseg::openmesh::try_cut_curves(other, converted.mesh).status() == gcfseg::Status::InvalidArgument);
    CHECK(gcfseg::openmesh::try_segment_mesh(om, converted.mesh, 99).status() == gcfseg::Status::InvalidArgument);
}

} // namespace

int main() {
    triangle_mesh_arrays_and_labels();
    polygon_mesh();
    deleted_faces_and_options();
    errors_and_progress();
    best_effort_warnings();
    write_and_read_back();
    gcf_segment_and_distance();
    homogenised_all_in_one();
    export_and_cut_curves();
    return check::finish();
}
