/*
 * gcfseg_openmesh.hpp: gcfseg on OpenMesh meshes (include only where OpenMesh is used; link
 * OpenMeshCore, or the CMake target gcfseg::openmesh). Written against OpenMesh 9.0
 * (Debian's libopenmesh-dev); it uses nothing newer than 8.0's property managers.
 *
 *   OpenMesh::TriMesh_ArrayKernelT<> om;                  // or any PolyMesh, any traits
 *   OpenMesh::IO::read_mesh(om, "bunny.off");
 *   auto converted = gcfseg::openmesh::to_gcfseg(om);     // the mesh and its TriangleMap
 *   converted.mesh.fiedler_segment(params);
 *   gcfseg::openmesh::write_segments(om, converted.mesh, converted.map);
 *   // om now has int properties "segment" on vertices and faces, and colours.
 *   gcfseg::openmesh::gcf_segment(om, gcf_params);        // the GCF method, all in one
 *   std::vector<std::string> said;                        // what a best-effort call did
 *   gcfseg::openmesh::fiedler_segment(om, params, {}, &said);   // instead (k too large)
 *   gcfseg::openmesh::gcf_distance(om, om.vertex_handle(0), gcf_params);
 *   gcfseg::openmesh::fiedler_segment_homogenised(om, params, remesh);   // remeshed first,
 *   gcfseg::openmesh::gcf_segment_homogenised(om, gcf_params, remesh);   // labels for om
 *   // om now has a double vertex property "gcf_distance" (+inf where it does not reach).
 *   auto part = gcfseg::openmesh::segment_mesh(om, converted.mesh, 0);   // export a segment:
 *   OpenMesh::IO::write_mesh(part, "segment_0.off");                    // a mesh of om's type
 *   auto curves = gcfseg::openmesh::cut_curves(om, converted.mesh);      // vertex handles
 *
 * What gcfseg is given:
 *  - vertices: every vertex handle of the mesh, by idx() (deleted ones too, until
 *    garbage_collection(): they reference no face, so they get no label);
 *  - triangles: every face that is not deleted, in idx() order, fan-triangulated from its
 *    first vertex in mesh.fv_range(face) order: a face with corners c0..c(n-1) gives the
 *    n - 2 triangles (c0, ci, ci+1), consecutively. TriangleMap records which triangles
 *    each face gave (the same rule as the gcfseg command line's file readers);
 *  - positions: mesh.point(v), converted to double (exact for float and double points).
 *
 * Face labels per original face (face_labels(), and the "segment" face property): a
 * triangle keeps gcfseg's label; a polygon takes the label covering the largest part of its
 * area among its triangles (ties and zero-area polygons: the first triangle's). Deleted
 * faces get gcfseg::no_label (written as -1).
 */
#ifndef GCFSEG_OPENMESH_HPP
#define GCFSEG_OPENMESH_HPP

#include "gcfseg.hpp"

#include <OpenMesh/Core/Mesh/PolyConnectivity.hh>
#include <OpenMesh/Core/Utils/PropertyManager.hh>
#include <OpenMesh/Core/Utils/color_cast.hh>

#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace gcfseg {
namespace openmesh {

/// Which gcfseg triangles each OpenMesh face became.
struct TriangleMap {
    /// first_triangle[f] .. first_triangle[f + 1] - 1 are the triangles of face idx f
    /// (none for a deleted face); n_faces + 1 entries.
    std::vector<std::uint32_t> first_triangle;
    /// The OpenMesh face idx of each triangle.
    std::vector<std::uint32_t> face_of_triangle;
    /// Area of each triangle (in the mesh's units), for the polygon label rule.
    std::vector<double> triangle_area;

    std::size_t n_faces() const { return first_triangle.empty() ? 0 : first_triangle.size() - 1; }
    std::size_t n_triangles() const { return face_of_triangle.size(); }
};

/// The flat arrays given to gcfseg (what to_gcfseg builds the Mesh from).
struct TriangleArrays {
    std::vector<double> positions;        ///< 3 per vertex
    std::vector<std::uint32_t> triangles; ///< 3 per triangle
    TriangleMap map;
};

/// A gcfseg::Mesh made from an OpenMesh mesh, and the map back to its faces.
struct Converted {
    gcfseg::Mesh mesh;
    TriangleMap map;
};

/// Names of the properties write_segments adds, and whether it colours.
struct WriteOptions {
    std::string vertex_property = "segment"; ///< int per vertex, -1 for no label; "" skips
    std::string face_property = "segment";   ///< int per face, -1 for no label; "" skips
    bool vertex_colors = true;               ///< requested when the mesh has none
    bool face_colors = true;
};

namespace detail {
template <class OMesh>
constexpr void check_mesh_type() {
    static_assert(std::is_base_of<OpenMesh::PolyConnectivity, OMesh>::value,
                  "gcfseg::openmesh works on OpenMesh meshes (TriMesh_ArrayKernelT, "
                  "PolyMesh_ArrayKernelT, any traits)");
}

inline double triangle_area(const double *a, const double *b, const double *c) {
    const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    const double v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    const double n[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2],
                         u[0] * v[1] - u[1] * v[0]};
    return 0.5 * std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
}

/// Twelve well separated colours (RGB in 0..1), the Python binding's palette; labels
/// beyond cycle through them. no_label is grey.
inline std::array<float, 3> label_rgb(std::uint32_t label) {
    static const float palette[12][3] = {
        {0.122f, 0.467f, 0.706f}, {1.000f, 0.498f, 0.055f}, {0.173f, 0.627f, 0.173f},
        {0.839f, 0.153f, 0.157f}, {0.580f, 0.404f, 0.741f}, {0.549f, 0.337f, 0.294f},
        {0.890f, 0.467f, 0.761f}, {0.737f, 0.741f, 0.133f}, {0.090f, 0.745f, 0.812f},
        {0.682f, 0.780f, 0.910f}, {1.000f, 0.733f, 0.471f}, {0.596f, 0.875f, 0.541f}};
    if (label == gcfseg::no_label) return {0.6f, 0.6f, 0.6f};
    const float *c = palette[label % 12];
    return {c[0], c[1], c[2]};
}

/// The mesh's own colour type from an RGB in 0..1 (Vec3uc, Vec4f, ...: OpenMesh's color_cast).
template <class OMesh>
typename OMesh::Color to_mesh_color(std::uint32_t label) {
    std::array<float, 3> rgb = label_rgb(label);
    return OpenMesh::color_cast<typename OMesh::Color>(OpenMesh::Vec3f(rgb[0], rgb[1], rgb[2]));
}

inline int label_as_int(std::uint32_t label) {
    return label == gcfseg::no_label ? -1 : static_cast<int>(label);
}
} // namespace detail

/// The arrays gcfseg is given for `mesh` (see the rules at the top of this file).
template <class OMesh>
TriangleArrays triangle_arrays(const OMesh &mesh) {
    detail::check_mesh_type<OMesh>();
    TriangleArrays out;
    out.positions.reserve(3 * mesh.n_vertices());
    for (auto v : mesh.all_vertices()) {
        const auto &p = mesh.point(v);
        for (int i = 0; i < 3; ++i) out.positions.push_back(static_cast<double>(p[i]));
    }
    out.map.first_triangle.assign(mesh.n_faces() + 1, 0);
    out.triangles.reserve(3 * mesh.n_faces());
    std::vector<std::uint32_t> corners;
    for (auto f : mesh.all_faces()) {
        const auto fi = static_cast<std::size_t>(f.idx());
        out.map.first_triangle[fi] = static_cast<std::uint32_t>(out.map.n_triangles());
        if (mesh.has_face_status() && mesh.status(f).deleted()) continue;
        corners.clear();
        for (auto v : mesh.fv_range(f)) corners.push_back(static_cast<std::uint32_t>(v.idx()));
        for (std::size_t i = 1; i + 1 < corners.size(); ++i) {
            const std::uint32_t t[3] = {corners[0], corners[i], corners[i + 1]};
            out.triangles.insert(out.triangles.end(), t, t + 3);
            out.map.face_of_triangle.push_back(static_cast<std::uint32_t>(fi));
            out.map.triangle_area.push_back(detail::triangle_area(
                &out.positions[3 * t[0]], &out.positions[3 * t[1]], &out.positions[3 * t[2]]));
        }
    }
    out.map.first_triangle[mesh.n_faces()] = static_cast<std::uint32_t>(out.map.n_triangles());
    return out;
}

/// A gcfseg mesh of `mesh`, and its TriangleMap; non-throwing form.
template <class OMesh>
Result<Converted> try_to_gcfseg(const OMesh &mesh) {
    TriangleArrays arrays = triangle_arrays(mesh);
    Result<gcfseg::Mesh> created = gcfseg::Mesh::create(arrays.positions, arrays.triangles);
    if (!created) return gcfseg::detail::Failure{created.status(), created.message()};
    return Converted{std::move(created).value(), std::move(arrays.map)};
}

/// One label per OpenMesh face, from the labels of its triangles (the polygon rule at the top
/// of this file); no_label for deleted faces.
inline std::vector<std::uint32_t> face_labels_of_triangles(const std::vector<std::uint32_t> &triangle_labels,
                                                           const TriangleMap &map) {
    std::vector<std::uint32_t> out(map.n_faces(), gcfseg::no_label);
    for (std::size_t f = 0; f < map.n_faces(); ++f) {
        const std::uint32_t begin = map.first_triangle[f], end = map.first_triangle[f + 1];
        if (begin == end) continue;
        std::uint32_t best = triangle_labels[begin];
        double best_area = -1;
        // A polygon has few triangles: quadratic in them is fine and needs no map.
        for (std::uint32_t t = begin; t < end; ++t) {
            double area = 0;
            for (std::uint32_t u = begin; u < end; ++u)
                if (triangle_labels[u] == triangle_labels[t]) area += map.triangle_area[u];
            if (area > best_area) {
                best_area = area;
                best = triangle_labels[t];
            }
        }
        out[f] = best;
    }
    return out;
}

/// Face labels per OpenMesh face of the last segmentation of `mesh` (made by to_gcfseg).
inline Result<std::vector<std::uint32_t>> try_face_labels(const gcfseg::Mesh &mesh,
                                                          const TriangleMap &map) {
    auto triangle_labels = mesh.try_face_labels();
    if (!triangle_labels) return gcfseg::detail::Failure{triangle_labels.status(), triangle_labels.message()};
    return face_labels_of_triangles(*triangle_labels, map);
}

/// Writes the last segmentation of `segmented` (made from `mesh` by to_gcfseg) into `mesh`:
/// int properties (segment id, -1 for none; persistent, so OpenMesh's OM and PLY writers
/// store them with IO::Options::Custom) and vertex/face colours, requested if missing.
template <class OMesh>
Result<void> try_write_segments(OMesh &mesh, const gcfseg::Mesh &segmented, const TriangleMap &map,
                                const WriteOptions &options = {}) {
    detail::check_mesh_type<OMesh>();
    if (segmented.n_vertices() != mesh.n_vertices() || map.n_faces() != mesh.n_faces())
        return gcfseg::detail::Failure{
            Status::InvalidArgument,
            "the OpenMesh mesh has " + std::to_string(mesh.n_vertices()) + " vertices and " +
                std::to_string(mesh.n_faces()) + " faces, the segmented one " +
                std::to_string(segmented.n_vertices()) + " and " +
                std::to_string(map.n_faces()) + ": not the mesh it was made from"};
    auto vertex_labels = segmented.try_vertex_labels();
    if (!vertex_labels) return gcfseg::detail::Failure{vertex_labels.status(), vertex_labels.message()};
    auto face_labels = try_face_labels(segmented, map);
    if (!face_labels) return gcfseg::detail::Failure{face_labels.status(), face_labels.message()};

    if (!options.vertex_property.empty()) {
        auto prop = OpenMesh::getOrMakeProperty<OpenMesh::VertexHandle, int>(mesh, options.vertex_property.c_str());
        for (auto v : mesh.all_vertices()) prop[v] = detail::label_as_int((*vertex_labels)[v.idx()]);
        prop.set_persistent(true);
    }
    if (!options.face_property.empty()) {
        auto prop = OpenMesh::getOrMakeProperty<OpenMesh::FaceHandle, int>(mesh, options.face_property.c_str());
        for (auto f : mesh.all_faces()) prop[f] = detail::label_as_int((*face_labels)[f.idx()]);
        prop.set_persistent(true);
    }
    if (options.vertex_colors) {
        if (!mesh.has_vertex_colors()) mesh.request_vertex_colors();
        for (auto v : mesh.all_vertices())
            mesh.set_color(v, detail::to_mesh_color<OMesh>((*vertex_labels)[v.idx()]));
    }
    if (options.face_colors) {
        if (!mesh.has_face_colors()) mesh.request_face_colors();
        for (auto f : mesh.all_faces())
            mesh.set_color(f, detail::to_mesh_color<OMesh>((*face_labels)[f.idx()]));
    }
    return {};
}

namespace detail {
/// Converts `mesh`, runs `segment` (a try_ call on the gcfseg::Mesh) and writes its labels
/// into `mesh`; the number of segments, and into `*warnings` (when not null) the warnings of
/// the segmentation (cleared first). Nothing is written when a step fails.
template <class OMesh, class Segment>
Result<std::size_t> try_segment_and_write(OMesh &mesh, const WriteOptions &options, Segment segment,
                                          std::vector<std::string> *warnings) {
    if (warnings) warnings->clear();
    auto converted = try_to_gcfseg(mesh);
    if (!converted) return gcfseg::detail::Failure{converted.status(), converted.message()};
    auto segmented = segment(converted->mesh);
    if (!segmented) return gcfseg::detail::Failure{segmented.status(), segmented.message()};
    if (warnings) {
        auto said = converted->mesh.try_warnings();
        if (!said) return gcfseg::detail::Failure{said.status(), said.message()};
        *warnings = std::move(said).value();
    }
    auto written = try_write_segments(mesh, converted->mesh, converted->map, options);
    if (!written) return gcfseg::detail::Failure{written.status(), written.message()};
    return converted->mesh.try_segment_count();
}
} // namespace detail

/// All in one: segments `mesh` by its Fiedler vector and writes the results into it;
/// returns the number of segments. Best effort: a k above what the mesh allows segments with
/// the most it allows and succeeds; `*warnings` (when not null) then gets what the library
/// said (gcfseg::Mesh::warnings(); empty when it did as asked). So do the other all-in-one
/// segmentations below.
template <class OMesh>
Result<std::size_t> try_fiedler_segment(OMesh &mesh, const FiedlerParams &params = {},
                                        const WriteOptions &options = {},
                                        std::vector<std::string> *warnings = nullptr) {
    return detail::try_segment_and_write(
        mesh, options, [&](gcfseg::Mesh &m) { return m.try_fiedler_segment(params); }, warnings);
}

/// All in one, the GCF method: segments `mesh` with gcf_segment(params) and writes the
/// results into it as fiedler_segment does; returns the number of segments.
/// (Fiedler segmentation with Weights::Gcf needs a metric on the gcfseg mesh first: use
/// to_gcfseg, compute_gcf_metric, fiedler_segment and write_segments; the all-in-one
/// fiedler_segment makes a fresh mesh and gets NotReady.)
template <class OMesh>
Result<std::size_t> try_gcf_segment(OMesh &mesh, const GcfParams &params = {},
                                    const WriteOptions &options = {},
                                    std::vector<std::string> *warnings = nullptr) {
    return detail::try_segment_and_write(
        mesh, options, [&](gcfseg::Mesh &m) { return m.try_gcf_segment(params); }, warnings);
}

/// All in one, homogenised first (the Fiedler paper's preprocessing): the isotropic remesh of
/// `mesh` is segmented and the labels carried back to `mesh`'s own faces and vertices
/// (gcfseg_fiedler_segment_homogenised), then written as fiedler_segment writes them.
template <class OMesh>
Result<std::size_t> try_fiedler_segment_homogenised(OMesh &mesh, const FiedlerParams &params = {},
                                                    const RemeshParams &remesh = {},
                                                    const WriteOptions &options = {},
                                                    std::vector<std::string> *warnings = nullptr) {
    return detail::try_segment_and_write(
        mesh, options,
        [&](gcfseg::Mesh &m) { return m.try_fiedler_segment_homogenised(params, remesh); },
        warnings);
}

/// All in one, the GCF method on the isotropic remesh of `mesh`, labels carried back
/// (gcfseg_gcf_segment_homogenised), written as gcf_segment writes them.
template <class OMesh>
Result<std::size_t> try_gcf_segment_homogenised(OMesh &mesh, const GcfParams &params = {},
                                                const RemeshParams &remesh = {},
                                                const WriteOptions &options = {},
                                                std::vector<std::string> *warnings = nullptr) {
    return detail::try_segment_and_write(
        mesh, options,
        [&](gcfseg::Mesh &m) { return m.try_gcf_segment_homogenised(params, remesh); },
        warnings);
}

/// One cut curve between segments labels[0] < labels[1] (gcfseg::Boundary), by vertex handle
/// of the OpenMesh mesh; a closed curve's last vertex joins its first (not repeated).
struct CutCurve {
    std::array<std::uint32_t, 2> labels{};
    bool closed = false;
    std::vector<OpenMesh::VertexHandle> vertices;
};

namespace detail {
template <class OMesh>
Result<void> check_same_mesh(const OMesh &mesh, const gcfseg::Mesh &segmented) {
    if (segmented.n_vertices() == mesh.n_vertices()) return {};
    return gcfseg::detail::Failure{
        Status::InvalidArgument, "the OpenMesh mesh has " + std::to_string(mesh.n_vertices()) +
                                     " vertices, the segmented one " +
                                     std::to_string(segmented.n_vertices()) +
                                     ": not the mesh it was made from"};
}
} // namespace detail

/// Segment `segment` of the last segmentation of `segmented` (made from `mesh` by to_gcfseg)
/// as a new mesh of `mesh`'s type, to export with OpenMesh::IO::write_mesh: the segment's
/// triangles (gcfseg labels triangles: a polygon of `mesh` gives its fan triangles) over the
/// vertices they use, in increasing idx order, with `mesh`'s points.
template <class OMesh>
Result<OMesh> try_segment_mesh(const OMesh &mesh, const gcfseg::Mesh &segmented, std::uint32_t segment) {
    detail::check_mesh_type<OMesh>();
    auto same = detail::check_same_mesh(mesh, segmented);
    if (!same) return gcfseg::detail::Failure{same.status(), same.message()};
    auto part = segmented.try_segment_mesh(segment);
    if (!part) return gcfseg::detail::Failure{part.status(), part.message()};
    OMesh out;
    std::vector<typename OMesh::VertexHandle> handles;
    handles.reserve(part->vertices.size());
    for (std::uint32_t v : part->vertices) handles.push_back(out.add_vertex(mesh.point(mesh.vertex_handle(v))));
    for (std::size_t t = 0; t < part->faces.size(); ++t) {
        const std::uint32_t *c = &part->triangles[3 * t];
        if (!out.add_face(handles[c[0]], handles[c[1]], handles[c[2]]).is_valid())
            return gcfseg::detail::Failure{
                Status::InvalidMesh, "OpenMesh refused triangle " + std::to_string(part->faces[t]) +
                                         " of segment " + std::to_string(segment) +
                                         " (a non-manifold configuration)"};
    }
    return out;
}

/// The cut curves of the last segmentation of `segmented` (made from `mesh` by to_gcfseg),
/// by vertex handle of `mesh`; none for one segment.
template <class OMesh>
Result<std::vector<CutCurve>> try_cut_curves(const OMesh &mesh, const gcfseg::Mesh &segmented) {
    detail::check_mesh_type<OMesh>();
    auto same = detail::check_same_mesh(mesh, segmented);
    if (!same) return gcfseg::detail::Failure{same.status(), same.message()};
    auto curves = segmented.try_boundaries();
    if (!curves) return gcfseg::detail::Failure{curves.status(), curves.message()};
    std::vector<CutCurve> out(curves->size());
    for (std::size_t i = 0; i < out.size(); ++i) {
        const gcfseg::Boundary &b = (*curves)[i];
        out[i].labels = b.labels;
        out[i].closed = b.closed;
        for (std::uint32_t v : b.points) out[i].vertices.push_back(mesh.vertex_handle(v));
    }
    return out;
}

/// Writes one value per vertex (a gcf_distance result, by vertex idx) into `mesh` as the
/// double vertex property `name` (persistent), made when missing.
template <class OMesh>
Result<void> try_write_vertex_values(OMesh &mesh, const std::vector<double> &values,
                                     const std::string &name = "gcf_distance") {
    detail::check_mesh_type<OMesh>();
    if (values.size() != mesh.n_vertices())
        return gcfseg::detail::Failure{
            Status::InvalidArgument, std::to_string(values.size()) + " values for a mesh of " +
                                         std::to_string(mesh.n_vertices()) + " vertices"};
    if (name.empty())
        return gcfseg::detail::Failure{Status::InvalidArgument, "empty property name"};
    auto prop = OpenMesh::getOrMakeProperty<OpenMesh::VertexHandle, double>(mesh, name.c_str());
    for (auto v : mesh.all_vertices()) prop[v] = values[static_cast<std::size_t>(v.idx())];
    prop.set_persistent(true);
    return {};
}

/// All in one: the evolved distance field r(source, .) of gcf_distance on `mesh`, written
/// as the double vertex property `name` (+inf on vertices outside the source's component,
/// on unreferenced and on deleted ones) and returned (by vertex idx).
template <class OMesh>
Result<std::vector<double>> try_gcf_distance(OMesh &mesh, OpenMesh::VertexHandle source,
                                             const GcfParams &params = {},
                                             const std::string &name = "gcf_distance") {
    detail::check_mesh_type<OMesh>();
    if (!source.is_valid() || static_cast<std::size_t>(source.idx()) >= mesh.n_vertices())
        return gcfseg::detail::Failure{
            Status::InvalidArgument, "source vertex handle " + std::to_string(source.idx()) +
                                         " is not a vertex of the mesh (" +
                                         std::to_string(mesh.n_vertices()) + " vertices)"};
    auto converted = try_to_gcfseg(mesh);
    if (!converted) return gcfseg::detail::Failure{converted.status(), converted.message()};
    auto distance = converted->mesh.try_gcf_distance(static_cast<std::uint32_t>(source.idx()), params);
    if (!distance) return gcfseg::detail::Failure{distance.status(), distance.message()};
    auto written = try_write_vertex_values(mesh, *distance, name);
    if (!written) return gcfseg::detail::Failure{written.status(), written.message()};
    return std::move(distance).value();
}

#if GCFSEG_HPP_EXCEPTIONS
// The throwing forms.
template <class OMesh>
Converted to_gcfseg(const OMesh &mesh) {
    return try_to_gcfseg(mesh).value();
}
inline std::vector<std::uint32_t> face_labels(const gcfseg::Mesh &mesh, const TriangleMap &map) {
    return try_face_labels(mesh, map).value();
}
template <class OMesh>
void write_segments(OMesh &mesh, const gcfseg::Mesh &segmented, const TriangleMap &map,
                    const WriteOptions &options = {}) {
    try_write_segments(mesh, segmented, map, options).value();
}
template <class OMesh>
std::size_t fiedler_segment(OMesh &mesh, const FiedlerParams &params = {},
                            const WriteOptions &options = {},
                            std::vector<std::string> *warnings = nullptr) {
    return try_fiedler_segment(mesh, params, options, warnings).value();
}
template <class OMesh>
std::size_t gcf_segment(OMesh &mesh, const GcfParams &params = {}, const WriteOptions &options = {},
                        std::vector<std::string> *warnings = nullptr) {
    return try_gcf_segment(mesh, params, options, warnings).value();
}
template <class OMesh>
std::size_t fiedler_segment_homogenised(OMesh &mesh, const FiedlerParams &params = {},
                                        const RemeshParams &remesh = {},
                                        const WriteOptions &options = {},
                                        std::vector<std::string> *warnings = nullptr) {
    return try_fiedler_segment_homogenised(mesh, params, remesh, options, warnings).value();
}
template <class OMesh>
std::size_t gcf_segment_homogenised(OMesh &mesh, const GcfParams &params = {},
                                    const RemeshParams &remesh = {}, const WriteOptions &options = {},
                                    std::vector<std::string> *warnings = nullptr) {
    return try_gcf_segment_homogenised(mesh, params, remesh, options, warnings).value();
}
template <class OMesh>
OMesh segment_mesh(const OMesh &mesh, const gcfseg::Mesh &segmented, std::uint32_t segment) {
    return try_segment_mesh(mesh, segmented, segment).value();
}
template <class OMesh>
std::vector<CutCurve> cut_curves(const OMesh &mesh, const gcfseg::Mesh &segmented) {
    return try_cut_curves(mesh, segmented).value();
}
template <class OMesh>
void write_vertex_values(OMesh &mesh, const std::vector<double> &values,
                         const std::string &name = "gcf_distance") {
    try_write_vertex_values(mesh, values, name).value();
}
template <class OMesh>
std::vector<double> gcf_distance(OMesh &mesh, OpenMesh::VertexHandle source,
                                 const GcfParams &params = {},
                                 const std::string &name = "gcf_distance") {
    return try_gcf_distance(mesh, source, params, name).value();
}
#endif

} // namespace openmesh
} // namespace gcfseg

#endif // GCFSEG_OPENMESH_HPP
