// Tests of the GCF part of include/gcfseg.hpp: GcfParams holds the C defaults and converts
// field for field; compute_gcf_metric, gcf_segment, gcf_distance and Fiedler with GCF weights
// give exactly what direct C calls give on the same arrays (bit-identical labels and
// distances, on the 502-vertex knight with few flow steps so that the program takes seconds);
// GCF weights before a metric are NotReady; bad parameters are InvalidArgument with the C
// message, as gcfseg::Error and as Results; progress callables report, cancel and throw
// through the GCF calls; RemeshParams, isotropic_remesh and both homogenised segmentations
// against the C calls. Valgrind and ASan runs of this program find no leak.
#include "gcfseg.hpp"

#include "check.hpp"
#include "meshes.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <ostream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#ifndef GCFSEG_TEST_DATA
#error "GCFSEG_TEST_DATA (the tests/data directory) must be defined"
#endif

namespace gcfseg {
inline std::ostream &operator<<(std::ostream &out, Status s) {
    return out << static_cast<int>(s) << " (" << status_string(s) << ")";
}
} // namespace gcfseg

namespace {

using meshes::Arrays;

const Arrays &knight() {
    static const Arrays m = meshes::read_off(GCFSEG_TEST_DATA "/decimated-knight.off");
    return m;
}

/// C parameters: the C defaults, then the fields the tests vary.
gcfseg_gcf_params c_gcf(std::uint32_t k, std::uint32_t mode, std::uint32_t landmarks,
                        std::uint32_t iterations) {
    gcfseg_gcf_params p;
    gcfseg_gcf_params_default(&p);
    p.k = k;
    p.mode = mode;
    p.landmarks = landmarks;
    p.iterations = iterations;
    return p;
}
/// The same through the C++ struct.
gcfseg::GcfParams cpp_gcf(std::uint32_t k, gcfseg::MetricMode mode, std::uint32_t landmarks,
                          std::uint32_t iterations) {
    return gcfseg::GcfParams().with_k(k).with_mode(mode).with_landmarks(landmarks).with_iterations(
        iterations);
}

/// The fast setting used throughout: 16 landmarks, 10 flow steps.
gcfseg_gcf_params c_fast(std::uint32_t k = 4) { return c_gcf(k, GCFSEG_MODE_LANDMARK, 16, 10); }
gcfseg::GcfParams fast(std::uint32_t k = 4) { return cpp_gcf(k, gcfseg::MetricMode::Landmark, 16, 10); }

struct CResults {
    gcfseg_status status = GCFSEG_OK;
    std::string message;
    std::size_t count = 0;
    std::vector<std::uint32_t> vertex_labels, face_labels;
    std::vector<double> fiedler;
};

gcfseg_mesh *c_mesh(const Arrays &m) {
    gcfseg_mesh *h = nullptr;
    gcfseg_mesh_new(m.positions.data(), m.n_vertices(), m.triangles.data(), m.n_triangles(), &h);
    return h;
}

void read_results(gcfseg_mesh *h, const Arrays &m, CResults &r, bool fiedler) {
    r.vertex_labels.resize(m.n_vertices());
    r.face_labels.resize(m.n_triangles());
    gcfseg_segment_count(h, &r.count);
    gcfseg_get_labels(h, GCFSEG_VERTEX, r.vertex_labels.data(), r.vertex_labels.size());
    gcfseg_get_labels(h, GCFSEG_FACE, r.face_labels.data(), r.face_labels.size());
    if (fiedler) {
        r.fiedler.resize(m.n_vertices());
        gcfseg_get_fiedler_vector(h, r.fiedler.data(), r.fiedler.size());
    }
}

/// gcfseg_gcf_segment by direct C calls.
CResults c_gcf_segment(const Arrays &m, const gcfseg_gcf_params &params) {
    CResults r;
    gcfseg_mesh *h = c_mesh(m);
    r.status = h ? gcfseg_gcf_segment(h, &params) : GCFSEG_INVALID_MESH;
    if (r.status != GCFSEG_OK) r.message = gcfseg::last_error_message();
    else read_results(h, m, r, false);
    gcfseg_mesh_free(h);
    return r;
}

/// gcfseg_compute_gcf_metric, then gcfseg_fiedler_segment with GCF weights, by C calls.
CResults c_metric_then_fiedler(const Arrays &m, const gcfseg_gcf_params &gcf, std::uint32_t k) {
    CResults r;
    gcfseg_mesh *h = c_mesh(m);
    r.status = gcfseg_compute_gcf_metric(h, &gcf);
    gcfseg_fiedler_params fp;
    gcfseg_fiedler_params_default(&fp);
    fp.k = k;
    fp.weights = GCFSEG_WEIGHTS_GCF;
    if (r.status == GCFSEG_OK) r.status = gcfseg_fiedler_segment(h, &fp);
    if (r.status != GCFSEG_OK) r.message = gcfseg::last_error_message();
    else read_results(h, m, r, true);
    gcfseg_mesh_free(h);
    return r;
}

std::vector<double> c_distance(const Arrays &m, std::uint32_t source, const gcfseg_gcf_params &p) {
    std::vector<double> out(m.n_vertices());
    gcfseg_mesh *h = c_mesh(m);
    if (gcfseg_gcf_distance(h, source, &p, out.data(), out.size()) != GCFSEG_OK) out.clear();
    gcfseg_mesh_free(h);
    return out;
}

bool same_bits(const std::vector<double> &a, const std::vector<double> &b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

template <class F>
std::pair<gcfseg::Status, std::string> error_of(F &&call) {
    try {
        call();
    } catch (const gcfseg::Error &e) {
        return {e.status(), e.message()};
    }
    return {gcfseg::Status::Ok, ""};
}

bool same_c_params(const gcfseg_gcf_params &a, const gcfseg_gcf_params &b) {
    // Field by field (not memcmp: padding bytes are unspecified).
    return a.struct_size == b.struct_size && a.k == b.k && a.initial_metric == b.initial_metric &&
           a.mode == b.mode && a.landmarks == b.landmarks && a.iterations == b.iterations &&
           a.threads == b.threads && a.dims == b.dims && a.restarts == b.restarts &&
           a.split_connected == b.split_connected && a.time_step == b.time_step &&
           a.tolerance == b.tolerance && a.feature_weight == b.feature_weight &&
           a.sigma == b.sigma && a.seed == b.seed;
}

// -------------------------------------------------------------------------------------------

void params_and_defaults() {
    check::section("GcfParams: the C defaults, conversions, the builder");
    gcfseg_gcf_params lib;
    gcfseg_gcf_params_default(&lib);
    CHECK_EQ(lib.struct_size, sizeof(gcfseg_gcf_params));
    const gcfseg::GcfParams cpp;
    CHECK_EQ(cpp.k, lib.k);
    CHECK_EQ(cpp.k, 0u); // the automatic count
    CHECK(cpp.initial_metric == gcfseg::InitialMetric::Heat);
    CHECK_EQ(static_cast<std::uint32_t>(cpp.initial_metric), lib.initial_metric);
    CHECK(cpp.mode == gcfseg::MetricMode::Auto);
    CHECK_EQ(static_cast<std::uint32_t>(cpp.mode), lib.mode);
    CHECK_EQ(cpp.landmarks, lib.landmarks);
    CHECK_EQ(cpp.iterations, lib.iterations);
    CHECK_EQ(cpp.iterations, 100u);
    CHECK_EQ(cpp.threads, lib.threads);
    CHECK_EQ(cpp.dims, lib.dims);
    CHECK_EQ(cpp.restarts, lib.restarts);
    CHECK_EQ(cpp.split_connected, lib.split_connected != 0);
    CHECK_EQ(cpp.time_step, lib.time_step);
    CHECK_EQ(cpp.time_step, 0.01);
    CHECK_EQ(cpp.tolerance, lib.tolerance);
    CHECK_EQ(cpp.feature_weight, lib.feature_weight);
    CHECK_EQ(cpp.sigma, lib.sigma);
    CHECK_EQ(cpp.seed, lib.seed);
    CHECK(same_c_params(cpp.to_c(), lib));

    // Every field set: to_c and back, and the builder sets what the fields say.
    gcfseg_gcf_params c = lib;
    c.k = 7;
    c.initial_metric = GCFSEG_METRIC_GPS;
    c.mode = GCFSEG_MODE_EXACT;
    c.landmarks = 33;
    c.iterations = 12;
    c.threads = 1;
    c.dims = 5;
    c.restarts = 3;
    c.split_connected = 1;
    c.time_step = 0.02;
    c.tolerance = 1e-6;
    c.feature_weight = 0.5;
    c.sigma = 0.125;
    c.seed = 0x123456789abcdefULL;
    CHECK(same_c_params(gcfseg::GcfParams(c).to_c(), c));
    const gcfseg::GcfParams built = gcfseg::GcfParams()
                                        .with_k(7)
                                        .with_initial_metric(gcfseg::InitialMetric::Gps)
                                        .with_mode(gcfseg::MetricMode::Exact)
                                        .with_landmarks(33)
                                        .with_iterations(12)
                                        .with_threads(1)
                                        .with_dims(5)
                                        .with_restarts(3)
                                        .with_split_connected(true)
                                        .with_time_step(0.02)
                                        .with_tolerance(1e-6)
                                        .with_feature_weight(0.5)
                                        .with_sigma(0.125)
                                        .with_seed(0x123456789abcdefULL);
    CHECK(same_c_params(built.to_c(), c));
    // The enums are the C values.
    CHECK_EQ(static_cast<std::uint32_t>(gcfseg::InitialMetric::Dijkstra), static_cast<std::uint32_t>(GCFSEG_METRIC_DIJKSTRA));
    CHECK_EQ(static_cast<std::uint32_t>(gcfseg::InitialMetric::Euclidean), static_cast<std::uint32_t>(GCFSEG_METRIC_EUCLIDEAN));
    CHECK_EQ(static_cast<std::uint32_t>(gcfseg::MetricMode::Landmark), static_cast<std::uint32_t>(GCFSEG_MODE_LANDMARK));
    CHECK_EQ(static_cast<std::uint32_t>(gcfseg::Weights::Gcf), static_cast<std::uint32_t>(GCFSEG_WEIGHTS_GCF));
}

void segment_equals_the_c_api() {
    check::section("gcf_segment on the knight: labels bit-identical to the C API's");
    const Arrays &m = knight();
    CHECK_EQ(m.n_vertices(), static_cast<std::size_t>(502));
    CHECK_EQ(m.n_triangles(), static_cast<std::size_t>(1000));
    struct Case {
        gcfseg_gcf_params c;
        gcfseg::GcfParams cpp;
    };
    std::vector<Case> cases;
    cases.push_back({c_fast(4), fast(4)});
    // Other initial metrics, k, split, sigma, a seed, one thread.
    {
        Case x{c_fast(3), fast(3)};
        x.c.initial_metric = GCFSEG_METRIC_DIJKSTRA;
        x.cpp.initial_metric = gcfseg::InitialMetric::Dijkstra;
        x.c.split_connected = 1;
        x.cpp.split_connected = true;
        x.c.seed = x.cpp.seed = 12345;
        x.c.threads = x.cpp.threads = 1;
        cases.push_back(x);
    }
    {
        Case x{c_fast(5), fast(5)};
        x.c.initial_metric = GCFSEG_METRIC_EUCLIDEAN;
        x.cpp.initial_metric = gcfseg::InitialMetric::Euclidean;
        x.c.sigma = x.cpp.sigma = 0.05;
        x.c.feature_weight = x.cpp.feature_weight = 1.0;
        cases.push_back(x);
    }
    // The exact metric with 1 flow step (502 flows: 0.2 s; 100 steps would take 15 s).
    cases.push_back({c_gcf(4, GCFSEG_MODE_EXACT, 0, 1), cpp_gcf(4, gcfseg::MetricMode::Exact, 0, 1)});
    bool first = true;
    for (const Case &x : cases) {
        CHECK(same_c_params(x.cpp.to_c(), x.c));
        const CResults c = c_gcf_segment(m, x.c);
        CHECK_EQ(c.status, GCFSEG_OK);
        gcfseg::Mesh mesh(m.positions, m.triangles);
        mesh.gcf_segment(x.cpp);
        CHECK_EQ(mesh.segment_count(), c.count);
        CHECK(c.count >= x.c.k);
        CHECK(mesh.face_labels() == c.face_labels);
        CHECK(mesh.vertex_labels() == c.vertex_labels);
        if (first) {
            // The Result form on another handle: the same.
            auto created = gcfseg::Mesh::create(m.positions, m.triangles);
            CHECK(created.ok());
            CHECK(created->try_gcf_segment(x.cpp).ok());
            CHECK(created->try_face_labels().value() == c.face_labels);
            first = false;
        }
    }

    // A refinement of a GCF segmentation, against the C calls.
    gcfseg::Mesh mesh(m.positions, m.triangles);
    mesh.gcf_segment(fast(3));
    gcfseg::FiedlerParams two;
    two.k = 2;
    mesh.fiedler_refine(0, two);
    gcfseg_mesh *h = c_mesh(m);
    const gcfseg_gcf_params cp = c_fast(3);
    CHECK_EQ(gcfseg_gcf_segment(h, &cp), GCFSEG_OK);
    gcfseg_fiedler_params fp;
    gcfseg_fiedler_params_default(&fp);
    fp.k = 2;
    CHECK_EQ(gcfseg_fiedler_refine(h, 0, &fp), GCFSEG_OK);
    CResults c;
    read_results(h, m, c, false);
    gcfseg_mesh_free(h);
    CHECK_EQ(mesh.segment_count(), c.count);
    CHECK(mesh.face_labels() == c.face_labels);
}

void metric_and_gcf_weights() {
    check::section("GCF weights: NotReady before a metric; after one, equal to the C API's");
    const Arrays &m = knight();
    gcfseg_mesh *h = c_mesh(m);
    gcfseg_fiedler_params fp;
    gcfseg_fiedler_params_default(&fp);
    fp.weights = GCFSEG_WEIGHTS_GCF;
    CHECK_EQ(gcfseg_fiedler_segment(h, &fp), GCFSEG_NOT_READY);
    const std::string c_message = gcfseg::last_error_message();
    gcfseg_mesh_free(h);

    gcfseg::Mesh mesh(m.positions, m.triangles);
    gcfseg::FiedlerParams gcf_weights;
    gcf_weights.k = 3;
    gcf_weights.weights = gcfseg::Weights::Gcf;
    auto e = error_of([&] { mesh.fiedler_segment(gcf_weights); });
    CHECK_EQ(e.first, gcfseg::Status::NotReady);
    CHECK_EQ(e.second, c_message);
    CHECK(!c_message.empty());
    gcfseg::Result<void> r = mesh.try_fiedler_segment(gcf_weights);
    CHECK_EQ(r.status(), gcfseg::Status::NotReady);
    CHECK_EQ(r.message(), c_message);
    CHECK_EQ(mesh.try_face_labels().status(), gcfseg::Status::NotReady);

    // A failed metric (bad parameters) leaves it not ready.
    CHECK_EQ(mesh.try_compute_gcf_metric(fast().with_time_step(0)).status(),
             gcfseg::Status::InvalidArgument);
    CHECK_EQ(mesh.try_fiedler_segment(gcf_weights).status(), gcfseg::Status::NotReady);

    mesh.compute_gcf_metric(fast());
    mesh.fiedler_segment(gcf_weights);
    const CResults c = c_metric_then_fiedler(m, c_fast(), 3);
    CHECK_EQ(c.status, GCFSEG_OK);
    CHECK_EQ(mesh.segment_count(), c.count);
    CHECK(mesh.face_labels() == c.face_labels);
    CHECK(mesh.vertex_labels() == c.vertex_labels);
    CHECK(same_bits(mesh.fiedler_vector(), c.fiedler));

    // gcf_segment after compute_gcf_metric with the same metric parameters (k differs)
    // reuses the metric: its progress shows no flow, and the labels are the C API's.
    std::vector<std::string> stages;
    mesh.set_progress([&stages](float, const char *stage) {
        stages.emplace_back(stage);
        return true;
    });
    mesh.gcf_segment(fast(4));
    mesh.clear_progress();
    bool flowed = false;
    for (const std::string &s : stages) flowed = flowed || s.find("flow") != std::string::npos;
    CHECK(!stages.empty());
    CHECK(!flowed);
    CHECK(mesh.face_labels() == c_gcf_segment(m, c_fast(4)).face_labels);
}

void distance_equals_the_c_api() {
    check::section("gcf_distance: bit-identical to the C API's; +inf where it does not reach");
    const Arrays &m = knight();
    gcfseg::Mesh mesh(m.positions, m.triangles);
    for (std::uint32_t iterations : {0u, 10u}) {
        for (std::uint32_t source : {0u, 250u}) {
            const gcfseg::GcfParams p = gcfseg::GcfParams().with_iterations(iterations);
            const std::vector<double> r = mesh.gcf_distance(source, p);
            CHECK_EQ(r.size(), m.n_vertices());
            CHECK(same_bits(r, c_distance(m, source, p.to_c())));
            CHECK(same_bits(mesh.try_gcf_distance(source, p).value(), r));
        }
    }
    // Another initial metric.
    const gcfseg::GcfParams dijkstra =
        gcfseg::GcfParams().with_iterations(5).with_initial_metric(gcfseg::InitialMetric::Dijkstra);
    CHECK(same_bits(mesh.gcf_distance(3, dijkstra), c_distance(m, 3, dijkstra.to_c())));
    // The distance is not a segmentation and changes nothing in the handle.
    CHECK_EQ(mesh.try_face_labels().status(), gcfseg::Status::NotReady);

    // A box with one loose vertex: +inf there, as in C.
    Arrays box = meshes::box();
    box.positions.insert(box.positions.end(), {5.0, 5.0, 5.0});
    gcfseg::Mesh loose(box.positions, box.triangles);
    const std::vector<double> r = loose.gcf_distance(0, gcfseg::GcfParams().with_iterations(3));
    CHECK_EQ(r.size(), static_cast<std::size_t>(13));
    CHECK(std::isinf(r[12]) && r[12] > 0);
    CHECK(std::isfinite(r[0]) && std::isfinite(r[11]));
    CHECK(same_bits(r, c_distance(box, 0, gcfseg::GcfParams().with_iterations(3).to_c())));
    // From the loose vertex (of no face): the C API's error.
    gcfseg_mesh *h = c_mesh(box);
    std::vector<double> out(13);
    const gcfseg_gcf_params d = gcfseg::GcfParams().to_c();
    const gcfseg_status s = gcfseg_gcf_distance(h, 12, &d, out.data(), out.size());
    const std::string c_message = gcfseg::last_error_message();
    gcfseg_mesh_free(h);
    auto e = error_of([&] { (void)loose.gcf_distance(12); });
    CHECK_EQ(static_cast<int>(e.first), static_cast<int>(s));
    CHECK(s != GCFSEG_OK);
    CHECK_EQ(e.second, c_message);
}

void bad_parameters() {
    check::section("bad GCF parameters: InvalidArgument with the C message, both forms");
    const Arrays box = meshes::box();
    gcfseg::Mesh mesh(box.positions, box.triangles);
    mesh.gcf_segment(gcfseg::GcfParams().with_k(2).with_iterations(3));
    const auto labels = mesh.face_labels();
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const double inf = std::numeric_limits<double>::infinity();

    struct Bad {
        const char *what;
        gcfseg::GcfParams p;
        bool metric; // also refused by compute_gcf_metric and gcf_distance (metric fields)
    };
    const gcfseg::GcfParams base = gcfseg::GcfParams().with_k(2).with_iterations(3);
    std::vector<Bad> bad = {
        {"sigma < 0", gcfseg::GcfParams(base).with_sigma(-1), false},
        {"sigma NaN", gcfseg::GcfParams(base).with_sigma(nan), false},
        {"dims 2000", gcfseg::GcfParams(base).with_dims(2000), false},
        {"restarts 20000", gcfseg::GcfParams(base).with_restarts(20000), false},
        {"time_step 0", gcfseg::GcfParams(base).with_time_step(0), true},
        {"time_step < 0", gcfseg::GcfParams(base).with_time_step(-0.01), true},
        {"time_step NaN", gcfseg::GcfParams(base).with_time_step(nan), true},
        {"time_step inf", gcfseg::GcfParams(base).with_time_step(inf), true},
        {"tolerance < 0", gcfseg::GcfParams(base).with_tolerance(-1), true},
        {"feature_weight < 0", gcfseg::GcfParams(base).with_feature_weight(-1), true},
        {"iterations 200000", gcfseg::GcfParams(base).with_iterations(200000), true},
        {"threads 5000", gcfseg::GcfParams(base).with_threads(5000), true},
        {"mode 7", gcfseg::GcfParams(base).with_mode(static_cast<gcfseg::MetricMode>(7)), true},
        {"initial_metric 9",
         gcfseg::GcfParams(base).with_initial_metric(static_cast<gcfseg::InitialMetric>(9)), true},
    };
    gcfseg_mesh *h = c_mesh(box);
    for (const Bad &b : bad) {
        const gcfseg_gcf_params c = b.p.to_c();
        CHECK_EQ(gcfseg_gcf_segment(h, &c), GCFSEG_INVALID_ARGUMENT);
        const std::string c_message = gcfseg::last_error_message();
        auto e = error_of([&] { mesh.gcf_segment(b.p); });
        if (!CHECK_EQ(e.first, gcfseg::Status::InvalidArgument)) std::printf("  (%s)\n", b.what);
        CHECK_EQ(e.second, c_message);
        gcfseg::Result<void> r = mesh.try_gcf_segment(b.p);
        CHECK_EQ(r.status(), gcfseg::Status::InvalidArgument);
        CHECK_EQ(r.message(), c_message);
        if (b.metric) {
            if (!CHECK_EQ(mesh.try_compute_gcf_metric(b.p).status(), gcfseg::Status::InvalidArgument))
                std::printf("  (%s)\n", b.what);
            CHECK_EQ(error_of([&] { mesh.compute_gcf_metric(b.p); }).first,
                     gcfseg::Status::InvalidArgument);
            if (!CHECK_EQ(mesh.try_gcf_distance(0, b.p).status(), gcfseg::Status::InvalidArgument))
                std::printf("  (%s)\n", b.what);
            CHECK_EQ(error_of([&] { (void)mesh.gcf_distance(0, b.p); }).first,
                     gcfseg::Status::InvalidArgument);
        }
    }
    gcfseg_mesh_free(h);
    // A source out of range.
    auto e = error_of([&] { (void)mesh.gcf_distance(12); });
    CHECK_EQ(e.first, gcfseg::Status::InvalidArgument);
    CHECK(e.second.find("12") != std::string::npos);
    CHECK_EQ(mesh.try_gcf_distance(1u << 31).status(), gcfseg::Status::InvalidArgument);
    // Failed calls kept the earlier segmentation.
    CHECK(mesh.face_labels() == labels);
    // Over the memory limit: TooLarge.
    mesh.set_memory_limit(100);
    CHECK_EQ(mesh.try_gcf_segment(gcfseg::GcfParams(base).with_iterations(4)).status(),
             gcfseg::Status::TooLarge);
    mesh.set_memory_limit(0);
    // A moved-from Mesh: the C API's NullPointer.
    gcfseg::Mesh moved(std::move(mesh));
    CHECK_EQ(mesh.try_gcf_segment(base).status(), gcfseg::Status::NullPointer);
    CHECK_EQ(mesh.try_compute_gcf_metric(base).status(), gcfseg::Status::NullPointer);
    CHECK_EQ(error_of([&] { (void)mesh.gcf_distance(0, base); }).first, gcfseg::Status::NullPointer);
    CHECK(moved.face_labels() == labels);

    // A k above the 12 vertices is no bad parameter: best effort, the most the mesh allows,
    // with the C API's warning.
    gcfseg::Result<void> clamped = moved.try_gcf_segment(gcfseg::GcfParams(base).with_k(13));
    CHECK(clamped.ok());
    CHECK(moved.segment_count() <= box.n_vertices());
    const std::vector<std::string> said = moved.warnings();
    CHECK(!said.empty() && said[0].find("k = 13 is more than the mesh allows") != std::string::npos);
}

// GCF automatic k
void automatic_k_and_spectrum() {
    check::section("k = 0 and gcf_spectrum on the knight: bit for bit the C API's");
    const Arrays &m = knight();
    // Direct C calls.
    gcfseg_mesh *h = c_mesh(m);
    const gcfseg_gcf_params c = c_fast(0);
    CHECK_EQ(gcfseg_gcf_segment(h, &c), GCFSEG_OK);
    CResults cr;
    read_results(h, m, cr, false);
    std::size_t c_components = 0;
    CHECK_EQ(gcfseg_gcf_component_count(h, &c_components), GCFSEG_OK);
    gcfseg_gcf_spectrum cs{};
    cs.struct_size = sizeof cs;
    CHECK_EQ(gcfseg_get_gcf_spectrum(h, 0, &cs), GCFSEG_OK);
    std::vector<double> c_eigenvalues(cs.n_eigenvalues), c_gaps(cs.n_eigenvalues);
    cs.capacity = cs.n_eigenvalues;
    cs.eigenvalues = c_eigenvalues.data();
    cs.gaps = c_gaps.data();
    CHECK_EQ(gcfseg_get_gcf_spectrum(h, 0, &cs), GCFSEG_OK);
    CHECK_EQ(gcfseg_get_gcf_spectrum(h, 1, &cs), GCFSEG_INVALID_ARGUMENT);
    const std::string c_message = gcfseg::last_error_message();
    gcfseg_mesh_free(h);

    gcfseg::Mesh mesh(m.positions, m.triangles);
    mesh.gcf_segment(fast(0));
    CHECK(mesh.face_labels() == cr.face_labels);
    CHECK(mesh.vertex_labels() == cr.vertex_labels);
    CHECK_EQ(mesh.gcf_component_count(), c_components);
    const gcfseg::GcfSpectrum sp = mesh.gcf_spectrum(0);
    CHECK(same_bits(sp.eigenvalues, c_eigenvalues));
    CHECK(same_bits(sp.gaps, c_gaps));
    CHECK_EQ(sp.n_vertices, m.n_vertices());
    CHECK_EQ(sp.automatic_k, cs.automatic_k);
    CHECK_EQ(sp.eigengap_k, cs.eigengap_k);
    CHECK_EQ(sp.k, cs.k);
    CHECK_EQ(mesh.segment_count(), cr.count);
    CHECK_EQ(sp.automatic_k, cr.count);
    CHECK_EQ(sp.max_k, std::size_t{10});
    CHECK_EQ(sp.epsilon, 0.01);
    CHECK(sp.eigengap_k >= 2 && sp.eigengap_k <= sp.max_k);
    CHECK(sp.automatic_k >= 2 && sp.automatic_k <= sp.k);
    // Errors as exceptions and as Result, with the C message.
    auto e = error_of([&] { (void)mesh.gcf_spectrum(1); });
    CHECK_EQ(e.first, gcfseg::Status::InvalidArgument);
    CHECK_EQ(e.second, c_message);
    CHECK_EQ(mesh.try_gcf_spectrum(1).status(), gcfseg::Status::InvalidArgument);
    // A given k: the same eigenvalues (k more than max_k + 1 reports k of them: the first
    // max_k + 1 are the same), its own k, no automatic count.
    mesh.gcf_segment(fast(static_cast<std::uint32_t>(sp.automatic_k + 1)));
    const gcfseg::GcfSpectrum again = mesh.gcf_spectrum(0);
    CHECK_EQ(again.eigenvalues.size(), std::max(sp.eigenvalues.size(), sp.automatic_k + 1));
    const std::vector<double> prefix(again.eigenvalues.begin(),
                                     again.eigenvalues.begin() + sp.eigenvalues.size());
    CHECK(same_bits(prefix, sp.eigenvalues));
    CHECK_EQ(again.k, sp.automatic_k + 1);
    CHECK_EQ(again.automatic_k, std::size_t{0});
    CHECK_EQ(again.eigengap_k, sp.eigengap_k);
    // After a Fiedler segmentation: NotReady.
    mesh.fiedler_segment();
    CHECK_EQ(mesh.try_gcf_spectrum(0).status(), gcfseg::Status::NotReady);
    CHECK_EQ(mesh.try_gcf_component_count().status(), gcfseg::Status::NotReady);
    CHECK_EQ(error_of([&] { (void)mesh.gcf_component_count(); }).first, gcfseg::Status::NotReady);
}

struct CustomStop {
    int at;
};

void progress_cancel_and_throw() {
    check::section("progress callables through the GCF calls: report, cancel, throw");
    const Arrays &m = knight();
    gcfseg::Mesh mesh(m.positions, m.triangles);
    std::vector<float> fractions;
    std::vector<std::string> stages;
    mesh.set_progress([&](float f, const char *stage) {
        fractions.push_back(f);
        stages.emplace_back(stage);
        return true;
    });
    mesh.gcf_segment(fast(4));
    const auto labels = mesh.face_labels();
    CHECK(fractions.size() >= 5);
    bool ordered = true;
    for (std::size_t i = 0; i < fractions.size(); i++)
        ordered = ordered && fractions[i] >= 0 && fractions[i] <= 1 &&
                  (i == 0 || fractions[i] >= fractions[i - 1]) && !stages[i].empty();
    CHECK(ordered);
    CHECK(labels == c_gcf_segment(m, c_fast(4)).face_labels);

    // The distance reports too (a const call: the callable still runs).
    fractions.clear();
    const gcfseg::Mesh &as_const = mesh;
    (void)as_const.gcf_distance(0, fast());
    CHECK(!fractions.empty());

    // Cancel at the third report of a new metric (other flow steps): Cancelled, the earlier
    // labels stay, the handle is usable. The callable is not called again once it said
    // false, although the library reports once more when the flow's worker threads finish
    // their step (threads = 0: both cores), which the wrapper answers itself.
    int calls = 0;
    mesh.set_progress([&calls](float, const char *) { return ++calls < 3; });
    CHECK_EQ(error_of([&] { mesh.gcf_segment(fast(4).with_iterations(20)); }).first,
             gcfseg::Status::Cancelled);
    CHECK_EQ(calls, 3);
    CHECK(mesh.face_labels() == labels);
    calls = 0;
    CHECK_EQ(mesh.try_compute_gcf_metric(fast().with_iterations(20)).status(),
             gcfseg::Status::Cancelled);
    calls = 0;
    CHECK_EQ(mesh.try_gcf_distance(0, fast()).status(), gcfseg::Status::Cancelled);
    mesh.clear_progress();
    mesh.gcf_segment(fast(4));
    CHECK(mesh.face_labels() == labels);

    // A callable that throws: the caller's exception, rethrown after the C call (from the
    // throwing and the try_ forms), the handle usable afterwards.
    calls = 0;
    mesh.set_progress([&calls](float, const char *stage) -> bool {
        if (++calls == 2) throw std::runtime_error(std::string("stop at ") + stage);
        return true;
    });
    bool caught = false;
    try {
        mesh.compute_gcf_metric(fast().with_iterations(15));
    } catch (const gcfseg::Error &) {
        CHECK(!"the callable's exception, not a gcfseg::Error");
    } catch (const std::runtime_error &e) {
        caught = std::string(e.what()).rfind("stop at ", 0) == 0;
    }
    CHECK(caught);
    CHECK_EQ(calls, 2);
    calls = 0;
    mesh.set_progress([&calls](float, const char *) -> bool {
        if (++calls == 1) throw CustomStop{9};
        return true;
    });
    int at = 0;
    try {
        (void)mesh.try_gcf_distance(5, fast());
    } catch (const CustomStop &s) {
        at = s.at;
    }
    CHECK_EQ(at, 9);
    // Thrown once: the next call succeeds.
    mesh.gcf_segment(fast(4));
    CHECK(mesh.face_labels() == labels);
}

/// The homogenising calls of the wrapper against direct C calls on the knight: the remeshed
/// geometry and the labels of both homogenised segmentations bit for bit; errors, NotReady
/// and cancel as the C API gives them. A coarse target and 3 rounds keep it quick (and short
/// under valgrind).
void homogenised_equals_the_c_api() {
    check::section("RemeshParams, isotropic_remesh and the homogenised segmentations");
    const Arrays &m = knight();
    gcfseg_remesh_params lib;
    std::memset(&lib, 0xA5, sizeof lib);
    gcfseg_remesh_params_default(&lib);
    gcfseg::RemeshParams def;
    CHECK(def.target_edge_length == lib.target_edge_length && def.iterations == lib.iterations &&
          def.feature_angle_deg == lib.feature_angle_deg);
    const gcfseg_remesh_params back = def.to_c();
    CHECK(back.struct_size == sizeof back && back.iterations == 10);

    gcfseg::Mesh mesh(m.positions, m.triangles);
    const double l = 0.04 * mesh.info().bbox_diagonal;
    const auto remesh = gcfseg::RemeshParams().with_target_edge_length(l).with_iterations(3);
    const gcfseg_remesh_params rc = remesh.to_c();
    CHECK(rc.target_edge_length == l && rc.iterations == 3 && rc.feature_angle_deg == 30.0);

    // The remeshed mesh: the same arrays as gcfseg_isotropic_remesh's.
    gcfseg::Mesh even = mesh.isotropic_remesh(remesh);
    gcfseg_mesh *h = c_mesh(m), *r = nullptr;
    CHECK(gcfseg_isotropic_remesh(h, &rc, &r) == GCFSEG_OK);
    gcfseg_mesh_stats st{};
    st.struct_size = sizeof st;
    gcfseg_mesh_info(r, &st);
    CHECK(even.n_vertices() == st.n_vertices && even.n_faces() == st.n_faces);
    std::vector<double> pa(3 * st.n_vertices), pb(3 * st.n_vertices);
    std::vector<std::uint32_t> ta(3 * st.n_faces), tb(3 * st.n_faces);
    gcfseg_mesh_get_geometry(r, pa.data(), pa.size(), ta.data(), ta.size());
    gcfseg_mesh_get_geometry(even.handle(), pb.data(), pb.size(), tb.data(), tb.size());
    CHECK(same_bits(pa, pb) && ta == tb);
    gcfseg_mesh_free(r);

    // Fiedler, homogenised: labels and interpolated Fiedler vector as the C API's.
    gcfseg::FiedlerParams fp;
    fp.k = 3;
    mesh.fiedler_segment_homogenised(fp, remesh);
    gcfseg_fiedler_params cf;
    gcfseg_fiedler_params_default(&cf);
    cf.k = 3;
    CHECK(gcfseg_fiedler_segment_homogenised(h, &cf, &rc) == GCFSEG_OK);
    CResults c;
    read_results(h, m, c, true);
    CHECK(mesh.face_labels() == c.face_labels && mesh.vertex_labels() == c.vertex_labels);
    CHECK(same_bits(mesh.fiedler_vector(), c.fiedler));
    CHECK_EQ(mesh.fiedler_component_count(), std::size_t{0});

    // GCF, homogenised.
    mesh.gcf_segment_homogenised(fast(3), remesh);
    const gcfseg_gcf_params cg = c_fast(3);
    CHECK(gcfseg_gcf_segment_homogenised(h, &cg, &rc) == GCFSEG_OK);
    read_results(h, m, c, false);
    CHECK(mesh.face_labels() == c.face_labels && mesh.vertex_labels() == c.vertex_labels);
    CHECK(mesh.segment_count() == c.count);
    gcfseg_mesh_free(h);
    const auto labels = mesh.face_labels();
    // No metric was kept: GCF weights are not ready; the Fiedler getters neither (a GCF result).
    gcfseg::FiedlerParams gw;
    gw.weights = gcfseg::Weights::Gcf;
    CHECK_EQ(mesh.try_fiedler_segment(gw).status(), gcfseg::Status::NotReady);
    CHECK_EQ(mesh.try_fiedler_vector().status(), gcfseg::Status::NotReady);

    // Errors: the C status and message, as exceptions and as Results; the labels stay.
    auto bad = remesh;
    bad.iterations = 0;
    auto e = error_of([&] { mesh.gcf_segment_homogenised(fast(3), bad); });
    CHECK_EQ(e.first, gcfseg::Status::InvalidArgument);
    CHECK(e.second.find("iterations = 0") != std::string::npos);
    CHECK_EQ(mesh.try_fiedler_segment_homogenised(fp, bad).status(), gcfseg::Status::InvalidArgument);
    CHECK_EQ(mesh.try_isotropic_remesh(bad).status(), gcfseg::Status::InvalidArgument);
    auto bad_step = fast(3);
    bad_step.time_step = -1.0;
    CHECK_EQ(mesh.try_gcf_segment_homogenised(bad_step, remesh).status(),
             gcfseg::Status::InvalidArgument);
    CHECK(mesh.face_labels() == labels);

    // Cancel at the first report (the remesher's): Cancelled, no mesh, the labels stay.
    int calls = 0;
    std::string first;
    mesh.set_progress([&](float, const char *stage) {
        if (calls++ == 0) first = stage;
        return false;
    });
    CHECK_EQ(mesh.try_gcf_segment_homogenised(fast(3), remesh).status(), gcfseg::Status::Cancelled);
    CHECK_EQ(calls, 1);
    CHECK_EQ(first, std::string("remesh"));
    CHECK_EQ(mesh.try_isotropic_remesh(remesh).status(), gcfseg::Status::Cancelled);
    CHECK(mesh.face_labels() == labels);
    mesh.clear_progress();
    CHECK(mesh.try_isotropic_remesh(remesh).ok());

    // k = 0: the automatic count of the remeshed mesh's parts.
    CHECK(mesh.try_gcf_segment_homogenised(fast(0), remesh).ok());
    CHECK(mesh.segment_count() >= 2);
    CHECK(mesh.gcf_component_count() == 1);
}

} // namespace

int main() {
    if (knight().n_vertices() == 0) {
        std::printf("cannot read %s\n", GCFSEG_TEST_DATA "/decimated-knight.off");
        return 1;
    }
    params_and_defaults();
    segment_equals_the_c_api();
    metric_and_gcf_weights();
    distance_equals_the_c_api();
    bad_parameters();
    automatic_k_and_spectrum();
    progress_cancel_and_throw();
    homogenised_equals_the_c_api();
    return check::finish();
}
