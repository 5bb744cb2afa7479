// Tests of include/gcfseg.hpp on generated meshes: the wrapper gives exactly what the C API
// gives (compared with direct C calls on the same arrays), owns its handle (move semantics;
// valgrind and ASan runs of this program find no leak), reports failures with the C status
// and message both as exceptions and as Results, runs progress callables that cancel,
// throw, or call back into the busy handle, and uses handles from several threads.
#include "gcfseg.hpp"

#include "check.hpp"
#include "meshes.hpp"

#include <cmath>
#include <cstring>
#include <memory>
#include <ostream>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace gcfseg {
// For CHECK_EQ's messages (found by argument-dependent lookup).
inline std::ostream &operator<<(std::ostream &out, Status s) {
    return out << static_cast<int>(s) << " (" << status_string(s) << ")";
}
} // namespace gcfseg

namespace {

using meshes::Arrays;

/// The C API's own results on `m` with C parameters `params`, by direct C calls.
struct CResults {
    gcfseg_status status = GCFSEG_OK;
    std::string message;
    std::size_t count = 0;
    std::vector<std::uint32_t> vertex_labels, face_labels;
    std::vector<double> fiedler;
};

CResults c_segment(const Arrays &m, const gcfseg_fiedler_params &params) {
    CResults r;
    gcfseg_mesh *h = nullptr;
    r.status = gcfseg_mesh_new(m.positions.data(), m.n_vertices(), m.triangles.data(),
                               m.n_triangles(), &h);
    if (r.status == GCFSEG_OK) r.status = gcfseg_fiedler_segment(h, &params);
    if (r.status != GCFSEG_OK) {
        r.message = gcfseg::last_error_message();
        gcfseg_mesh_free(h);
        return r;
    }
    r.vertex_labels.resize(m.n_vertices());
    r.face_labels.resize(m.n_triangles());
    r.fiedler.resize(m.n_vertices());
    gcfseg_segment_count(h, &r.count);
    gcfseg_get_labels(h, GCFSEG_VERTEX, r.vertex_labels.data(), r.vertex_labels.size());
    gcfseg_get_labels(h, GCFSEG_FACE, r.face_labels.data(), r.face_labels.size());
    gcfseg_get_fiedler_vector(h, r.fiedler.data(), r.fiedler.size());
    gcfseg_mesh_free(h);
    return r;
}

gcfseg_fiedler_params c_params(std::uint32_t k) {
    gcfseg_fiedler_params p;
    gcfseg_fiedler_params_default(&p);
    p.k = k;
    return p;
}

bool same_bits(const std::vector<double> &a, const std::vector<double> &b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

gcfseg::FiedlerParams params_k(std::uint32_t k) {
    gcfseg::FiedlerParams p;
    p.k = k;
    return p;
}

/// The status and message a throwing call raised (Ok if it did not throw).
template <class F>
std::pair<gcfseg::Status, std::string> error_of(F &&call) {
    try {
        call();
    } catch (const gcfseg::Error &e) {
        return {e.status(), e.message()};
    }
    return {gcfseg::Status::Ok, ""};
}


// -------------------------------------------------------------------------------------------

void versions_and_defaults() {
    check::section("versions and defaults");
    CHECK_EQ(gcfseg::abi_version(), static_cast<std::uint32_t>(GCFSEG_ABI_VERSION));
    CHECK_EQ(gcfseg::version(), std::to_string(GCFSEG_VERSION_MAJOR) + "." +
                                    std::to_string(GCFSEG_VERSION_MINOR) + "." +
                                    std::to_string(GCFSEG_VERSION_PATCH));
    // FiedlerParams' written-out defaults are the library's.
    const gcfseg_fiedler_params c = c_params(3);
    gcfseg_fiedler_params lib;
    gcfseg_fiedler_params_default(&lib);
    const gcfseg::FiedlerParams cpp;
    CHECK_EQ(cpp.k, lib.k);
    CHECK_EQ(static_cast<std::uint32_t>(cpp.weights), lib.weights);
    CHECK_EQ(cpp.window, lib.window);
    CHECK(cpp.thresholds.empty() && lib.n_thresholds == 0 && lib.thresholds == nullptr);
    CHECK_EQ(cpp.split_connected, lib.split_connected != 0);
    CHECK_EQ(static_cast<std::uint32_t>(cpp.filter), lib.filter);
    (void)c;
    CHECK_EQ(std::string(gcfseg::status_string(gcfseg::Status::InvalidMesh)), "invalid mesh");
}

void results_equal_the_c_api() {
    check::section("results equal the C API's on the same arrays");
    for (const Arrays &m : {meshes::box(), meshes::dumbbell()}) {
        for (std::uint32_t k : {2u, 3u}) {
            const CResults c = c_segment(m, c_params(k));
            gcfseg::Mesh mesh(m.positions, m.triangles);
            CHECK_EQ(mesh.n_vertices(), m.n_vertices());
            CHECK_EQ(mesh.n_faces(), m.n_triangles());
            mesh.fiedler_segment(params_k(k));
            CHECK_EQ(mesh.segment_count(), c.count);
            CHECK(mesh.vertex_labels() == c.vertex_labels);
            CHECK(mesh.face_labels() == c.face_labels);
            CHECK(mesh.labels(gcfseg::Element::Face) == c.face_labels);
            CHECK(same_bits(mesh.fiedler_vector(), c.fiedler));
        }
    }
    // Float positions go through gcfseg_mesh_new_float: the same as doubles holding them.
    Arrays m = meshes::dumbbell();
    std::vector<float> f(m.positions.begin(), m.positions.end());
    for (std::size_t i = 0; i < f.size(); i++) m.positions[i] = f[i];
    gcfseg::Mesh from_float(f, m.triangles);
    from_float.fiedler_segment();
    CHECK(from_float.face_labels() == c_segment(m, c_params(3)).face_labels);
}

void info_and_profile() {
    check::section("info, profile, refine");
    const Arrays m = meshes::dumbbell();
    gcfseg::Mesh mesh(m.positions.data(), m.n_vertices(), m.triangles.data(), m.n_triangles());
    const gcfseg::MeshInfo info = mesh.info();
    gcfseg_mesh_stats s{};
    s.struct_size = sizeof s;
    gcfseg_mesh_info(mesh.handle(), &s);
    CHECK_EQ(info.n_vertices, s.n_vertices);
    CHECK_EQ(info.n_faces, s.n_faces);
    CHECK_EQ(info.n_edges, s.n_edges);
    CHECK_EQ(info.n_components, static_cast<std::size_t>(1));
    CHECK_EQ(info.n_boundary_edges, static_cast<std::size_t>(0));
    CHECK_EQ(info.surface_area, s.surface_area);
    CHECK_EQ(info.bbox_diagonal, s.bbox_diagonal);

    mesh.fiedler_segment(params_k(3));
    CHECK_EQ(mesh.fiedler_component_count(), static_cast<std::size_t>(1));
    const gcfseg::FiedlerProfile p = mesh.fiedler_profile(0);
    // The same profile by the C two-call pattern.
    gcfseg_fiedler_profile c{};
    c.struct_size = sizeof c;
    CHECK_EQ(gcfseg_get_fiedler_profile(mesh.handle(), 0, &c), GCFSEG_OK);
    std::vector<std::uint32_t> vertices(c.n_vertices), cuts(c.n_cuts);
    std::vector<double> sorted(c.n_vertices), diff(c.n_vertices), filtered(c.n_vertices),
        thresholds(c.n_cuts);
    c.capacity = c.n_vertices;
    c.cut_capacity = c.n_cuts;
    c.vertices = vertices.data();
    c.sorted = sorted.data();
    c.second_diff = diff.data();
    c.filtered = filtered.data();
    c.cut_positions = cuts.data();
    c.thresholds = thresholds.data();
    CHECK_EQ(gcfseg_get_fiedler_profile(mesh.handle(), 0, &c), GCFSEG_OK);
    CHECK_EQ(p.vertices.size(), m.n_vertices());
    CHECK(p.vertices == vertices);
    CHECK(same_bits(p.sorted, sorted));
    CHECK(same_bits(p.second_diff, diff));
    CHECK(same_bits(p.filtered, filtered));
    CHECK(p.cut_positions == cuts);
    CHECK(same_bits(p.thresholds, thresholds));
    CHECK_EQ(p.cut_positions.size(), static_cast<std::size_t>(2));
    CHECK_EQ(p.window, c.window);
    CHECK_EQ(p.lambda2, c.lambda2);
    CHECK(p.lambda2 > 0);
    CHECK_EQ(p.multiplicity, c.multiplicity);

    // The interactive mode: the profile's own thresholds give the same labels.
    gcfseg::FiedlerParams again;
    again.thresholds = p.thresholds;
    const auto labels = mesh.face_labels();
    mesh.fiedler_segment(again);
    CHECK(mesh.face_labels() == labels);

    // Refinement: compared with the C call on a second handle.
    mesh.fiedler_refine(0, params_k(2));
    gcfseg_mesh *h = nullptr;
    gcfseg_mesh_new(m.positions.data(), m.n_vertices(), m.triangles.data(), m.n_triangles(), &h);
    gcfseg_fiedler_params cp = c_params(3);
    gcfseg_fiedler_segment(h, &cp);
    cp.k = 2;
    CHECK_EQ(gcfseg_fiedler_refine(h, 0, &cp), GCFSEG_OK);
    std::vector<std::uint32_t> refined(m.n_triangles());
    gcfseg_get_labels(h, GCFSEG_FACE, refined.data(), refined.size());
    gcfseg_mesh_free(h);
    CHECK(mesh.face_labels() == refined);
    CHECK_EQ(mesh.segment_count(), static_cast<std::size_t>(4));
}

void peaks_parts_curves_quality_geometry() {
    check::section("fiedler_peaks, segment_mesh, boundaries, compare_segmentations, geometry: the C calls' results");
    const Arrays m = meshes::dumbbell();
    gcfseg::Mesh mesh(m.positions, m.triangles);
    mesh.fiedler_segment(params_k(3));
    gcfseg_mesh *h = nullptr;
    gcfseg_mesh_new(m.positions.data(), m.n_vertices(), m.triangles.data(), m.n_triangles(), &h);
    gcfseg_fiedler_params cp = c_params(3);
    CHECK_EQ(gcfseg_fiedler_segment(h, &cp), GCFSEG_OK);

    // The automatic k's evidence.
    const gcfseg::FiedlerPeaks peaks = mesh.fiedler_peaks(0);
    gcfseg_fiedler_peaks cpk{};
    cpk.struct_size = sizeof cpk;
    CHECK_EQ(gcfseg_get_fiedler_peaks(h, 0, &cpk), GCFSEG_OK);
    std::vector<std::uint32_t> positions(cpk.n_peaks);
    std::vector<double> prominences(cpk.n_peaks);
    cpk.capacity = cpk.n_peaks;
    cpk.positions = positions.data();
    cpk.prominences = prominences.data();
    CHECK_EQ(gcfseg_get_fiedler_peaks(h, 0, &cpk), GCFSEG_OK);
    CHECK(peaks.positions == positions);
    CHECK(same_bits(peaks.prominences, prominences));
    CHECK_EQ(peaks.automatic_k, cpk.automatic_k);
    CHECK_EQ(peaks.automatic_k, 0u); // k = 3 given: no automatic count
    CHECK_EQ(peaks.peak_rule_k, cpk.peak_rule_k);
    CHECK(peaks.peak_rule_k >= 1);
    CHECK_EQ(peaks.level, cpk.level);
    CHECK(!peaks.positions.empty());

    // Each segment as a mesh: its faces are those labelled with it.
    const auto labels = mesh.face_labels();
    std::size_t faces = 0;
    for (std::uint32_t s = 0; s < mesh.segment_count(); ++s) {
        const gcfseg::SegmentMesh part = mesh.segment_mesh(s);
        gcfseg_segment_mesh c{};
        c.struct_size = sizeof c;
        CHECK_EQ(gcfseg_get_segment_mesh(h, s, &c), GCFSEG_OK);
        CHECK_EQ(part.vertices.size(), c.n_vertices);
        CHECK_EQ(part.faces.size(), c.n_faces);
        CHECK_EQ(part.triangles.size(), 3 * c.n_faces);
        for (std::uint32_t f : part.faces) CHECK_EQ(labels[f], s);
        for (std::size_t t = 0; t < part.faces.size(); ++t)
            for (int i = 0; i < 3; ++i)
                CHECK_EQ(part.vertices[part.triangles[3 * t + i]], m.triangles[3 * part.faces[t] + i]);
        faces += part.faces.size();
    }
    CHECK_EQ(faces, m.n_triangles());
    CHECK_EQ(mesh.try_segment_mesh(99).status(), gcfseg::Status::InvalidArgument);

    // The cut curves: two necks cut, two closed loops, as the C call gives them.
    const std::vector<gcfseg::Boundary> curves = mesh.boundaries();
    gcfseg_boundaries cb{};
    cb.struct_size = sizeof cb;
    CHECK_EQ(gcfseg_get_boundaries(h, &cb), GCFSEG_OK);
    CHECK_EQ(curves.size(), cb.n_curves);
    CHECK_EQ(curves.size(), static_cast<std::size_t>(2));
    std::vector<std::uint32_t> points(cb.n_points), curve_labels(2 * cb.n_curves), closed(cb.n_curves);
    std::vector<std::size_t> counts(cb.n_curves);
    cb.curve_capacity = cb.n_curves;
    cb.point_capacity = cb.n_points;
    cb.points = points.data();
    cb.labels = curve_labels.data();
    cb.closed = closed.data();
    cb.point_counts = counts.data();
    CHECK_EQ(gcfseg_get_boundaries(h, &cb), GCFSEG_OK);
    std::vector<std::uint32_t> all;
    for (std::size_t i = 0; i < curves.size(); ++i) {
        CHECK(curves[i].closed);
        CHECK_EQ(curves[i].labels[0], curve_labels[2 * i]);
        CHECK_EQ(curves[i].labels[1], curve_labels[2 * i + 1]);
        CHECK_EQ(curves[i].points.size(), counts[i]);
        all.insert(all.end(), curves[i].points.begin(), curves[i].points.end());
    }
    CHECK(all == points);

    // Quality: a labeling against itself is perfect; against one segment it is not.
    const gcfseg::Quality same = mesh.compare_segmentations(labels, labels);
    CHECK_EQ(same.rand_index_error, 0.0);
    CHECK_EQ(same.n_segments_a, static_cast<std::size_t>(3));
    const std::vector<std::uint32_t> one(m.n_triangles(), 0);
    const gcfseg::Quality q = mesh.compare_segmentations(labels, one);
    gcfseg_quality cq{};
    cq.struct_size = sizeof cq;
    CHECK_EQ(gcfseg_compare_segmentations(h, labels.data(), one.data(), one.size(), &cq), GCFSEG_OK);
    CHECK_EQ(q.rand_index_error, cq.rand_index_error);
    CHECK_EQ(q.hamming_distance, cq.hamming_distance);
    CHECK_EQ(q.gce, cq.gce);
    CHECK(q.rand_index_error > 0);
    CHECK_EQ(mesh.try_compare_segmentations(labels, {}).status(), gcfseg::Status::InvalidArgument);
    gcfseg_mesh_free(h);

    // Geometry: the caller's arrays back; a remesh's are new.
    const gcfseg::Geometry g = mesh.geometry();
    CHECK(same_bits(g.positions, m.positions));
    CHECK(g.triangles == m.triangles);
    const gcfseg::Mesh remeshed = mesh.isotropic_remesh(gcfseg::RemeshParams().with_iterations(3));
    const gcfseg::Geometry r = remeshed.geometry();
    CHECK_EQ(r.positions.size(), 3 * remeshed.n_vertices());
    CHECK_EQ(r.triangles.size(), 3 * remeshed.n_faces());
}

void move_semantics() {
    check::section("move semantics");
    static_assert(!std::is_copy_constructible<gcfseg::Mesh>::value, "move-only");
    static_assert(!std::is_copy_assignable<gcfseg::Mesh>::value, "move-only");
    static_assert(std::is_nothrow_move_constructible<gcfseg::Mesh>::value, "noexcept move");
    static_assert(std::is_nothrow_move_assignable<gcfseg::Mesh>::value, "noexcept move");
    const Arrays box = meshes::box(), bell = meshes::dumbbell();

    gcfseg::Mesh a(box.positions, box.triangles);
    gcfseg_mesh *handle = a.handle();
    gcfseg::Mesh b(std::move(a));
    CHECK(!a.valid());
    CHECK(b.valid() && b.handle() == handle);
    CHECK_EQ(b.n_faces(), box.n_triangles());
    // A moved-from Mesh holds NULL: calls fail with the C API's NullPointer, not a crash.
    CHECK_EQ(error_of([&] { a.fiedler_segment(); }).first, gcfseg::Status::NullPointer);
    CHECK_EQ(a.try_face_labels().status(), gcfseg::Status::NullPointer);

    // Move assignment frees the target's handle (valgrind: no leak) and takes the source's.
    gcfseg::Mesh c(bell.positions, bell.triangles);
    c = std::move(b);
    CHECK(c.handle() == handle && !b.valid());
    CHECK_EQ(c.n_vertices(), box.n_vertices());
    c.fiedler_segment(params_k(2));
    CHECK_EQ(c.segment_count(), static_cast<std::size_t>(2));
    // Self-move leaves it as it was.
    gcfseg::Mesh &alias = c;
    c = std::move(alias);
    CHECK(c.handle() == handle);
    // Assigning into a moved-from Mesh revives it.
    a = gcfseg::Mesh(bell.positions, bell.triangles);
    CHECK(a.valid() && a.n_vertices() == bell.n_vertices());

    // In a growing vector (moves on reallocation), results stay with their handle.
    std::vector<gcfseg::Mesh> many;
    for (int i = 0; i < 9; i++) {
        many.emplace_back(box.positions, box.triangles);
        many.back().fiedler_segment(params_k(1 + i % 2));
    }
    for (int i = 0; i < 9; i++)
        CHECK_EQ(many[i].segment_count(), static_cast<std::size_t>(1 + i % 2));

    // The progress callable moves with the Mesh (the C library holds its address).
    int calls = 0;
    gcfseg::Mesh d(box.positions, box.triangles);
    d.set_progress([&calls](float, const char *) { ++calls; return true; });
    gcfseg::Mesh e(std::move(d));
    e.fiedler_segment();
    CHECK(calls > 0);
    // Result<Mesh> moves out too.
    gcfseg::Result<gcfseg::Mesh> r = gcfseg::Mesh::create(box.positions, box.triangles);
    gcfseg::Mesh f = std::move(r).value();
    CHECK(f.valid());
}

void errors_as_exceptions() {
    check::section("errors as gcfseg::Error: the C status and message");
    Arrays bad = meshes::box();
    bad.triangles[3 * 17 + 1] = 900; // triangle 17 references vertex 900 of 12
    // The C API's own message for the same input.
    gcfseg_mesh *h = nullptr;
    CHECK_EQ(gcfseg_mesh_new(bad.positions.data(), bad.n_vertices(), bad.triangles.data(),
                             bad.n_triangles(), &h),
             GCFSEG_INVALID_MESH);
    const std::string c_message = gcfseg::last_error_message();
    CHECK(c_message.find("triangle 17") != std::string::npos);
    try {
        gcfseg::Mesh mesh(bad.positions, bad.triangles);
        CHECK(!"no exception");
    } catch (const gcfseg::Error &e) {
        CHECK_EQ(e.status(), gcfseg::Status::InvalidMesh);
        CHECK_EQ(e.message(), c_message);
        CHECK_EQ(std::string(e.what()), "gcfseg: invalid mesh: " + c_message);
    }
    // Caught as std::runtime_error too.
    try {
        gcfseg::Mesh mesh(bad.positions, bad.triangles);
    } catch (const std::runtime_error &e) {
        CHECK(std::string(e.what()).find("triangle 17") != std::string::npos);
    }

    const Arrays box = meshes::box();
    gcfseg::Mesh mesh(box.positions, box.triangles);
    auto e = error_of([&] { mesh.face_labels(); });
    CHECK_EQ(e.first, gcfseg::Status::NotReady);
    CHECK(!e.second.empty());
    gcfseg::FiedlerParams bad_window = params_k(3); // (k above the mesh's: best effort)
    bad_window.window = -1.0;
    e = error_of([&] { mesh.fiedler_segment(bad_window); });
    CHECK_EQ(e.first, gcfseg::Status::InvalidArgument);
    CHECK(e.second.find("window") != std::string::npos);
    gcfseg::FiedlerParams p;
    p.window = 1.5;
    CHECK_EQ(error_of([&] { mesh.fiedler_segment(p); }).first, gcfseg::Status::InvalidArgument);
    p = gcfseg::FiedlerParams();
    p.thresholds = {0.5, 0.1};
    CHECK_EQ(error_of([&] { mesh.fiedler_segment(p); }).first, gcfseg::Status::InvalidArgument);
    p = gcfseg::FiedlerParams();
    p.weights = gcfseg::Weights::Gcf; // no GCF metric on the handle yet (test_gcf.cpp: after one)
    CHECK_EQ(error_of([&] { mesh.fiedler_segment(p); }).first, gcfseg::Status::NotReady);
    p.weights = static_cast<gcfseg::Weights>(77);
    CHECK_EQ(error_of([&] { mesh.fiedler_segment(p); }).first, gcfseg::Status::InvalidArgument);
    CHECK_EQ(error_of([&] { mesh.fiedler_profile(0); }).first, gcfseg::Status::NotReady);

    mesh.fiedler_segment(params_k(2));
    CHECK_EQ(error_of([&] { mesh.fiedler_profile(5); }).first, gcfseg::Status::InvalidArgument);
    CHECK_EQ(error_of([&] { mesh.fiedler_refine(9, params_k(2)); }).first,
             gcfseg::Status::InvalidArgument);
    // A failed call keeps the earlier results.
    CHECK_EQ(mesh.segment_count(), static_cast<std::size_t>(2));

    const Arrays bell = meshes::dumbbell();
    gcfseg::Mesh big(bell.positions, bell.triangles);
    big.set_memory_limit(1000);
    e = error_of([&] { big.fiedler_segment(); });
    CHECK_EQ(e.first, gcfseg::Status::TooLarge);
    big.set_memory_limit(0); // back to the default
    big.fiedler_segment();
    CHECK_EQ(big.segment_count(), static_cast<std::size_t>(3));

    // The wrapper's own check of flat arrays.
    std::vector<double> short_positions(box.positions.begin(), box.positions.end() - 1);
    e = error_of([&] { gcfseg::Mesh m(short_positions, box.triangles); });
    CHECK_EQ(e.first, gcfseg::Status::InvalidMesh);
    CHECK(e.second.find("multiples of 3") != std::string::npos);
    std::vector<double> no_positions;
    std::vector<std::uint32_t> no_triangles;
    CHECK_EQ(error_of([&] { gcfseg::Mesh m(no_positions, no_triangles); }).first,
             gcfseg::Status::InvalidMesh);
}

void errors_as_results() {
    check::section("the non-throwing forms");
    Arrays bad = meshes::box();
    bad.positions[4] = std::nan("");
    gcfseg::Result<gcfseg::Mesh> r = gcfseg::Mesh::create(bad.positions, bad.triangles);
    CHECK(!r);
    CHECK_EQ(r.status(), gcfseg::Status::InvalidMesh);
    CHECK(r.message().find("vertex 1") != std::string::npos);
    // value() of a failure throws the same error.
    CHECK_EQ(error_of([&] { (void)r.value(); }).first, gcfseg::Status::InvalidMesh);

    const Arrays box = meshes::box();
    auto created = gcfseg::Mesh::create(box.positions, box.triangles);
    CHECK(created.ok() && created.status() == gcfseg::Status::Ok && created.message().empty());
    gcfseg::Mesh &mesh = *created;
    auto labels = mesh.try_face_labels();
    CHECK_EQ(labels.status(), gcfseg::Status::NotReady);
    gcfseg::FiedlerParams bad_window = params_k(3); // (k above the mesh's: best effort)
    bad_window.window = -1.0;
    gcfseg::Result<void> done = mesh.try_fiedler_segment(bad_window);
    CHECK_EQ(done.status(), gcfseg::Status::InvalidArgument);
    CHECK(!done.message().empty());
    CHECK(mesh.try_fiedler_segment(params_k(2)).ok());
    auto count = mesh.try_segment_count();
    CHECK(count && *count == 2);
    labels = mesh.try_face_labels();
    CHECK(labels.ok() && labels->size() == box.n_triangles());
    CHECK(mesh.try_set_memory_limit(0).ok());
    CHECK(mesh.try_info().value().n_faces == box.n_triangles());
}

/// The warnings of `h`'s last segmentation, by direct C calls.
std::vector<std::string> c_warnings(gcfseg_mesh *h) {
    std::size_t n = 0;
    gcfseg_warning_count(h, &n);
    std::vector<std::string> out;
    for (std::size_t i = 0; i < n; ++i) {
        std::string w(gcfseg_get_warning(h, i, nullptr, 0), '\0');
        gcfseg_get_warning(h, i, &w[0], w.size() + 1);
        out.push_back(w);
    }
    return out;
}

void best_effort_warnings() {
    check::section("best effort: a k too large is clamped, with warnings()");
    const Arrays bell = meshes::dumbbell();
    gcfseg::Mesh mesh(bell.positions, bell.triangles);
    CHECK(mesh.warnings().empty()); // before any segmentation
    mesh.fiedler_segment(params_k(3));
    CHECK(mesh.warnings().empty());
    gcfseg::Result<void> done = mesh.try_fiedler_segment(params_k(100000));
    CHECK(done.ok());
    const std::size_t count = mesh.segment_count();
    CHECK(count >= 2 && count < 100000);
    std::vector<std::string> said = mesh.warnings();
    CHECK_EQ(said.size(), static_cast<std::size_t>(1));
    if (!said.empty()) {
        CHECK(said[0].find("k = 100000 is more than the mesh allows") == 0);
        const std::string tail = "segmented with k = " + std::to_string(count);
        CHECK(said[0].size() > tail.size() &&
              said[0].compare(said[0].size() - tail.size(), tail.size(), tail) == 0);
    }
    auto tried = mesh.try_warnings();
    CHECK(tried.ok() && *tried == said);
    // The same text as the C API's on the same mesh and parameters.
    gcfseg_mesh *h = nullptr;
    gcfseg_mesh_new(bell.positions.data(), bell.n_vertices(), bell.triangles.data(),
                    bell.n_triangles(), &h);
    gcfseg_fiedler_params c = c_params(100000);
    CHECK_EQ(gcfseg_fiedler_segment(h, &c), GCFSEG_OK);
    CHECK(c_warnings(h) == said);
    gcfseg_mesh_free(h);

    // A refinement: its own warning, prefixed by the segment.
    mesh.fiedler_segment(params_k(2));
    mesh.fiedler_refine(0, params_k(100000));
    said = mesh.warnings();
    CHECK(said.size() == 1 && said[0].find("refining segment 0: k = 100000") == 0);
    // A failed call clears them; a later call that does as asked leaves none.
    gcfseg::FiedlerParams bad_window = params_k(3);
    bad_window.window = -1.0;
    CHECK_EQ(mesh.try_fiedler_segment(bad_window).status(), gcfseg::Status::InvalidArgument);
    CHECK(mesh.warnings().empty());
    mesh.fiedler_segment(params_k(100000));
    CHECK(!mesh.warnings().empty());
    mesh.fiedler_segment(params_k(2));
    CHECK(mesh.warnings().empty());
    // A moved-from Mesh has no handle: NullPointer, not a crash.
    gcfseg::Mesh moved = std::move(mesh);
    CHECK_EQ(mesh.try_warnings().status(), gcfseg::Status::NullPointer);
    CHECK(moved.warnings().empty());
}

void progress_and_cancel() {
    check::section("progress callables: report, cancel, busy");
    // The library caches a mesh's spectrum per weights: only the first segmentation with
    // given weights solves (and reports much); later ones report "profile" and "labels".
    const Arrays bell = meshes::dumbbell();

    // Reports: fractions in [0, 1], non-decreasing, with a stage name.
    gcfseg::Mesh fresh(bell.positions, bell.triangles);
    std::vector<float> fractions;
    std::vector<std::string> stages;
    fresh.set_progress([&](float f, const char *stage) {
        fractions.push_back(f);
        stages.push_back(stage);
        return true;
    });
    fresh.fiedler_segment(params_k(3));
    const auto k3_labels = fresh.face_labels();
    CHECK(fractions.size() >= 5);
    bool ordered = true;
    for (std::size_t i = 0; i < fractions.size(); i++)
        ordered = ordered && fractions[i] >= 0 && fractions[i] <= 1 &&
                  (i == 0 || fractions[i] >= fractions[i - 1]) && !stages[i].empty();
    CHECK(ordered);

    // Cancel at the third report: Cancelled, earlier results kept, handle usable.
    gcfseg::Mesh mesh(bell.positions, bell.triangles);
    gcfseg::FiedlerParams cotangent = params_k(2);
    cotangent.weights = gcfseg::Weights::Cotangent;
    mesh.fiedler_segment(cotangent);
    const auto cotangent_labels = mesh.face_labels();
    int calls = 0;
    mesh.set_progress([&calls](float, const char *) { return ++calls < 3; });
    auto e = error_of([&] { mesh.fiedler_segment(params_k(3)); });
    CHECK_EQ(e.first, gcfseg::Status::Cancelled);
    CHECK_EQ(calls, 3);
    CHECK(mesh.face_labels() == cotangent_labels);
    CHECK_EQ(mesh.try_fiedler_segment(params_k(3)).status(), gcfseg::Status::Cancelled);
    mesh.clear_progress();
    mesh.fiedler_segment(params_k(3));
    CHECK(mesh.face_labels() == k3_labels);

    // Any callable: a function pointer, a functor, a lambda that owns a unique_ptr.
    mesh.set_progress(+[](float, const char *) { return false; });
    CHECK_EQ(mesh.try_fiedler_segment().status(), gcfseg::Status::Cancelled);
    struct Counter {
        int *n;
        bool operator()(float, const char *) const { return ++*n > 0; }
    };
    int counted = 0;
    mesh.set_progress(Counter{&counted});
    mesh.fiedler_segment();
    CHECK(counted > 0);
    auto owned = std::make_unique<int>(0);
    int *seen = owned.get();
    mesh.set_progress([p = std::move(owned)](float, const char *) { return ++*p > 0; });
    mesh.fiedler_segment();
    CHECK(*seen > 0);

    // From inside the callback the handle is busy: set_progress is refused and the running
    // callable is not replaced (it is still the one being run).
    gcfseg::Status inner = gcfseg::Status::Ok;
    gcfseg::Status inner_count = gcfseg::Status::Ok;
    int runs = 0;
    mesh.set_progress([&](float, const char *) {
        ++runs;
        if (runs == 1) {
            inner = mesh.try_set_progress([](float, const char *) { return false; }).status();
            inner_count = mesh.try_segment_count().status();
        }
        return true;
    });
    mesh.fiedler_segment(params_k(3));
    CHECK_EQ(inner, gcfseg::Status::Busy);
    CHECK_EQ(inner_count, gcfseg::Status::Busy);
    CHECK(runs > 1);
    CHECK(mesh.face_labels() == k3_labels);
}

struct CustomStop {
    int at;
};

void callable_that_throws() {
    check::section("a callable that throws: rethrown after the C call, handle usable");
    const Arrays bell = meshes::dumbbell();
    gcfseg::Mesh mesh(bell.positions, bell.triangles);
    int calls = 0;
    mesh.set_progress([&calls](float, const char *stage) -> bool {
        if (++calls == 2) throw std::runtime_error(std::string("stop at ") + stage);
        return true;
    });
    bool caught = false;
    try {
        mesh.fiedler_segment();
    } catch (const gcfseg::Error &) {
        CHECK(!"the callable's exception, not a gcfseg::Error");
    } catch (const std::runtime_error &e) {
        caught = std::string(e.what()).rfind("stop at ", 0) == 0;
    }
    CHECK(caught);
    CHECK_EQ(calls, 2); // cancelled right after the throw
    CHECK_EQ(mesh.try_face_labels().status(), gcfseg::Status::NotReady);

    // Not a std::exception, from a try_ form: still the caller's exception, rethrown.
    calls = 0;
    mesh.set_progress([&calls](float, const char *) -> bool {
        if (++calls == 1) throw CustomStop{7};
        return true;
    });
    int at = 0;
    try {
        (void)mesh.try_fiedler_segment();
    } catch (const CustomStop &s) {
        at = s.at;
    }
    CHECK_EQ(at, 7);
    // Thrown once: the next call runs (the callable no longer throws) and succeeds.
    mesh.fiedler_segment(params_k(2));
    CHECK_EQ(mesh.segment_count(), static_cast<std::size_t>(2));
}

void threads() {
    check::section("threads: two handles at once; a busy handle from another thread");
    const Arrays bell = meshes::dumbbell();
    const CResults c = c_segment(bell, c_params(3));
    std::vector<std::uint32_t> a, b;
    const auto run = [&bell](std::vector<std::uint32_t> &out) {
        gcfseg::Mesh m(bell.positions, bell.triangles);
        m.fiedler_segment(params_k(3));
        out = m.face_labels();
    };
    std::thread t1(run, std::ref(a)), t2(run, std::ref(b));
    t1.join();
    t2.join();
    CHECK(a == c.face_labels);
    CHECK(b == c.face_labels);

    // While a call runs (here: inside its progress callable), another thread gets Busy at once.
    gcfseg::Mesh mesh(bell.positions, bell.triangles);
    gcfseg::Status other = gcfseg::Status::Ok;
    int asked = 0;
    mesh.set_progress([&](float, const char *) {
        if (asked++ == 0) {
            std::thread t([&] { other = mesh.try_segment_count().status(); });
            t.join();
        }
        return true;
    });
    mesh.fiedler_segment(params_k(3));
    CHECK_EQ(other, gcfseg::Status::Busy);
    CHECK(mesh.face_labels() == c.face_labels);
}

} // namespace

int main() {
    versions_and_defaults();
    results_equal_the_c_api();
    info_and_profile();
    peaks_parts_curves_quality_geometry();
    move_semantics();
    errors_as_exceptions();
    errors_as_results();
    best_effort_warnings();
    progress_and_cancel();
    callable_that_throws();
    threads();
    return check::finish();
}
