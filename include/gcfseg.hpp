/*
 * gcfseg.hpp: header-only C++17 wrapper over the gcfseg C API (gcfseg.h).
 *
 * It holds no algorithm: every result comes from a C call, and this header only owns the
 * handle, converts arrays to std::vector, and turns statuses into errors.
 *
 *   gcfseg::Mesh mesh(positions, triangles);   // xyz doubles (or floats), index triples
 *   gcfseg::FiedlerParams params;              // the C defaults
 *   params.k = 4;
 *   mesh.fiedler_segment(params);
 *   std::vector<uint32_t> labels = mesh.face_labels();
 *
 * Errors, two ways:
 *  - throwing (needs exceptions): failures throw gcfseg::Error, which carries the status and
 *    the library's message;
 *  - non-throwing (always available, the only one under -fno-exceptions): the try_ forms
 *    (Mesh::create, try_fiedler_segment, try_face_labels, ...) return a gcfseg::Result<T>
 *    holding either the value or the status and message.
 *
 * Progress and cancel: set_progress(callable) takes anything callable as
 * bool(float fraction, const char *stage); returning false cancels the running call, which
 * then fails with Status::Cancelled (the handle stays usable). An exception thrown by the
 * callable never unwinds through the C library: the trampoline catches it and cancels, and
 * the wrapper rethrows it once the C call has returned (from the try_ forms too: it is the
 * caller's exception, not a gcfseg failure).
 *
 * Best effort: a segmentation asked for more than the mesh allows (a k too large) succeeds
 * with the most it allows; warnings() (try_warnings()) then holds what it did instead.
 *
 * Threads: as in C, different Mesh objects may be used from different threads at once; a
 * second call on a busy handle fails with Status::Busy.
 *
 * The GCF method: gcfseg::GcfParams (the C defaults, taken from gcfseg_gcf_params_default),
 * compute_gcf_metric(params), gcf_segment(params) (then face_labels() / vertex_labels(), as
 * after fiedler_segment) and gcf_distance(source, params), each with its try_ form; a stored
 * metric makes Weights::Gcf usable in fiedler_segment (NotReady before one). k = 0 chooses k
 * per component (k-means into 15, merged across boundaries that are not concave creases);
 * gcf_spectrum(component) gives the count, the eigenvalues, gaps and eigengap k
 * (gcf_component_count() components).
 *
 *   gcfseg::GcfParams gcf;                     // the C defaults
 *   gcf.mode = gcfseg::MetricMode::Landmark;   // or: gcfseg::GcfParams().with_k(4).with_...
 *   mesh.gcf_segment(gcf);
 *   std::vector<double> r = mesh.gcf_distance(0, gcf);   // +inf outside vertex 0's component
 *
 * Homogenising: gcfseg::RemeshParams (the C defaults), isotropic_remesh(remesh) (a new Mesh,
 * its vertices and triangles from geometry()), fiedler_segment_homogenised(params, remesh) and
 * gcf_segment_homogenised(gcf, remesh) (the remeshed mesh segmented, labels for this one),
 * each with its try_ form.
 *
 * After a segmentation: fiedler_peaks(component) (the automatic k's evidence),
 * segment_mesh(segment) (a segment as a mesh of its own, to export), boundaries() (the cut
 * curves); compare_segmentations(a, b) gives the Princeton benchmark's measures between two
 * face labelings.
 */
#ifndef GCFSEG_HPP
#define GCFSEG_HPP

#if !defined(__cplusplus) || (__cplusplus < 201703L && (!defined(_MSVC_LANG) || _MSVC_LANG < 201703L))
#error "gcfseg.hpp needs C++17 (for C, include gcfseg.h)"
#else // the whole header: an older standard gets the one line above, not a page of errors

#include "gcfseg.h"

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#if defined(__cpp_exceptions) || defined(__EXCEPTIONS) || defined(_CPPUNWIND)
#define GCFSEG_HPP_EXCEPTIONS 1
#include <exception>
#include <stdexcept>
#else
#define GCFSEG_HPP_EXCEPTIONS 0
#endif

namespace gcfseg {

// ---------------------------------------------------------------------------------------------
// Statuses and errors
// ---------------------------------------------------------------------------------------------

/// The C statuses, plus one the wrapper itself reports (AbiMismatch).
enum class Status : int {
    Ok = GCFSEG_OK,
    NullPointer = GCFSEG_NULL_POINTER,
    InvalidMesh = GCFSEG_INVALID_MESH,
    InvalidArgument = GCFSEG_INVALID_ARGUMENT,
    NotReady = GCFSEG_NOT_READY,
    BufferTooSmall = GCFSEG_BUFFER_TOO_SMALL,
    TooLarge = GCFSEG_TOO_LARGE,
    NumericalFailure = GCFSEG_NUMERICAL_FAILURE,
    Cancelled = GCFSEG_CANCELLED,
    Busy = GCFSEG_BUSY,
    InternalError = GCFSEG_INTERNAL_ERROR,
    /// Not a C status: the libgcfseg loaded at run time was built with another ABI version
    /// than the gcfseg.h this code was compiled with (checked when a Mesh is created).
    AbiMismatch = -1,
};

/// A short English name of the status ("invalid argument"), from the library.
inline const char *status_string(Status status) noexcept {
    if (status == Status::AbiMismatch) return "ABI mismatch between gcfseg.h and libgcfseg";
    return gcfseg_status_str(static_cast<int>(status));
}

/// The message of the last failed C call on this thread ("" after a success).
inline std::string last_error_message() {
    // Two calls, like snprintf: the first learns the length.
    std::size_t length = gcfseg_last_error_message(nullptr, 0);
    std::string message(length, '\0');
    if (length > 0) gcfseg_last_error_message(&message[0], length + 1);
    return message;
}

/// The library's version, "MAJOR.MINOR.PATCH", and the ABI version it was built with.
inline std::string version() { return gcfseg_version(); }
inline std::uint32_t abi_version() noexcept { return gcfseg_abi_version(); }

#if GCFSEG_HPP_EXCEPTIONS
/// A failed gcfseg call: status() says which kind of failure, message() is the library's
/// message ("triangle 17 references vertex 900 but there are 512 vertices"), what() both.
class Error : public std::runtime_error {
public:
    Error(Status status, std::string message)
        : std::runtime_error(std::string("gcfseg: ") + status_string(status) +
                             (message.empty() ? "" : ": " + message)),
          status_(status), message_(std::move(message)) {}
    Status status() const noexcept { return status_; }
    const std::string &message() const noexcept { return message_; }

private:
    Status status_;
    std::string message_;
};
#endif

namespace detail {
/// A failure's status and message, taken right after the failed call (the C message is
/// thread-local and replaced by the next call).
struct Failure {
    Status status = Status::Ok;
    std::string message;
};

inline Failure failure_of(gcfseg_status status) {
    return Failure{static_cast<Status>(status), last_error_message()};
}

[[noreturn]] inline void raise(const Failure &failure) {
#if GCFSEG_HPP_EXCEPTIONS
    throw Error(failure.status, failure.message);
#else
    // Without exceptions a failed value() has nowhere to go, like std::optional's.
    std::fprintf(stderr, "gcfseg: unchecked failure: %s: %s\n", status_string(failure.status),
                 failure.message.c_str());
    std::abort();
#endif
}
} // namespace detail

/// The non-throwing result of a try_ call: the value, or the status and message of the
/// failure. value() on a failure throws gcfseg::Error (aborts under -fno-exceptions).
template <class T>
class [[nodiscard]] Result {
public:
    Result(T value) : value_(std::move(value)) {}
    Result(detail::Failure failure) : failure_(std::move(failure)) {}

    bool ok() const noexcept { return value_.has_value(); }
    explicit operator bool() const noexcept { return ok(); }
    Status status() const noexcept { return ok() ? Status::Ok : failure_.status; }
    /// The library's message ("" on success).
    const std::string &message() const noexcept { return failure_.message; }

    T &value() & { check(); return *value_; }
    const T &value() const & { check(); return *value_; }
    T &&value() && { check(); return std::move(*value_); }
    T *operator->() { return &value(); }
    const T *operator->() const { return &value(); }
    T &operator*() & { return value(); }
    T &&operator*() && { return std::move(*this).value(); }

private:
    void check() const {
        if (!ok()) detail::raise(failure_);
    }
    std::optional<T> value_;
    detail::Failure failure_;
};

/// Result of a call that returns nothing but can fail.
template <>
class [[nodiscard]] Result<void> {
public:
    Result() = default;
    Result(detail::Failure failure) : failure_(std::move(failure)) {}

    bool ok() const noexcept { return failure_.status == Status::Ok; }
    explicit operator bool() const noexcept { return ok(); }
    Status status() const noexcept { return failure_.status; }
    const std::string &message() const noexcept { return failure_.message; }
    /// Throws gcfseg::Error (aborts under -fno-exceptions) when the call failed.
    void value() const {
        if (!ok()) detail::raise(failure_);
    }

private:
    detail::Failure failure_;
};

namespace detail {
inline Result<void> status_result(gcfseg_status status) {
    if (status == GCFSEG_OK) return {};
    return failure_of(status);
}
} // namespace detail

// ---------------------------------------------------------------------------------------------
// Parameters and results
// ---------------------------------------------------------------------------------------------

/// Values of FiedlerParams::weights (gcfseg_weights).
enum class Weights : std::uint32_t {
    Unit = GCFSEG_WEIGHTS_UNIT,           ///< w_ij = 1: the paper's topology-only Laplacian
    Cotangent = GCFSEG_WEIGHTS_COTANGENT, ///< cotangent weights, lumped mass
    /// the GCF metric's affinity on edges: needs compute_gcf_metric (or gcf_segment) on the
    /// handle first, NotReady before
    Gcf = GCFSEG_WEIGHTS_GCF,
};

/// Values of FiedlerParams::filter (gcfseg_profile_filter).
enum class ProfileFilter : std::uint32_t {
    AbsoluteThenAverage = GCFSEG_FILTER_ABSOLUTE_THEN_AVERAGE, ///< the paper as written
    AverageThenAbsolute = GCFSEG_FILTER_AVERAGE_THEN_ABSOLUTE,
};

/// Which elements labels() returns.
enum class Element : std::uint32_t { Vertex = GCFSEG_VERTEX, Face = GCFSEG_FACE };

/// Label of vertices that belong to no segment (unreferenced vertices).
constexpr std::uint32_t no_label = GCFSEG_NO_LABEL;

/// Parameters of fiedler_segment and fiedler_refine. The defaults are the C defaults (a test
/// checks them against gcfseg_fiedler_params_default); gcfseg.h documents each field.
struct FiedlerParams {
    std::uint32_t k = 3;                  ///< segments per connected component; 0: chosen from the profile (automatic k)
    Weights weights = Weights::Unit;
    double window = 0.05;                 ///< moving-average window, fraction in (0, 1)
    std::vector<double> thresholds;       ///< interactive mode: cut at these Fiedler values
    bool split_connected = false;         ///< split segments into edge-connected pieces
    ProfileFilter filter = ProfileFilter::AbsoluteThenAverage;
};

/// Values of GcfParams::initial_metric (gcfseg_initial_metric): the distance the flow starts from.
enum class InitialMetric : std::uint32_t {
    Heat = GCFSEG_METRIC_HEAT,           ///< geodesic distance by the heat method (the default)
    Dijkstra = GCFSEG_METRIC_DIJKSTRA,   ///< shortest paths along edges
    Euclidean = GCFSEG_METRIC_EUCLIDEAN, ///< straight-line distance
    Gps = GCFSEG_METRIC_GPS,             ///< GPS distance (Laplace eigenfunctions)
};

/// Values of GcfParams::mode (gcfseg_metric_mode).
enum class MetricMode : std::uint32_t {
    Auto = GCFSEG_MODE_AUTO,         ///< exact up to 1500 vertices per component, landmarks above
    Exact = GCFSEG_MODE_EXACT,       ///< every vertex a source (8 n^2 bytes per component)
    Landmark = GCFSEG_MODE_LANDMARK, ///< farthest-point landmarks, Nystrom extension
};

namespace detail {
/// The library's GCF defaults, by the sized function with this header's sizeof (the macro
/// gcfseg_gcf_params_default). A library with a shorter struct fills only its part; the rest
/// stays zero (which the library then never reads).
inline gcfseg_gcf_params gcf_defaults() noexcept {
    gcfseg_gcf_params c{};
    c.struct_size = sizeof c;
    (void)gcfseg_gcf_params_default(&c); // fails only for NULL or a size below struct_size's
    return c;
}
} // namespace detail

/// Parameters of compute_gcf_metric, gcf_segment and gcf_distance: the fields of
/// gcfseg_gcf_params (gcfseg.h documents each) without struct_size, enums typed. A default
/// GcfParams holds the library's defaults (gcfseg_gcf_params_default, called by the
/// constructor); set fields directly or chain the with_ setters:
///     auto p = gcfseg::GcfParams().with_k(3).with_mode(gcfseg::MetricMode::Landmark);
struct GcfParams {
    std::uint32_t k;                 ///< segments per connected component; 0 (default): automatic
    InitialMetric initial_metric;    ///< default Heat
    MetricMode mode;                 ///< default Auto
    std::uint32_t landmarks;         ///< per component in landmark mode; 0: 64
    std::uint32_t iterations;        ///< flow steps (default 100); 0: the initial metric
    std::uint32_t threads;           ///< worker threads, 0: all cores; results do not depend on it
    std::uint32_t dims;              ///< spectral embedding dimension; 0: k
    std::uint32_t restarts;          ///< k-means runs; 0: 50
    bool split_connected;            ///< split segments into edge-connected pieces
    double time_step;                ///< fraction of the component's area (default 0.01), > 0
    double tolerance;                ///< early stop, relative to the initial range; 0: every step
    double feature_weight;           ///< curvature stopping weight, 0 = off
    double sigma;                    ///< affinity width in mesh units; 0: per component, automatic
    std::uint64_t seed;              ///< k-means seeding; same seed, same labels
    /// Landmark mode: larger components run their flows on a remesh of about this many
    /// vertices; 0: 4000; UINT32_MAX: never (the mesh itself); otherwise >= 200.
    std::uint32_t flow_vertices;

    /// The library's defaults.
    GcfParams() : GcfParams(detail::gcf_defaults()) {}
    /// The values of a C struct (fields beyond its struct_size keep the library's defaults).
    explicit GcfParams(const gcfseg_gcf_params &c)
        : k(c.k), initial_metric(static_cast<InitialMetric>(c.initial_metric)),
          mode(static_cast<MetricMode>(c.mode)), landmarks(c.landmarks),
          iterations(c.iterations), threads(c.threads), dims(c.dims), restarts(c.restarts),
          split_connected(c.split_connected != 0), time_step(c.time_step),
          tolerance(c.tolerance), feature_weight(c.feature_weight), sigma(c.sigma),
          seed(c.seed), flow_vertices(c.flow_vertices) {}

    /// The C struct: the library's defaults first (so fields a newer library appends keep
    /// their defaults), then these values.
    gcfseg_gcf_params to_c() const noexcept {
        gcfseg_gcf_params c = detail::gcf_defaults();
        c.k = k;
        c.initial_metric = static_cast<std::uint32_t>(initial_metric);
        c.mode = static_cast<std::uint32_t>(mode);
        c.landmarks = landmarks;
        c.iterations = iterations;
        c.threads = threads;
        c.dims = dims;
        c.restarts = restarts;
        c.split_connected = split_connected ? 1u : 0u;
        c.time_step = time_step;
        c.tolerance = tolerance;
        c.feature_weight = feature_weight;
        c.sigma = sigma;
        c.seed = seed;
        c.flow_vertices = flow_vertices;
        return c;
    }

    // Chainable setters, one per field.
    GcfParams &with_k(std::uint32_t v) { k = v; return *this; }
    GcfParams &with_initial_metric(InitialMetric v) { initial_metric = v; return *this; }
    GcfParams &with_mode(MetricMode v) { mode = v; return *this; }
    GcfParams &with_landmarks(std::uint32_t v) { landmarks = v; return *this; }
    GcfParams &with_iterations(std::uint32_t v) { iterations = v; return *this; }
    GcfParams &with_threads(std::uint32_t v) { threads = v; return *this; }
    GcfParams &with_dims(std::uint32_t v) { dims = v; return *this; }
    GcfParams &with_restarts(std::uint32_t v) { restarts = v; return *this; }
    GcfParams &with_split_connected(bool v) { split_connected = v; return *this; }
    GcfParams &with_time_step(double v) { time_step = v; return *this; }
    GcfParams &with_tolerance(double v) { tolerance = v; return *this; }
    GcfParams &with_feature_weight(double v) { feature_weight = v; return *this; }
    GcfParams &with_sigma(double v) { sigma = v; return *this; }
    GcfParams &with_seed(std::uint64_t v) { seed = v; return *this; }
    GcfParams &with_flow_vertices(std::uint32_t v) { flow_vertices = v; return *this; }
};

/// What a mesh is made of (gcfseg_mesh_stats without struct_size).
struct MeshInfo {
    std::size_t n_vertices = 0, n_faces = 0, n_edges = 0, n_components = 0;
    std::size_t n_boundary_edges = 0, n_nonmanifold_edges = 0, n_nonmanifold_vertices = 0;
    std::size_t n_degenerate_faces = 0, n_duplicate_faces = 0, n_unreferenced_vertices = 0;
    double surface_area = 0, bbox_diagonal = 0;
};

/// The Fiedler profile of one component (the paper's Fig. 8); gcfseg.h documents each field.
/// The per-vertex vectors have one entry per vertex of the component, the cut vectors one
/// per cut.
struct FiedlerProfile {
    std::size_t window = 0; ///< moving-average window, in vertices
    double lambda2 = 0, lambda3 = 0;
    std::uint32_t multiplicity = 0;
    std::vector<std::uint32_t> vertices; ///< global vertex ids in increasing Fiedler value
    std::vector<double> sorted, second_diff, filtered;
    std::vector<std::uint32_t> cut_positions;
    std::vector<double> thresholds;
};

/// The evidence behind the k of one component of the last GCF segmentation
/// (gcfseg_gcf_spectrum; gcfseg.h documents the rule): the largest eigenvalues of N, largest
/// first, and the gap after each; eigengap_k is the k in 2 .. max_k with the largest
/// gaps[k - 1], automatic_k the segments k = 0 left (0 after a given k), k the clusters asked
/// for on this component.
struct GcfSpectrum {
    std::size_t n_vertices = 0;
    std::size_t automatic_k = 0;
    std::size_t eigengap_k = 0;
    std::size_t k = 0;
    std::size_t max_k = 0;
    double epsilon = 0;
    std::vector<double> eigenvalues, gaps;
};

/// The counts and candidate cuts of one component's Fiedler profile, ranked
/// (gcfseg_fiedler_peaks; the first k - 1 are the cuts for k segments): automatic_k the
/// segments k = 0 left (0 after a given k), peak_rule_k the paper's peak rule's count.
struct FiedlerPeaks {
    double level = 0, floor_ratio = 0, gap_ratio = 0;
    std::size_t automatic_k = 0;
    std::size_t peak_rule_k = 0;
    std::vector<std::uint32_t> positions; ///< into the sorted profile arrays
    std::vector<double> prominences;      ///< non-increasing
};

/// One segment as a mesh of its own (gcfseg_segment_mesh): the caller's vertex and face ids
/// of its local vertices and faces, and 3 local vertex indices per face.
struct SegmentMesh {
    std::vector<std::uint32_t> vertices, faces, triangles;
};

/// One cut curve between segments labels[0] < labels[1] (gcfseg_boundaries): vertex ids in
/// order; a closed curve's last vertex joins its first (not repeated).
struct Boundary {
    std::array<std::uint32_t, 2> labels{};
    bool closed = false;
    std::vector<std::uint32_t> points;
};

/// The Princeton benchmark's measures between two face labelings (gcfseg_quality).
struct Quality {
    double rand_index_error = 0, hamming_distance = 0, missing_rate = 0, false_alarm_rate = 0;
    double gce = 0, lce = 0, cut_discrepancy = 0, average_radius = 0;
    std::size_t n_segments_a = 0, n_segments_b = 0, n_cut_vertices_a = 0, n_cut_vertices_b = 0;
};

/// A handle's mesh (gcfseg_mesh_get_geometry): 3 doubles per vertex, 3 indices per face; what
/// isotropic_remesh made, for instance.
struct Geometry {
    std::vector<double> positions;
    std::vector<std::uint32_t> triangles;
};

/// A progress callable: bool(float fraction, const char *stage); false cancels.
using ProgressFunction = std::function<bool(float fraction, const char *stage)>;

namespace detail {
/// The C parameters of p: the library's defaults first (so fields a newer library appends
/// keep their defaults), then p's values. The thresholds point into p, which must outlive
/// the call.
inline gcfseg_fiedler_params to_c(const FiedlerParams &p) {
    gcfseg_fiedler_params c;
    gcfseg_fiedler_params_default(&c);
    c.k = p.k;
    c.weights = static_cast<std::uint32_t>(p.weights);
    c.window = p.window;
    c.thresholds = p.thresholds.empty() ? nullptr : p.thresholds.data();
    c.n_thresholds = p.thresholds.size();
    c.split_connected = p.split_connected ? 1u : 0u;
    c.filter = static_cast<std::uint32_t>(p.filter);
    return c;
}

/// The callable and an exception it threw, at a fixed address: the C library keeps a
/// pointer to it, so it lives on the heap and moves with the Mesh without moving itself.
struct ProgressState {
    ProgressFunction function;
    /// The callable cancelled (returned false or threw) during the running call: the library
    /// may report once more before it stops (the GCF flow's worker threads finish their
    /// step), and those reports are answered false without calling the callable again.
    /// Reset when the call returns.
    bool stopped = false;
#if GCFSEG_HPP_EXCEPTIONS
    std::exception_ptr exception;
#endif
};

/// The C callback: calls the callable; an exception it throws is kept and cancels the call
/// (it must not unwind through the Rust frames that called us).
inline bool progress_trampoline(void *user_data, float fraction, const char *stage) noexcept {
    auto *state = static_cast<ProgressState *>(user_data);
    if (state->stopped) return false;
#if GCFSEG_HPP_EXCEPTIONS
    try {
        state->stopped = !state->function(fraction, stage ? stage : "");
    } catch (...) {
        state->exception = std::current_exception();
        state->stopped = true;
    }
#else
    state->stopped = !state->function(fraction, stage ? stage : "");
#endif
    return !state->stopped;
}

/// Any callable as a ProgressFunction; one that cannot be copied (a lambda owning a
/// unique_ptr) is shared instead, since std::function needs copies.
template <class F>
ProgressFunction to_progress_function(F &&callable) {
    using Callable = typename std::decay<F>::type;
    static_assert(std::is_invocable_r<bool, Callable &, float, const char *>::value,
                  "a progress callable is bool(float fraction, const char *stage)");
    if constexpr (std::is_copy_constructible<Callable>::value) {
        return ProgressFunction(std::forward<F>(callable));
    } else {
        auto shared = std::make_shared<Callable>(std::forward<F>(callable));
        return [shared](float fraction, const char *stage) { return (*shared)(fraction, stage); };
    }
}

/// After a call: ends its cancellation, and rethrows what the callable threw during it, if
/// anything.
inline void rethrow_progress_exception(ProgressState *state) {
    if (state) state->stopped = false;
#if GCFSEG_HPP_EXCEPTIONS
    if (state && state->exception) {
        std::exception_ptr e = std::move(state->exception);
        state->exception = nullptr;
        std::rethrow_exception(e);
    }
#else
    (void)state;
#endif
}

inline Result<void> check_abi() {
    if (gcfseg_abi_version() == GCFSEG_ABI_VERSION) return {};
    return Failure{Status::AbiMismatch,
                   "libgcfseg has ABI version " + std::to_string(gcfseg_abi_version()) +
                       ", gcfseg.h (compiled in) has " + std::to_string(GCFSEG_ABI_VERSION)};
}

inline Failure wrapper_failure(Status status, std::string message) {
    return Failure{status, std::move(message)};
}
} // namespace detail

namespace detail {
/// `v` resized to `n` elements, as the array a two-call C getter fills.
template <class T> T *sized(std::vector<T> &v, std::size_t n) {
    v.resize(n);
    return v.data();
}

/// The C two-call pattern: `get(&c)` fills the scalars and sizes of a zeroed `c`, `attach(c)`
/// sizes the caller's vectors and points `c`'s arrays and capacities at them, and `get(&c)`
/// then fills the arrays.
template <class C, class Get, class Attach>
gcfseg_status get_sized(C &c, Get get, Attach attach) {
    c = C{};
    c.struct_size = sizeof c;
    gcfseg_status status = get(&c);
    if (status != GCFSEG_OK) return status;
    attach(c);
    return get(&c);
}

/// The library's remeshing defaults, by the sized function with this header's sizeof (the
/// macro gcfseg_remesh_params_default).
inline gcfseg_remesh_params remesh_defaults() noexcept {
    gcfseg_remesh_params c{};
    c.struct_size = sizeof c;
    (void)gcfseg_remesh_params_default(&c); // fails only for NULL or a size below struct_size's
    return c;
}
} // namespace detail

/// Parameters of isotropic_remesh and the homogenised segmentations: the fields of
/// gcfseg_remesh_params without struct_size. A default RemeshParams holds the library's
/// defaults (target length 0 = automatic, 10 rounds, features above 30 degrees).
struct RemeshParams {
    double target_edge_length;  ///< L in mesh units; 0: the library's default
    std::uint32_t iterations;   ///< split, collapse, flip, relax, project rounds, >= 1
    double feature_angle_deg;   ///< sharper dihedral angles (and borders) are kept, in [0, 180]

    RemeshParams() : RemeshParams(detail::remesh_defaults()) {}
    explicit RemeshParams(const gcfseg_remesh_params &c)
        : target_edge_length(c.target_edge_length), iterations(c.iterations),
          feature_angle_deg(c.feature_angle_deg) {}

    gcfseg_remesh_params to_c() const noexcept {
        gcfseg_remesh_params c = detail::remesh_defaults();
        c.target_edge_length = target_edge_length;
        c.iterations = iterations;
        c.feature_angle_deg = feature_angle_deg;
        return c;
    }

    RemeshParams &with_target_edge_length(double v) { target_edge_length = v; return *this; }
    RemeshParams &with_iterations(std::uint32_t v) { iterations = v; return *this; }
    RemeshParams &with_feature_angle_deg(double v) { feature_angle_deg = v; return *this; }
};

// ---------------------------------------------------------------------------------------------
// The mesh handle
// ---------------------------------------------------------------------------------------------

/// Owns a gcfseg_mesh: a copy of the caller's mesh and the results computed on it.
/// Move-only; a moved-from Mesh holds no handle (valid() is false) and may only be destroyed,
/// assigned to, or asked valid().
class Mesh {
public:
    /// Checked constructors (throw gcfseg::Error). positions: n_vertices xyz triples,
    /// triangles: n_triangles index triples; both are copied.
#if GCFSEG_HPP_EXCEPTIONS
    Mesh(const double *positions, std::size_t n_vertices, const std::uint32_t *triangles,
         std::size_t n_triangles)
        : Mesh(create(positions, n_vertices, triangles, n_triangles).value()) {}
    Mesh(const float *positions, std::size_t n_vertices, const std::uint32_t *triangles,
         std::size_t n_triangles)
        : Mesh(create(positions, n_vertices, triangles, n_triangles).value()) {}
    /// Flat arrays: 3 coordinates per vertex, 3 indices per triangle.
    Mesh(const std::vector<double> &positions, const std::vector<std::uint32_t> &triangles)
        : Mesh(create(positions, triangles).value()) {}
    Mesh(const std::vector<float> &positions, const std::vector<std::uint32_t> &triangles)
        : Mesh(create(positions, triangles).value()) {}
#endif

    /// Non-throwing constructors.
    static Result<Mesh> create(const double *positions, std::size_t n_vertices,
                               const std::uint32_t *triangles, std::size_t n_triangles) {
        return create_with(gcfseg_mesh_new, positions, n_vertices, triangles, n_triangles);
    }
    static Result<Mesh> create(const float *positions, std::size_t n_vertices,
                               const std::uint32_t *triangles, std::size_t n_triangles) {
        return create_with(gcfseg_mesh_new_float, positions, n_vertices, triangles, n_triangles);
    }
    template <class Scalar>
    static Result<Mesh> create(const std::vector<Scalar> &positions,
                               const std::vector<std::uint32_t> &triangles) {
        static_assert(std::is_same<Scalar, double>::value || std::is_same<Scalar, float>::value,
                      "positions are doubles or floats");
        if (positions.size() % 3 != 0 || triangles.size() % 3 != 0)
            return detail::wrapper_failure(
                Status::InvalidMesh, "positions has " + std::to_string(positions.size()) +
                                         " values and triangles " +
                                         std::to_string(triangles.size()) +
                                         ": both must be multiples of 3");
        return create(positions.data(), positions.size() / 3, triangles.data(),
                      triangles.size() / 3);
    }

    Mesh(Mesh &&other) noexcept
        : handle_(std::exchange(other.handle_, nullptr)),
          n_vertices_(other.n_vertices_), n_faces_(other.n_faces_),
          progress_(std::move(other.progress_)) {}
    Mesh &operator=(Mesh &&other) noexcept {
        if (this != &other) {
            gcfseg_mesh_free(handle_);
            handle_ = std::exchange(other.handle_, nullptr);
            n_vertices_ = other.n_vertices_;
            n_faces_ = other.n_faces_;
            progress_ = std::move(other.progress_);
        }
        return *this;
    }
    Mesh(const Mesh &) = delete;
    Mesh &operator=(const Mesh &) = delete;
    ~Mesh() { gcfseg_mesh_free(handle_); }

    bool valid() const noexcept { return handle_ != nullptr; }
    /// The C handle, still owned by this Mesh (for C functions the wrapper lacks).
    gcfseg_mesh *handle() const noexcept { return handle_; }
    std::size_t n_vertices() const noexcept { return n_vertices_; }
    std::size_t n_faces() const noexcept { return n_faces_; }

    // -- settings ------------------------------------------------------------------------------

    /// Calls `callable(fraction, stage)` during later long calls; returning false cancels.
    /// Fails with Busy when called from inside the callback of a running call.
    template <class F>
    Result<void> try_set_progress(F &&callable) {
        auto state = std::make_unique<detail::ProgressState>();
        state->function = detail::to_progress_function(std::forward<F>(callable));
        // Replace the stored callable only once the library uses the new one: a refused
        // call (Busy, from inside the running callback) must not destroy the running one.
        Result<void> r = detail::status_result(
            gcfseg_mesh_set_progress(handle_, detail::progress_trampoline, state.get()));
        if (r) progress_ = std::move(state);
        return r;
    }
    Result<void> try_clear_progress() {
        Result<void> r = detail::status_result(gcfseg_mesh_set_progress(handle_, nullptr, nullptr));
        if (r) progress_.reset();
        return r;
    }
    /// Bounds the memory of one computation, in bytes (0: the default, 4 GiB); larger work
    /// fails with TooLarge before allocating.
    Result<void> try_set_memory_limit(std::uint64_t bytes) {
        return detail::status_result(gcfseg_mesh_set_memory_limit(handle_, bytes));
    }

    // -- Fiedler segmentation -------------------------------------------------------------------

    /// Segments the mesh by its Fiedler vector; results replace those of earlier calls (on
    /// failure the earlier results stay).
    Result<void> try_fiedler_segment(const FiedlerParams &params = {}) {
        gcfseg_fiedler_params c = detail::to_c(params);
        return finish_long_call(gcfseg_fiedler_segment(handle_, &c));
    }
    /// Divide and conquer: cuts one segment again (piece 0 keeps its id, the others are
    /// appended); the profile and Fiedler vector then describe that segment.
    Result<void> try_fiedler_refine(std::uint32_t segment, const FiedlerParams &params = {}) {
        gcfseg_fiedler_params c = detail::to_c(params);
        return finish_long_call(gcfseg_fiedler_refine(handle_, segment, &c));
    }

    // -- GCF method -----------------------------------------------------------------------------

    /// Computes the GCF metric and keeps it in the handle (for gcf_segment and Weights::Gcf);
    /// fields that do not change the metric (k, sigma, dims, restarts, seed, split_connected,
    /// threads) are ignored. The long computation: reports progress, can be cancelled; on
    /// failure the earlier metric stays.
    Result<void> try_compute_gcf_metric(const GcfParams &params = {}) {
        const gcfseg_gcf_params c = params.to_c();
        return finish_long_call(gcfseg_compute_gcf_metric(handle_, &c));
    }
    /// Segments by the GCF metric (computed first unless the handle holds one with the same
    /// metric parameters): k segments per component. The labels then come from face_labels()
    /// and vertex_labels() as after fiedler_segment; fiedler_refine can refine them.
    Result<void> try_gcf_segment(const GcfParams &params = {}) {
        const gcfseg_gcf_params c = params.to_c();
        return finish_long_call(gcfseg_gcf_segment(handle_, &c));
    }
    /// One evolved distance field r(source, .), one value per vertex (+inf outside the
    /// source's component and on unreferenced vertices); needs no stored metric and changes
    /// nothing in the handle.
    Result<std::vector<double>> try_gcf_distance(std::uint32_t source,
                                                 const GcfParams &params = {}) const {
        const gcfseg_gcf_params c = params.to_c();
        std::vector<double> out(n_vertices_);
        Result<void> r = finish_long_call(
            gcfseg_gcf_distance(handle_, source, &c, out.data(), out.size()));
        if (!r) return detail::Failure{r.status(), r.message()};
        return out;
    }

    // -- homogenising ---------------------------------------------------------------------------

    /// A new Mesh, this one remeshed isotropically (gcfseg_isotropic_remesh); progress goes to
    /// this Mesh's callable (the remesher's stages), a cancel gives Cancelled and no mesh.
    Result<Mesh> try_isotropic_remesh(const RemeshParams &params = {}) const {
        const gcfseg_remesh_params c = params.to_c();
        gcfseg_mesh *out = nullptr;
        Result<void> r = finish_long_call(gcfseg_isotropic_remesh(handle_, &c, &out));
        if (!r) return detail::Failure{r.status(), r.message()};
        gcfseg_mesh_stats s{};
        s.struct_size = sizeof s;
        gcfseg_status status = gcfseg_mesh_info(out, &s);
        if (status != GCFSEG_OK) {
            Result<Mesh> failure = detail::failure_of(status);
            gcfseg_mesh_free(out);
            return failure;
        }
        return Mesh(out, s.n_vertices, s.n_faces);
    }
    /// The Fiedler segmentation of the remeshed mesh, labels carried back to this one
    /// (gcfseg_fiedler_segment_homogenised): face_labels(), vertex_labels() and
    /// fiedler_vector() (interpolated) then describe this mesh; there is no profile
    /// (fiedler_component_count() is 0).
    Result<void> try_fiedler_segment_homogenised(const FiedlerParams &params = {},
                                                 const RemeshParams &remesh = {}) {
        gcfseg_fiedler_params c = detail::to_c(params);
        const gcfseg_remesh_params r = remesh.to_c();
        return finish_long_call(gcfseg_fiedler_segment_homogenised(handle_, &c, &r));
    }
    /// The GCF segmentation of the remeshed mesh, labels carried back to this one
    /// (gcfseg_gcf_segment_homogenised). The remeshed mesh's metric is not kept: a metric this
    /// handle holds stays as it was (without one, Weights::Gcf stays NotReady).
    Result<void> try_gcf_segment_homogenised(const GcfParams &params = {},
                                             const RemeshParams &remesh = {}) {
        const gcfseg_gcf_params c = params.to_c();
        const gcfseg_remesh_params r = remesh.to_c();
        return finish_long_call(gcfseg_gcf_segment_homogenised(handle_, &c, &r));
    }

    // -- results --------------------------------------------------------------------------------

    Result<MeshInfo> try_info() const {
        gcfseg_mesh_stats s{};
        s.struct_size = sizeof s;
        gcfseg_status status = gcfseg_mesh_info(handle_, &s);
        if (status != GCFSEG_OK) return detail::failure_of(status);
        return MeshInfo{s.n_vertices,          s.n_faces,
                        s.n_edges,             s.n_components,
                        s.n_boundary_edges,    s.n_nonmanifold_edges,
                        s.n_nonmanifold_vertices, s.n_degenerate_faces,
                        s.n_duplicate_faces,   s.n_unreferenced_vertices,
                        s.surface_area,        s.bbox_diagonal};
    }
    Result<std::size_t> try_segment_count() const {
        std::size_t count = 0;
        gcfseg_status status = gcfseg_segment_count(handle_, &count);
        if (status != GCFSEG_OK) return detail::failure_of(status);
        return count;
    }
    /// One label per vertex (no_label for unreferenced vertices) or per face.
    Result<std::vector<std::uint32_t>> try_labels(Element element) const {
        std::vector<std::uint32_t> out(element == Element::Vertex ? n_vertices_ : n_faces_);
        gcfseg_status status = gcfseg_get_labels(handle_, static_cast<std::uint32_t>(element),
                                                 out.data(), out.size());
        if (status != GCFSEG_OK) return detail::failure_of(status);
        return out;
    }
    Result<std::vector<std::uint32_t>> try_vertex_labels() const { return try_labels(Element::Vertex); }
    Result<std::vector<std::uint32_t>> try_face_labels() const { return try_labels(Element::Face); }
    /// The Fiedler value of every vertex (NaN where the last segmentation did not reach).
    Result<std::vector<double>> try_fiedler_vector() const {
        std::vector<double> out(n_vertices_);
        gcfseg_status status = gcfseg_get_fiedler_vector(handle_, out.data(), out.size());
        if (status != GCFSEG_OK) return detail::failure_of(status);
        return out;
    }
    /// The valid `component` arguments of fiedler_profile: 0 .. count - 1.
    Result<std::size_t> try_fiedler_component_count() const {
        std::size_t count = 0;
        gcfseg_status status = gcfseg_fiedler_component_count(handle_, &count);
        if (status != GCFSEG_OK) return detail::failure_of(status);
        return count;
    }
    Result<FiedlerProfile> try_fiedler_profile(std::size_t component) const {
        gcfseg_fiedler_profile c;
        FiedlerProfile p;
        gcfseg_status status = detail::get_sized(
            c, [&](gcfseg_fiedler_profile *q) { return gcfseg_get_fiedler_profile(handle_, component, q); },
            [&](gcfseg_fiedler_profile &q) {
                q.capacity = q.n_vertices;
                q.cut_capacity = q.n_cuts;
                q.vertices = detail::sized(p.vertices, q.n_vertices);
                q.sorted = detail::sized(p.sorted, q.n_vertices);
                q.second_diff = detail::sized(p.second_diff, q.n_vertices);
                q.filtered = detail::sized(p.filtered, q.n_vertices);
                q.cut_positions = detail::sized(p.cut_positions, q.n_cuts);
                q.thresholds = detail::sized(p.thresholds, q.n_cuts);
            });
        if (status != GCFSEG_OK) return detail::failure_of(status);
        p.window = c.window;
        p.lambda2 = c.lambda2;
        p.lambda3 = c.lambda3;
        p.multiplicity = c.multiplicity;
        return p;
    }

    /// The warnings of the last segmentation call (fiedler_segment, fiedler_refine,
    /// gcf_segment, their _homogenised forms): empty when it did as asked, and after a failed
    /// call; other calls leave them. Best effort: a k above what the mesh allows (the vertex
    /// count, the separated maxima of a Fiedler profile, the distinct points of a GCF
    /// embedding) is no failure: the call succeeds with the most segments the mesh allows and
    /// a warning says so ("k = 200 is more than the mesh allows: ...; segmented with k = 12").
    /// Busy when another thread's call on this handle runs (or replaced them) meanwhile.
    Result<std::vector<std::string>> try_warnings() const {
        std::size_t count = 0;
        gcfseg_status status = gcfseg_warning_count(handle_, &count);
        if (status != GCFSEG_OK) return detail::failure_of(status);
        std::vector<std::string> out;
        out.reserve(count);
        for (std::size_t i = 0; i < count; ++i) {
            // Two calls, like last_error_message; 0: none (busy, or another call's count).
            const std::size_t length = gcfseg_get_warning(handle_, i, nullptr, 0);
            std::string text(length, '\0');
            if (length == 0 || gcfseg_get_warning(handle_, i, &text[0], length + 1) != length)
                return detail::Failure{Status::Busy, "the warnings changed while being read "
                                                     "(another call on this mesh): " +
                                                         last_error_message()};
            out.push_back(std::move(text));
        }
        return out;
    }

    /// The ranked candidate cuts of `component` of the last Fiedler segmentation, whatever its
    /// k (compare a given k with the automatic one).
    Result<FiedlerPeaks> try_fiedler_peaks(std::size_t component) const {
        gcfseg_fiedler_peaks c;
        FiedlerPeaks p;
        gcfseg_status status = detail::get_sized(
            c, [&](gcfseg_fiedler_peaks *q) { return gcfseg_get_fiedler_peaks(handle_, component, q); },
            [&](gcfseg_fiedler_peaks &q) {
                q.capacity = q.n_peaks;
                q.positions = detail::sized(p.positions, q.n_peaks);
                q.prominences = detail::sized(p.prominences, q.n_peaks);
            });
        if (status != GCFSEG_OK) return detail::failure_of(status);
        p.level = c.level;
        p.floor_ratio = c.floor_ratio;
        p.gap_ratio = c.gap_ratio;
        p.automatic_k = c.automatic_k;
        p.peak_rule_k = c.peak_rule_k;
        return p;
    }

    /// Segment `segment` of the last segmentation (Fiedler or GCF) as a mesh of its own: to
    /// export it, take positions of `vertices` from the caller's mesh (or geometry()).
    Result<SegmentMesh> try_segment_mesh(std::uint32_t segment) const {
        gcfseg_segment_mesh c;
        SegmentMesh m;
        gcfseg_status status = detail::get_sized(
            c, [&](gcfseg_segment_mesh *q) { return gcfseg_get_segment_mesh(handle_, segment, q); },
            [&](gcfseg_segment_mesh &q) {
                q.vertex_capacity = q.n_vertices;
                q.face_capacity = q.n_faces;
                q.vertices = detail::sized(m.vertices, q.n_vertices);
                q.faces = detail::sized(m.faces, q.n_faces);
                q.triangles = detail::sized(m.triangles, 3 * q.n_faces);
            });
        if (status != GCFSEG_OK) return detail::failure_of(status);
        return m;
    }

    /// Every cut curve of the last segmentation (none for one segment).
    Result<std::vector<Boundary>> try_boundaries() const {
        gcfseg_boundaries c;
        std::vector<std::uint32_t> labels, closed, points;
        std::vector<std::size_t> counts;
        gcfseg_status status = detail::get_sized(
            c, [&](gcfseg_boundaries *q) { return gcfseg_get_boundaries(handle_, q); },
            [&](gcfseg_boundaries &q) {
                q.curve_capacity = q.n_curves;
                q.point_capacity = q.n_points;
                q.labels = detail::sized(labels, 2 * q.n_curves);
                q.closed = detail::sized(closed, q.n_curves);
                q.point_counts = detail::sized(counts, q.n_curves);
                q.points = detail::sized(points, q.n_points);
            });
        if (status != GCFSEG_OK) return detail::failure_of(status);
        std::vector<Boundary> out(c.n_curves);
        std::size_t first = 0;
        for (std::size_t i = 0; i < out.size(); ++i) {
            out[i].labels = {labels[2 * i], labels[2 * i + 1]};
            out[i].closed = closed[i] != 0;
            out[i].points.assign(points.begin() + static_cast<std::ptrdiff_t>(first),
                                 points.begin() + static_cast<std::ptrdiff_t>(first + counts[i]));
            first += counts[i];
        }
        return out;
    }

    /// The Princeton benchmark's measures between two labelings of this mesh's faces: `a`
    /// under test, `b` the reference (ground truth). Needs no segmentation.
    Result<Quality> try_compare_segmentations(const std::vector<std::uint32_t> &a,
                                              const std::vector<std::uint32_t> &b) const {
        if (a.size() != n_faces_ || b.size() != n_faces_)
            return detail::Failure{Status::InvalidArgument,
                                   std::to_string(a.size()) + " and " + std::to_string(b.size()) +
                                       " labels for a mesh of " + std::to_string(n_faces_) +
                                       " faces"};
        gcfseg_quality c{};
        c.struct_size = sizeof c;
        gcfseg_status status = gcfseg_compare_segmentations(handle_, a.data(), b.data(), n_faces_, &c);
        if (status != GCFSEG_OK) return detail::failure_of(status);
        return Quality{c.rand_index_error, c.hamming_distance, c.missing_rate, c.false_alarm_rate,
                       c.gce,              c.lce,              c.cut_discrepancy, c.average_radius,
                       c.n_segments_a,     c.n_segments_b,     c.n_cut_vertices_a,
                       c.n_cut_vertices_b};
    }

    /// The handle's vertices and triangles (a remeshed Mesh's are new).
    Result<Geometry> try_geometry() const {
        Geometry g;
        g.positions.resize(3 * n_vertices_);
        g.triangles.resize(3 * n_faces_);
        gcfseg_status status = gcfseg_mesh_get_geometry(handle_, g.positions.data(), g.positions.size(),
                                                        g.triangles.data(), g.triangles.size());
        if (status != GCFSEG_OK) return detail::failure_of(status);
        return g;
    }

    /// Components of the last GCF segmentation (the valid `component` arguments of
    /// gcf_spectrum); NotReady unless the last segmentation is a gcf_segment.
    Result<std::size_t> try_gcf_component_count() const {
        std::size_t count = 0;
        gcfseg_status status = gcfseg_gcf_component_count(handle_, &count);
        if (status != GCFSEG_OK) return detail::failure_of(status);
        return count;
    }
    /// The eigenvalues, gaps and counts of one component of the last GCF segmentation,
    /// whatever its k.
    Result<GcfSpectrum> try_gcf_spectrum(std::size_t component) const {
        gcfseg_gcf_spectrum c;
        GcfSpectrum s;
        gcfseg_status status = detail::get_sized(
            c, [&](gcfseg_gcf_spectrum *q) { return gcfseg_get_gcf_spectrum(handle_, component, q); },
            [&](gcfseg_gcf_spectrum &q) {
                q.capacity = q.n_eigenvalues;
                q.eigenvalues = detail::sized(s.eigenvalues, q.n_eigenvalues);
                q.gaps = detail::sized(s.gaps, q.n_eigenvalues);
            });
        if (status != GCFSEG_OK) return detail::failure_of(status);
        s.n_vertices = c.n_vertices;
        s.automatic_k = c.automatic_k;
        s.eigengap_k = c.eigengap_k;
        s.k = c.k;
        s.max_k = c.max_k;
        s.epsilon = c.epsilon;
        return s;
    }

#if GCFSEG_HPP_EXCEPTIONS
    // -- the throwing forms: the try_ forms' value(), named without try_ -----------------------
    template <class F>
    void set_progress(F &&callable) { try_set_progress(std::forward<F>(callable)).value(); }
    void clear_progress() { try_clear_progress().value(); }
    void set_memory_limit(std::uint64_t bytes) { try_set_memory_limit(bytes).value(); }
    void fiedler_segment(const FiedlerParams &params = {}) { try_fiedler_segment(params).value(); }
    void fiedler_refine(std::uint32_t segment, const FiedlerParams &params = {}) {
        try_fiedler_refine(segment, params).value();
    }
    void compute_gcf_metric(const GcfParams &params = {}) { try_compute_gcf_metric(params).value(); }
    void gcf_segment(const GcfParams &params = {}) { try_gcf_segment(params).value(); }
    std::vector<double> gcf_distance(std::uint32_t source, const GcfParams &params = {}) const {
        return try_gcf_distance(source, params).value();
    }
    Mesh isotropic_remesh(const RemeshParams &params = {}) const {
        return try_isotropic_remesh(params).value();
    }
    void fiedler_segment_homogenised(const FiedlerParams &params = {},
                                     const RemeshParams &remesh = {}) {
        try_fiedler_segment_homogenised(params, remesh).value();
    }
    void gcf_segment_homogenised(const GcfParams &params = {}, const RemeshParams &remesh = {}) {
        try_gcf_segment_homogenised(params, remesh).value();
    }
    MeshInfo info() const { return try_info().value(); }
    std::size_t segment_count() const { return try_segment_count().value(); }
    std::vector<std::uint32_t> labels(Element element) const { return try_labels(element).value(); }
    std::vector<std::uint32_t> vertex_labels() const { return try_vertex_labels().value(); }
    std::vector<std::uint32_t> face_labels() const { return try_face_labels().value(); }
    std::vector<double> fiedler_vector() const { return try_fiedler_vector().value(); }
    std::size_t fiedler_component_count() const { return try_fiedler_component_count().value(); }
    FiedlerProfile fiedler_profile(std::size_t component) const {
        return try_fiedler_profile(component).value();
    }
    std::vector<std::string> warnings() const { return try_warnings().value(); }
    std::size_t gcf_component_count() const { return try_gcf_component_count().value(); }
    FiedlerPeaks fiedler_peaks(std::size_t component) const {
        return try_fiedler_peaks(component).value();
    }
    SegmentMesh segment_mesh(std::uint32_t segment) const { return try_segment_mesh(segment).value(); }
    std::vector<Boundary> boundaries() const { return try_boundaries().value(); }
    Quality compare_segmentations(const std::vector<std::uint32_t> &a,
                                  const std::vector<std::uint32_t> &b) const {
        return try_compare_segmentations(a, b).value();
    }
    Geometry geometry() const { return try_geometry().value(); }
    GcfSpectrum gcf_spectrum(std::size_t component) const {
        return try_gcf_spectrum(component).value();
    }
#endif

private:
    Mesh(gcfseg_mesh *handle, std::size_t n_vertices, std::size_t n_faces) noexcept
        : handle_(handle), n_vertices_(n_vertices), n_faces_(n_faces) {}

    template <class NewFunction, class Scalar>
    static Result<Mesh> create_with(NewFunction new_mesh, const Scalar *positions,
                                    std::size_t n_vertices, const std::uint32_t *triangles,
                                    std::size_t n_triangles) {
        Result<void> abi = detail::check_abi();
        if (!abi) return detail::Failure{abi.status(), abi.message()};
        gcfseg_mesh *handle = nullptr;
        gcfseg_status status = new_mesh(positions, n_vertices, triangles, n_triangles, &handle);
        if (status != GCFSEG_OK) return detail::failure_of(status);
        return Mesh(handle, n_vertices, n_triangles);
    }

    /// The status of a call that may have run the progress callable, after rethrowing what
    /// the callable threw (the exception explains the Cancelled status better than it does).
    Result<void> finish_long_call(gcfseg_status status) const {
        Result<void> r = detail::status_result(status);
        detail::rethrow_progress_exception(progress_.get());
        return r;
    }

    gcfseg_mesh *handle_ = nullptr;
    std::size_t n_vertices_ = 0, n_faces_ = 0;
    std::unique_ptr<detail::ProgressState> progress_;
};

} // namespace gcfseg

#endif // C++17
#endif // GCFSEG_HPP
