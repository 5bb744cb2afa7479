#include "fiedler_filters.h"

#include "gcfseg_filters.h"
#include "segment_output.h"

#include <QRegularExpression>
#include <algorithm>
#include <vector>
#include <set>

namespace {

// Parameter names: what .mlx scripts set (every one of them must be given there) and, in
// MeshLab 2025.07, pymeshlab's keywords (meshlab_api.h).
const char *const kK = "k";
const char *const kWindow = "window";
const char *const kWeights = "weights";
const char *const kProfileFilter = GCFSEG_BY_API("profileFilter", "filter");
const char *const kSplitConnected = GCFSEG_BY_API("splitConnected", "split_connected");
const char *const kThresholds = "thresholds";
const char *const kSegmentLayers = GCFSEG_BY_API("segmentLayers", "segment_layers");
const char *const kColourByQuality = GCFSEG_BY_API("colourByQuality", "colour_by_quality");
const char *const kHomogenise = "homogenise";
const char *const kTargetEdgeLength = GCFSEG_BY_API("targetEdgeLength", "target_edge_length");

// Enum positions are the C API's values (gcfseg_weights, gcfseg_profile_filter). Refining works
// on the Laplacian of one segment's faces, which the GCF affinity does not give: the library
// refuses GCF weights there, so the refine filter does not offer them.
QStringList weightChoices(bool withGcf = true)
{
    QStringList choices{GCFSEG_BY_API("Unit", "unit"), GCFSEG_BY_API("Cotangent", "cotangent")};
    if (withGcf)
        choices << GCFSEG_BY_API("GCF affinity", "gcf");
    return choices;
}

const char *kWeightsHelp =
    "Unit: w_ij = 1, topology only (needs a homogeneous mesh). Cotangent: geometric weights with "
    "lumped mass, for irregular meshes. GCF affinity: the Gaussian affinity of the GCF metric on "
    "the edges, computed first with the default GCF parameters (geodesic start, 100 flow steps, "
    "exact up to 1500 vertices per component, landmarks above): the slow choice.";
const char *kRefineWeightsHelp =
    "Unit: w_ij = 1, topology only (needs a homogeneous mesh). Cotangent: geometric weights with "
    "lumped mass, for irregular meshes. (The GCF affinity does not refine: it is a metric of the "
    "whole component.)";
QStringList profileFilterChoices()
{
    return {GCFSEG_BY_API("Average of |second differences|", "absolute_then_average"),
            GCFSEG_BY_API("|Second difference| of the average", "average_then_absolute")};
}

const char *kReference =
    "<br><br>See: <b>\"Spectral-based mesh segmentation\"</b> (the Fiedler-vector method, its "
    "interactive thresholds and iterative refinement), computed by libgcfseg.";

void addSharedFiedlerParameters(RichParameterList &parameters, int defaultK, bool gcfWeights)
{
    parameters.addParam(RichInt(kK, defaultK, "Segments (k)",
        "Number of segments per connected component: k - 1 cuts where the sorted Fiedler vector's "
        "filtered second differences peak (where the mesh narrows); 0: automatic, per component: "
        "15 bands, merged across boundaries that are not concave creases (the log gives the count, "
        "the paper's peak rule's and the peaks' prominences). Ignored when thresholds are given."));
    parameters.addParam(RichFloat(kWindow, Scalarm(0.05), "Filter window",
        "Moving-average window as a fraction of the component's vertex count, in (0, 1); also the "
        "least fraction of vertices per segment. The paper used 0.01 to 0.1."));
    parameters.addParam(RichEnum(kWeights, 0, weightChoices(gcfWeights), "Laplacian weights",
                                 gcfWeights ? kWeightsHelp : kRefineWeightsHelp));
    parameters.addParam(RichEnum(kProfileFilter, 0, profileFilterChoices(), "Profile filter",
        "How the second differences of the sorted Fiedler vector are low-passed. The first, the "
        "paper's filter, "
        "cuts where the mesh is narrowest; the other cuts at the ends of a neck."));
    parameters.addParam(RichBool(kSplitConnected, false, "Split into connected pieces",
        "Split every segment into edge-connected pieces (a band of the Fiedler vector can hold "
        "several parts, e.g. two legs)."));
    parameters.addParam(RichString(kThresholds, "", "Explicit thresholds",
        "Interactive mode: strictly increasing Fiedler values separated by commas or spaces "
        "(e.g. \"-0.01, 0.02\"); the mesh is cut there instead of at k - 1 chosen cuts. Look at the "
        "values with \"Fiedler Vector to Vertex Quality (gcfseg)\". Empty: choose the cuts."));
    parameters.addParam(RichBool(kSegmentLayers, false, "Each segment in its own layer",
        "Also add a new layer per segment, named \"segment N\", holding its faces and the "
        "vertices they use (a vertex on a cut is in every layer around it); the mesh itself is kept."));
}

// The dialog's choices as the C API's parameter struct. `thresholds` owns the values that
// `params.thresholds` points to, so a FiedlerChoice must not be copied.
struct FiedlerChoice {
    gcfseg_fiedler_params params;
    std::vector<double> thresholds;
    bool segmentLayers = false;

    FiedlerChoice() { gcfseg_fiedler_params_default(&params); }
    FiedlerChoice(const FiedlerChoice &) = delete;
};

bool parseThresholds(const QString &text, std::vector<double> &out, QString &error)
{
    for (const QString &item : text.split(QRegularExpression("[,;\\s]+"), QString::SkipEmptyParts)) {
        bool ok = false;
        double value = item.toDouble(&ok);
        if (!ok) {
            error = QString("threshold \"%1\" is not a number (thresholds: \"%2\")").arg(item, text);
            return false;
        }
        out.push_back(value);
    }
    return true;
}

// Range checks (k not above the vertex count, window in (0, 1), increasing thresholds, ...)
// are the library's: it names the bad argument in its message. k = 0 is the automatic k.
bool readFiedlerChoice(const RichParameterList &parameters, FiedlerChoice &choice, QString &error)
{
    int k = parameters.getInt(kK);
    if (k < 0) {
        error = QString("k must be at least 0, got %1").arg(k);
        return false;
    }
    choice.params.k = uint32_t(k);
    choice.params.window = double(parameters.getFloat(kWindow));
    choice.params.weights = uint32_t(parameters.getEnum(kWeights));
    choice.params.filter = uint32_t(parameters.getEnum(kProfileFilter));
    choice.params.split_connected = parameters.getBool(kSplitConnected) ? 1 : 0;
    choice.segmentLayers = parameters.getBool(kSegmentLayers);
    if (!parseThresholds(parameters.getString(kThresholds), choice.thresholds, error))
        return false;
    choice.params.thresholds = choice.thresholds.empty() ? nullptr : choice.thresholds.data();
    choice.params.n_thresholds = choice.thresholds.size();
    return true;
}

// The one segment the selected faces belong to, from the handle's own labels.
bool selectedSegment(const MeshArrays &arrays, const Segmentation &segmentation, uint32_t &segment,
                     QString &error)
{
    std::set<uint32_t> labels;
    for (size_t f = 0; f < arrays.faceCount(); ++f)
        if (arrays.faces[f]->IsS())
            labels.insert(segmentation.faceLabels[f]);
    if (labels.empty()) {
        error = "no face is selected: select faces of the segment to refine (the selection tool, or "
                "\"Select by Face Quality\" with the segment id as minimum and maximum)";
        return false;
    }
    if (labels.size() > 1) {
        QStringList ids;
        for (uint32_t label : labels)
            ids << QString::number(label);
        error = QString("the selected faces belong to segments %1: select faces of one segment only")
                    .arg(ids.join(", "));
        return false;
    }
    segment = *labels.begin();
    return true;
}

// The refined segment and the pieces appended after the earlier segments.
std::vector<uint32_t> refinedPieces(uint32_t segment, size_t countBefore, size_t countAfter)
{
    std::vector<uint32_t> pieces{segment};
    for (size_t label = countBefore; label < countAfter; ++label)
        pieces.push_back(uint32_t(label));
    return pieces;
}

std::vector<uint32_t> allSegments(size_t count)
{
    return refinedPieces(0, 1, count);
}

}  // namespace

QString fiedlerSegmentationInfo()
{
    return QString(
        "Segments the mesh into parts with the Fiedler vector of its Laplacian: the vector is "
        "sorted, its filtered second differences peak where the mesh narrows, and k - 1 thresholds "
        "there cut every connected component into k bands (or cut at explicit thresholds). Writes a "
        "colour per segment on faces and vertices and the segment id as face and vertex quality, so "
        "that <i>Select by Face Quality</i> and <i>Split in Connected Components</i> work on it. "
        "Optionally homogenises first (segments an isotropically remeshed copy, the labels carried "
        "back by closest point) and puts every segment into a layer of its own.") +
        kReference;
}

QString fiedlerRefineInfo()
{
    return QString(
        "Divide and conquer: cuts the segment of the selected faces again, with the Fiedler vector "
        "of that segment alone (the paper's iterative scheme). Needs a <i>Fiedler Segmentation "
        "(gcfseg)</i> or <i>GCF Segmentation (gcfseg)</i> of this mesh first, with the mesh "
        "unchanged since. The first piece keeps the segment's id, the others get new ids after the existing ones.") +
        kReference;
}

QString fiedlerVectorInfo()
{
    return QString(
        "Writes the Fiedler vector (the eigenvector of the second smallest eigenvalue of the mesh "
        "Laplacian, per connected component) to vertex quality, to look at with MeshLab's quality "
        "colour map and isolines, and to choose explicit thresholds for <i>Fiedler Segmentation "
        "(gcfseg)</i>. Vertices of no face get 0. The log gives lambda2 per component.") +
        kReference;
}

void addFiedlerSegmentationParameters(RichParameterList &parameters)
{
    addSharedFiedlerParameters(parameters, 3, true);
    addHomogeniseParameters(parameters);
}

void addHomogeniseParameters(RichParameterList &parameters)
{
    parameters.addParam(RichBool(kHomogenise, false, "Homogenise first",
        "Segment an isotropically remeshed copy (edges about the target length, valence 6, on the "
        "surface, creases and borders kept) and carry the labels back to this mesh's own vertices "
        "and faces by closest point: for meshes with long thin or very uneven triangles (CAD "
        "tessellations, adaptive refinement), which the method needs even. Not with GCF weights."));
    parameters.addParam(RichFloat(kTargetEdgeLength, Scalarm(0), "Target edge length",
        "Edge length of the remeshed copy in the mesh's unit; 0: that of an equilateral mesh with "
        "this mesh's area and vertex count, at most 2 % of the bounding-box diagonal."));
}

bool homogeniseChosen(const RichParameterList &parameters, gcfseg_remesh_params &remesh, QString &)
{
    gcfseg_remesh_params_default(&remesh);
    // Range checks (NaN, negative) are the library's: it names the bad value in its message.
    remesh.target_edge_length = double(parameters.getFloat(kTargetEdgeLength));
    return parameters.getBool(kHomogenise);
}

void addFiedlerRefineParameters(RichParameterList &parameters) { addSharedFiedlerParameters(parameters, 2, false); }

void addFiedlerVectorParameters(RichParameterList &parameters)
{
    parameters.addParam(RichEnum(kWeights, 0, weightChoices(), "Laplacian weights", kWeightsHelp));
    parameters.addParam(RichBool(kColourByQuality, true, "Colour by quality",
        "Also colour the vertices with MeshLab's quality ramp."));
}

bool GcfsegFilters::applyFiedlerSegmentation(MeshDocument &document, const RichParameterList &parameters,
                                                  vcg::CallBackPos *cb)
{
    MeshModel &model = *document.mm();
    QString error;
    FiedlerChoice choice;
    if (!readFiedlerChoice(parameters, choice, error))
        return fail(error);
    MeshArrays arrays = meshArraysOf(model.cm);
    const bool gcfWeights = choice.params.weights == GCFSEG_WEIGHTS_GCF;
    // GCF weights on the unchanged mesh reuse the last segmentation's handle, which keeps the
    // default metric computed for them (the library skips recomputing it).
    GcfsegHandle fresh;
    gcfseg_mesh *handle = gcfWeights ? cachedHandle(model, arrays, cb, error) : nullptr;
    if (handle == nullptr) {
        if (!error.isEmpty() || !(fresh = newGcfsegHandle(arrays, cb, error)))
            return fail(error);
        handle = fresh.get();
    }
    gcfseg_remesh_params remesh;
    const bool homogenise = homogeniseChosen(parameters, remesh, error);
    // Homogenised with GCF weights: the library refuses (the remeshed mesh has no metric of
    // this one), with its own message, before any metric is computed here.
    if (gcfWeights && !homogenise && !computeDefaultGcfMetric(handle, error))
        return fail(error);
    gcfseg_status status = homogenise ? gcfseg_fiedler_segment_homogenised(handle, &choice.params, &remesh)
                                      : gcfseg_fiedler_segment(handle, &choice.params);
    if (status != GCFSEG_OK)
        return fail(gcfsegFailure(homogenise ? "homogenised Fiedler segmentation" : "Fiedler segmentation", status));
    logWarnings(handle);
    Segmentation segmentation;
    if (!readSegmentation(handle, arrays, segmentation, error))
        return fail(error);
    writeSegmentation(model, arrays, segmentation);
    if (choice.segmentLayers && !addLayers(document, model, arrays, handle, allSegments(segmentation.count), error))
        return fail(error);
    logSegmentSizes(homogenise ? "homogenised Fiedler segmentation" : "Fiedler segmentation", segmentation);
    if (!homogenise && choice.thresholds.empty())
        logFiedlerPeaks(handle);  // a homogenised result has no profile of this mesh
    if (fresh)
        cache_[model.id()] = CachedSegmentation{std::move(arrays), std::move(fresh)};
    return true;
}

bool GcfsegFilters::applyFiedlerRefine(MeshDocument &document, const RichParameterList &parameters,
                                            vcg::CallBackPos *cb)
{
    MeshModel &model = *document.mm();
    QString error;
    FiedlerChoice choice;
    if (!readFiedlerChoice(parameters, choice, error))
        return fail(error);
    auto cached = cache_.find(model.id());
    if (cached == cache_.end())
        return fail("this mesh has no gcfseg segmentation to refine: apply \"Fiedler Segmentation "
                    "(gcfseg)\" or \"GCF Segmentation (gcfseg)\" first");
    // The segmentation kept for this mesh must be of its current geometry and the one it shows:
    // the mesh or its face quality may have changed since, and in pymeshlab the meshes of
    // different MeshSets share ids.
    MeshArrays arrays = meshArraysOf(model.cm);
    gcfseg_mesh *handle = cached->second.handle.get();
    Segmentation before;
    uint32_t segment = 0;
    const QString notShown = "this mesh does not show its last gcfseg segmentation (the mesh or its face "
                             "quality changed since): apply \"Fiedler Segmentation (gcfseg)\" or \"GCF "
                             "Segmentation (gcfseg)\" again";
    if (!sameGeometry(arrays, cached->second.arrays))
        return fail(notShown);
    if (!readSegmentation(handle, arrays, before, error))
        return fail(error);
    if (!showsSegmentation(model, arrays, before))
        return fail(notShown);
    if (!selectedSegment(arrays, before, segment, error) || !setGcfsegProgress(handle, cb, error))
        return fail(error);
    gcfseg_status status = gcfseg_fiedler_refine(handle, segment, &choice.params);
    if (status != GCFSEG_OK)
        return fail(gcfsegFailure(QString("refining segment %1").arg(segment), status));
    logWarnings(handle);
    Segmentation after;
    if (!readSegmentation(handle, arrays, after, error))
        return fail(error);
    writeSegmentation(model, arrays, after);
    if (choice.segmentLayers &&
        !addLayers(document, model, arrays, handle, refinedPieces(segment, before.count, after.count), error))
        return fail(error);
    logSegmentSizes(QString("refined segment %1").arg(segment), after);
    return true;
}

bool GcfsegFilters::applyFiedlerVector(MeshDocument &document, const RichParameterList &parameters,
                                            vcg::CallBackPos *cb)
{
    MeshModel &model = *document.mm();
    QString error;
    gcfseg_fiedler_params params;
    gcfseg_fiedler_params_default(&params);
    params.k = 1;  // one band: only the vector is wanted
    params.weights = uint32_t(parameters.getEnum(kWeights));
    MeshArrays arrays = meshArraysOf(model.cm);
    GcfsegHandle handle = newGcfsegHandle(arrays, cb, error);
    if (!handle)
        return fail(error);
    if (params.weights == GCFSEG_WEIGHTS_GCF && !computeDefaultGcfMetric(handle.get(), error))
        return fail(error);
    gcfseg_status status = gcfseg_fiedler_segment(handle.get(), &params);
    std::vector<double> field(arrays.vertexCount());
    if (status == GCFSEG_OK)
        status = gcfseg_get_fiedler_vector(handle.get(), field.data(), field.size());
    if (status != GCFSEG_OK)
        return fail(gcfsegFailure("Fiedler vector", status));
    writeVertexField(model, arrays, field, Scalarm(0), parameters.getBool(kColourByQuality));
    size_t components = 0;
    gcfseg_fiedler_component_count(handle.get(), &components);
    for (size_t c = 0; c < components; ++c) {
        gcfseg_fiedler_profile profile;
        profile.struct_size = sizeof profile;
        profile.capacity = 0;
        profile.cut_capacity = 0;
        profile.vertices = nullptr;
        profile.sorted = profile.second_diff = profile.filtered = profile.thresholds = nullptr;
        profile.cut_positions = nullptr;
        if (gcfseg_get_fiedler_profile(handle.get(), c, &profile) == GCFSEG_OK)
            logInfo(QString("gcfseg: component %1: %2 vertices, lambda2 = %3, multiplicity %4")
                                   .arg(c).arg(profile.n_vertices).arg(profile.lambda2, 0, 'g', 10)
                                   .arg(profile.multiplicity));
    }
    return true;
}

void GcfsegFilters::logFiedlerPeaks(gcfseg_mesh *handle)
{
    size_t components = 0;
    if (gcfseg_fiedler_component_count(handle, &components) != GCFSEG_OK)
        return;
    logComponents(components, [handle](size_t c) {
        gcfseg_fiedler_peaks peaks{};
        peaks.struct_size = sizeof peaks;
        if (gcfseg_get_fiedler_peaks(handle, c, &peaks) != GCFSEG_OK)
            return QString();
        std::vector<uint32_t> positions(peaks.n_peaks);
        std::vector<double> prominences(peaks.n_peaks);
        peaks.capacity = peaks.n_peaks;
        peaks.positions = positions.data();
        peaks.prominences = prominences.data();
        if (gcfseg_get_fiedler_peaks(handle, c, &peaks) != GCFSEG_OK)
            return QString();
        QStringList ranked;
        for (size_t i = 0; i < std::min<size_t>(prominences.size(), 10); ++i)
            ranked << QString::number(peaks.level > 0 ? prominences[i] / peaks.level : 0.0, 'g', 3);
        return QString("gcfseg: Fiedler component %1: automatic k = %2, peak rule k = %3; peak "
                       "prominences / level (ranked, counted from %4, a neck needs a gap of %5): %6")
            .arg(c)
            .arg(peaks.automatic_k)
            .arg(peaks.peak_rule_k)
            .arg(peaks.floor_ratio)
            .arg(peaks.gap_ratio)
            .arg(ranked.join(" "));
    });
}
