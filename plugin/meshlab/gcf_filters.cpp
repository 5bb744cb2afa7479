#include "gcf_filters.h"

#include "fiedler_filters.h"
#include "gcfseg_filters.h"
#include "segment_output.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace {

// Parameter names: what .mlx scripts set (every one of them must be given there) and, in
// MeshLab 2025.07, pymeshlab's keywords (meshlab_api.h).
const char *const kK = "k";
const char *const kInitialMetric = GCFSEG_BY_API("initialMetric", "initial_metric");
const char *const kMode = "mode";
const char *const kLandmarks = "landmarks";
const char *const kFlowVertices = GCFSEG_BY_API("flowVertices", "flow_vertices");
const char *const kIterations = "iterations";
const char *const kTimeStep = GCFSEG_BY_API("timeStep", "time_step");
const char *const kSigma = "sigma";
const char *const kFeatureWeight = GCFSEG_BY_API("featureWeight", "feature_weight");
const char *const kSplitConnected = GCFSEG_BY_API("splitConnected", "split_connected");
const char *const kSegmentLayers = GCFSEG_BY_API("segmentLayers", "segment_layers");
const char *const kVertex = "vertex";
const char *const kColourByQuality = GCFSEG_BY_API("colourByQuality", "colour_by_quality");

// Enum positions are the C API's values (gcfseg_initial_metric, gcfseg_metric_mode).
QStringList initialMetricChoices()
{
    return {GCFSEG_BY_API("Geodesic (heat method)", "heat"), GCFSEG_BY_API("Graph (Dijkstra)", "dijkstra"),
            GCFSEG_BY_API("Euclidean", "euclidean"), GCFSEG_BY_API("GPS (Laplace eigenfunctions)", "gps")};
}
QStringList modeChoices()
{
    return {GCFSEG_BY_API("Auto", "auto"), GCFSEG_BY_API("Exact", "exact"), GCFSEG_BY_API("Landmarks", "landmark")};
}

const char *kReference =
    "<br><br>See: <b>\"Mesh segmentation via geodesic curvature flow\"</b> (the GCF metric: "
    "a distance evolved by the geodesic curvature flow, so that it is nearly flat inside a part and "
    "rises across its boundary), computed by libgcfseg.";

const char *kInitialMetricHelp =
    "The distance the flow starts from: geodesic distance by the heat method (the paper), "
    "shortest paths along edges, straight-line distance, or the GPS distance of the Laplace "
    "eigenfunctions. The flow improves any of them.";
const char *kIterationsHelp =
    "Flow steps (the paper's 100). 0 keeps the initial distance. The exact metric costs one flow "
    "per vertex, growing as n^2 x steps: 15 s for 500 vertices at 100 steps on two cores.";
const char *kTimeStepHelp =
    "Time step of the flow as a fraction of the component's surface area, > 0 (scale and "
    "resolution free; the paper's h on an n-vertex mesh is about time step * n).";
const char *kFeatureWeightHelp =
    "Strength of a curvature stopping weight that slows the flow at creases and ridges, so that "
    "the metric also respects sharp features (CAD parts); 0 = off, the paper.";

void addFlowParameters(RichParameterList &parameters, const gcfseg_gcf_params &defaults)
{
    parameters.addParam(RichEnum(kInitialMetric, int(defaults.initial_metric), initialMetricChoices(),
                                 "Initial metric", kInitialMetricHelp));
    parameters.addParam(RichInt(kIterations, int(defaults.iterations), "Iterations", kIterationsHelp));
    parameters.addParam(RichFloat(kTimeStep, Scalarm(defaults.time_step), "Time step", kTimeStepHelp));
    parameters.addParam(RichFloat(kFeatureWeight, Scalarm(defaults.feature_weight), "Feature weight",
                                  kFeatureWeightHelp));
}

bool readCount(const RichParameterList &parameters, const char *name, int least, uint32_t &out,
               QString &error)
{
    int value = parameters.getInt(name);
    if (value < least) {
        error = QString("%1 must be at least %2, got %3").arg(name).arg(least).arg(value);
        return false;
    }
    out = uint32_t(value);
    return true;
}

// Range checks beyond signs (time step > 0, k not above the vertex count, sigma >= 0, ...)
// are the library's: it names the bad argument in its message.
bool readFlowParameters(const RichParameterList &parameters, gcfseg_gcf_params &params, QString &error)
{
    params.initial_metric = uint32_t(parameters.getEnum(kInitialMetric));
    if (!readCount(parameters, kIterations, 0, params.iterations, error))
        return false;
    params.time_step = double(parameters.getFloat(kTimeStep));
    params.feature_weight = double(parameters.getFloat(kFeatureWeight));
    return true;
}

// -1 is the C API's UINT32_MAX (never a proxy); 0 and 200 and above go to the library, which
// names the field when it refuses 1..199.
bool readFlowVertices(const RichParameterList &parameters, gcfseg_gcf_params &params, QString &error)
{
    const int value = parameters.getInt(kFlowVertices);
    if (value == -1) {
        params.flow_vertices = UINT32_MAX;
        return true;
    }
    return readCount(parameters, kFlowVertices, 0, params.flow_vertices, error);
}

std::vector<uint32_t> allSegments(size_t count)
{
    std::vector<uint32_t> labels;
    for (size_t label = 0; label < count; ++label)
        labels.push_back(uint32_t(label));
    return labels;
}

// The source of the distance: the first selected vertex (in MeshLab's order) when any vertex is
// selected, otherwise the vertex index parameter.
bool sourceVertex(const MeshArrays &arrays, int index, uint32_t &source, bool &fromSelection, QString &error)
{
    for (size_t v = 0; v < arrays.vertexCount(); ++v)
        if (arrays.vertices[v]->IsS()) {
            source = uint32_t(v);
            fromSelection = true;
            return true;
        }
    fromSelection = false;
    if (index < 0 || size_t(index) >= arrays.vertexCount()) {
        error = QString("no vertex is selected and vertex index %1 is out of range: the mesh has %2 "
                        "vertices (0 to %3)")
                    .arg(index).arg(arrays.vertexCount()).arg(qlonglong(arrays.vertexCount()) - 1);
        return false;
    }
    source = uint32_t(index);
    return true;
}

}  // namespace

QString gcfSegmentationInfo()
{
    return QString(
        "Segments the mesh with the GCF metric: from every vertex (or from landmarks on large "
        "meshes) an initial distance is evolved by the geodesic curvature flow, which flattens it "
        "inside a part and steepens it across the part's boundary; the metric's Gaussian affinity "
        "is embedded spectrally and k-means splits every connected component into k segments. "
        "Writes a colour per segment on faces and vertices and the segment id as face and vertex "
        "quality, like <i>Fiedler Segmentation (gcfseg)</i>; <i>Refine Selected Segment (gcfseg "
        "Fiedler)</i> cuts a segment again. The exact metric is slow (n flows): use landmarks or "
        "fewer iterations on large meshes. Optionally homogenises first (segments an isotropically "
        "remeshed copy, the labels carried back by closest point) and puts every segment into a "
        "layer of its own.") +
        kReference;
}

QString gcfDistanceInfo()
{
    return QString(
        "Writes one GCF-evolved distance field to vertex quality: the initial distance from a "
        "source vertex after the given number of flow steps (the paper's Fig. 1), to look at with "
        "MeshLab's quality colour map and isolines. The source is the first selected vertex, or the "
        "vertex index when no vertex is selected. Vertices of other connected components (and of "
        "no face) get quality -1.") +
        kReference;
}

void addGcfSegmentationParameters(RichParameterList &parameters)
{
    gcfseg_gcf_params defaults;
    gcfseg_gcf_params_default(&defaults);
    parameters.addParam(RichInt(kK, int(defaults.k), "Segments (k)",
        "Number of segments per connected component (k-means clusters of the spectral embedding); "
        "0: automatic, per component: k-means into 15, then segments merged across boundaries "
        "that are not concave creases (the log gives the count and the embedding's eigenvalues)."));
    addFlowParameters(parameters, defaults);
    parameters.addParam(RichEnum(kMode, int(defaults.mode), modeChoices(), "Metric",
        "Auto: exact up to 1500 vertices per component, landmarks above. Exact: every vertex is a "
        "source (n flows; memory 8 n^2 bytes per component, refused when "
        "over the limit). Landmarks: flows from farthest-point landmarks only, the embedding "
        "extended by Nystrom (for large meshes)."));
    parameters.addParam(RichInt(kLandmarks, int(defaults.landmarks), "Landmarks",
        "Landmarks per connected component in landmark mode; 0: 64."));
    parameters.addParam(RichInt(kFlowVertices, int(defaults.flow_vertices), "Flow resolution (vertices)",
        "Landmark mode: a component with more vertices runs its flows on an isotropic remesh of "
        "about this many vertices and carries the rows back (a 100k-vertex mesh then costs about "
        "what a 4k one does). 0: 4000; -1: always on the mesh itself; otherwise at least 200."));
    parameters.addParam(RichFloat(kSigma, Scalarm(defaults.sigma), "Sigma",
        "Width of the Gaussian affinity exp(-d^2 / 2 sigma^2) in the mesh's length unit; "
        "0: per component, half the median of the metric over pairs of vertices. Landmark mode's "
        "uncut kernel uses the width that gives its landmarks exact mode's spectrum (0.8-0.95 sigma)."));
    parameters.addParam(RichBool(kSplitConnected, defaults.split_connected != 0, "Split into connected pieces",
        "Split every segment into edge-connected pieces."));
    parameters.addParam(RichBool(kSegmentLayers, false, "Each segment in its own layer",
        "Also add a new layer per segment, named \"segment N\", holding its faces and the "
        "vertices they use (a vertex on a cut is in every layer around it); the mesh itself is kept."));
    addHomogeniseParameters(parameters);
}

void addGcfDistanceParameters(RichParameterList &parameters)
{
    gcfseg_gcf_params defaults;
    gcfseg_gcf_params_default(&defaults);
    parameters.addParam(RichInt(kVertex, 0, "Source vertex",
        "Index of the source vertex (as in the loaded file), used when no vertex is selected; "
        "with a selection, the first selected vertex is the source."));
    addFlowParameters(parameters, defaults);
    parameters.addParam(RichBool(kColourByQuality, true, "Colour by quality",
        "Also colour the vertices with MeshLab's quality ramp."));
}

bool GcfsegFilters::applyGcfSegmentation(MeshDocument &document, const RichParameterList &parameters,
                                              vcg::CallBackPos *cb)
{
    MeshModel &model = *document.mm();
    QString error;
    gcfseg_gcf_params params;
    gcfseg_gcf_params_default(&params);
    if (!readCount(parameters, kK, 0, params.k, error) || !readFlowParameters(parameters, params, error) ||
        !readCount(parameters, kLandmarks, 0, params.landmarks, error) ||
        !readFlowVertices(parameters, params, error))
        return fail(error);
    params.mode = uint32_t(parameters.getEnum(kMode));
    params.sigma = double(parameters.getFloat(kSigma));
    params.split_connected = parameters.getBool(kSplitConnected) ? 1 : 0;
    MeshArrays arrays = meshArraysOf(model.cm);
    // The library recomputes the metric only when the handle holds none with these metric
    // parameters: another k or sigma on the unchanged mesh reuses the last one.
    GcfsegHandle fresh;
    gcfseg_mesh *handle = cachedHandle(model, arrays, cb, error);
    if (handle == nullptr) {
        if (!error.isEmpty() || !(fresh = newGcfsegHandle(arrays, cb, error)))
            return fail(error);
        handle = fresh.get();
    }
    // Homogenised, the metric is the remeshed copy's and is not kept: a metric the cached
    // handle holds stays for later GCF calls on this mesh.
    gcfseg_remesh_params remesh;
    const bool homogenise = homogeniseChosen(parameters, remesh, error);
    gcfseg_status status = homogenise ? gcfseg_gcf_segment_homogenised(handle, &params, &remesh)
                                      : gcfseg_gcf_segment(handle, &params);
    const char *what = homogenise ? "homogenised GCF segmentation" : "GCF segmentation";
    if (status != GCFSEG_OK)
        return fail(gcfsegFailure(what, status));
    logWarnings(handle);
    Segmentation segmentation;
    if (!readSegmentation(handle, arrays, segmentation, error))
        return fail(error);
    writeSegmentation(model, arrays, segmentation);
    if (parameters.getBool(kSegmentLayers) &&
        !addLayers(document, model, arrays, handle, allSegments(segmentation.count), error))
        return fail(error);
    logSegmentSizes(what, segmentation);
    logGcfSpectra(handle);
    // Refine Selected Segment cuts a GCF segment again with this handle, and later GCF calls
    // reuse its metric.
    if (fresh)
        cache_[model.id()] = CachedSegmentation{std::move(arrays), std::move(fresh)};
    return true;
}

// The evidence behind GCF's k, in the log: the clusters asked for, the automatic count (k = 0;
// 0 otherwise) and the spectrum's eigengap k.
void GcfsegFilters::logGcfSpectra(gcfseg_mesh *handle)
{
    size_t components = 0;
    if (gcfseg_gcf_component_count(handle, &components) != GCFSEG_OK)
        return;
    logComponents(components, [handle](size_t c) {
        gcfseg_gcf_spectrum spectrum{};
        spectrum.struct_size = sizeof spectrum;
        if (gcfseg_get_gcf_spectrum(handle, c, &spectrum) != GCFSEG_OK)
            return QString();
        std::vector<double> eigenvalues(spectrum.n_eigenvalues), gaps(spectrum.n_eigenvalues);
        spectrum.capacity = spectrum.n_eigenvalues;
        spectrum.eigenvalues = eigenvalues.data();
        spectrum.gaps = gaps.data();
        if (gcfseg_get_gcf_spectrum(handle, c, &spectrum) != GCFSEG_OK)
            return QString();
        QStringList values, steps;
        for (size_t i = 0; i < eigenvalues.size(); ++i) {
            values << QString::number(eigenvalues[i], 'g', 4);
            steps << QString::number(gaps[i], 'g', 3);
        }
        return QString("gcfseg: GCF component %1 (%2 vertices): k = %3, automatic k = %4, "
                       "eigengap k = %5; eigenvalues of N: %6; gaps: %7")
            .arg(c)
            .arg(spectrum.n_vertices)
            .arg(spectrum.k)
            .arg(spectrum.automatic_k)
            .arg(spectrum.eigengap_k)
            .arg(values.join(" "))
            .arg(steps.join(" "));
    });
}

bool GcfsegFilters::applyGcfDistance(MeshDocument &document, const RichParameterList &parameters,
                                          vcg::CallBackPos *cb)
{
    MeshModel &model = *document.mm();
    QString error;
    gcfseg_gcf_params params;
    gcfseg_gcf_params_default(&params);
    if (!readFlowParameters(parameters, params, error))
        return fail(error);
    MeshArrays arrays = meshArraysOf(model.cm);
    uint32_t source = 0;
    bool fromSelection = false;
    if (!sourceVertex(arrays, parameters.getInt(kVertex), source, fromSelection, error))
        return fail(error);
    GcfsegHandle handle = newGcfsegHandle(arrays, cb, error);
    if (!handle)
        return fail(error);
    std::vector<double> field(arrays.vertexCount());
    gcfseg_status status = gcfseg_gcf_distance(handle.get(), source, &params, field.data(), field.size());
    if (status != GCFSEG_OK)
        return fail(gcfsegFailure(QString("GCF distance from vertex %1").arg(source), status));
    writeVertexField(model, arrays, field, Scalarm(-1), parameters.getBool(kColourByQuality));
    double low = INFINITY, high = -INFINITY;
    size_t reached = 0;
    for (double value : field)
        if (std::isfinite(value)) {
            low = std::min(low, value);
            high = std::max(high, value);
            ++reached;
        }
    logInfo(QString("gcfseg: GCF distance from vertex %1 (%2), %3 iterations: %4 of %5 "
                               "vertices reached, range [%6, %7]")
                           .arg(source)
                           .arg(fromSelection ? "the first selected vertex" : "the vertex index")
                           .arg(params.iterations)
                           .arg(reached)
                           .arg(arrays.vertexCount())
                           .arg(low, 0, 'g', 6)
                           .arg(high, 0, 'g', 6));
    return true;
}
