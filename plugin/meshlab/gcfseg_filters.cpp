#include "gcfseg_filters.h"

#include "fiedler_filters.h"
#include "gcf_filters.h"
#include "segment_output.h"

#include <algorithm>
#include <exception>
#include <new>

std::vector<GcfsegFilters::FilterId> GcfsegFilters::all()
{
    return {FP_FIEDLER_SEGMENTATION, FP_FIEDLER_REFINE, FP_FIEDLER_VECTOR, FP_GCF_SEGMENTATION, FP_GCF_DISTANCE};
}

// The menu entries. "(gcfseg)" tells the user which plugin a filter comes from, and the names
// are what .mlx scripts refer to: do not rename them lightly.
QString GcfsegFilters::name(FilterId id)
{
    switch (id) {
    case FP_FIEDLER_SEGMENTATION: return "Fiedler Segmentation (gcfseg)";
    case FP_FIEDLER_REFINE: return "Refine Selected Segment (gcfseg Fiedler)";
    case FP_FIEDLER_VECTOR: return "Fiedler Vector to Vertex Quality (gcfseg)";
    case FP_GCF_SEGMENTATION: return "GCF Segmentation (gcfseg)";
    case FP_GCF_DISTANCE: return "GCF Distance from Vertex to Vertex Quality (gcfseg)";
    }
    return "Unknown gcfseg filter";
}

// pymeshlab's names (MeshLab 2025.07's pythonFilterName): its verbs and word order, as in
// compute_segmentation_*, compute_scalar_by_*_per_vertex. Python scripts call them: keep them.
QString GcfsegFilters::pythonName(FilterId id)
{
    switch (id) {
    case FP_FIEDLER_SEGMENTATION: return "compute_segmentation_fiedler";
    case FP_FIEDLER_REFINE: return "compute_segmentation_fiedler_refine_selected";
    case FP_FIEDLER_VECTOR: return "compute_scalar_by_fiedler_vector_per_vertex";
    case FP_GCF_SEGMENTATION: return "compute_segmentation_gcf";
    case FP_GCF_DISTANCE: return "compute_scalar_by_gcf_distance_per_vertex";
    }
    return "unknown_gcfseg_filter";
}

QString GcfsegFilters::info(FilterId id)
{
    switch (id) {
    case FP_FIEDLER_SEGMENTATION: return fiedlerSegmentationInfo();
    case FP_FIEDLER_REFINE: return fiedlerRefineInfo();
    case FP_FIEDLER_VECTOR: return fiedlerVectorInfo();
    case FP_GCF_SEGMENTATION: return gcfSegmentationInfo();
    case FP_GCF_DISTANCE: return gcfDistanceInfo();
    }
    return "Unknown gcfseg filter";
}

// Segmentations colour the mesh and write quality: MeshLab lists them under "Color Creation
// and Processing" and "Quality Measure and Computations"; the Fiedler vector and the GCF
// distance are quality fields only.
bool GcfsegFilters::colours(FilterId id)
{
    return id == FP_FIEDLER_SEGMENTATION || id == FP_FIEDLER_REFINE || id == FP_GCF_SEGMENTATION;
}

// Greys the entries out for point clouds; apply still refuses a faceless mesh itself, since
// meshlabserver and pymeshlab do not check preconditions.
int GcfsegFilters::preconditions(FilterId id)
{
    if (id == FP_FIEDLER_REFINE)
        return MeshModel::MM_FACENUMBER | MeshModel::MM_FACEFLAGSELECT;
    return MeshModel::MM_FACENUMBER;
}

int GcfsegFilters::requirements(FilterId id)
{
    return colours(id) ? segmentationOutputMask() : int(MeshModel::MM_VERTQUALITY);
}

int GcfsegFilters::postcondition(FilterId id)
{
    return colours(id) ? segmentationOutputMask() : MeshModel::MM_VERTQUALITY | MeshModel::MM_VERTCOLOR;
}

void GcfsegFilters::addParameters(FilterId id, RichParameterList &parameters)
{
    switch (id) {
    case FP_FIEDLER_SEGMENTATION: addFiedlerSegmentationParameters(parameters); break;
    case FP_FIEDLER_REFINE: addFiedlerRefineParameters(parameters); break;
    case FP_FIEDLER_VECTOR: addFiedlerVectorParameters(parameters); break;
    case FP_GCF_SEGMENTATION: addGcfSegmentationParameters(parameters); break;
    case FP_GCF_DISTANCE: addGcfDistanceParameters(parameters); break;
    }
}

bool GcfsegFilters::apply(FilterId id, MeshDocument &document, const RichParameterList &parameters,
                          vcg::CallBackPos *cb)
{
    lastError_.clear();
    QString error;
    if (!gcfsegAbiMatches(error))
        return fail(error);
    if (document.mm() == nullptr)
        return fail("no current mesh");
    // libgcfseg never throws, but copying a large mesh can run out of memory, and an
    // exception escaping a plugin would take MeshLab down with it.
    try {
        return dispatch(id, document, parameters, cb);
    } catch (const std::bad_alloc &) {
        return fail("out of memory while copying the mesh for gcfseg");
    } catch (const std::exception &e) {
        return fail(QString("unexpected error: %1").arg(e.what()));
    } catch (...) {
        return fail("unexpected error");
    }
}

bool GcfsegFilters::dispatch(FilterId id, MeshDocument &document, const RichParameterList &parameters,
                             vcg::CallBackPos *cb)
{
    switch (id) {
    case FP_FIEDLER_SEGMENTATION: return applyFiedlerSegmentation(document, parameters, cb);
    case FP_FIEDLER_REFINE: return applyFiedlerRefine(document, parameters, cb);
    case FP_FIEDLER_VECTOR: return applyFiedlerVector(document, parameters, cb);
    case FP_GCF_SEGMENTATION: return applyGcfSegmentation(document, parameters, cb);
    case FP_GCF_DISTANCE: return applyGcfDistance(document, parameters, cb);
    }
    return fail("unknown gcfseg filter");
}

bool GcfsegFilters::fail(const QString &message)
{
    lastError_ = message;
    logWarning("gcfseg: " + message);
    return false;
}

gcfseg_mesh *GcfsegFilters::cachedHandle(MeshModel &model, const MeshArrays &arrays,
                                             vcg::CallBackPos *cb, QString &error)
{
    auto cached = cache_.find(model.id());
    if (cached == cache_.end() || !sameGeometry(arrays, cached->second.arrays))
        return nullptr;
    gcfseg_mesh *handle = cached->second.handle.get();
    return setGcfsegProgress(handle, cb, error) ? handle : nullptr;
}

void GcfsegFilters::logSegmentSizes(const QString &what, const Segmentation &segmentation)
{
    std::vector<size_t> sizes(segmentation.count, 0);
    for (uint32_t label : segmentation.faceLabels)
        if (label < sizes.size())
            ++sizes[label];
    QStringList parts;
    for (size_t size : sizes)
        parts << QString::number(size);
    logInfo(QString("gcfseg: %1: %2 segments, faces per segment: %3")
                           .arg(what)
                           .arg(segmentation.count)
                           .arg(parts.join(" ")));
}

void GcfsegFilters::logWarnings(const gcfseg_mesh *handle)
{
    for (const QString &text : gcfsegWarnings(handle))
        logWarning("gcfseg: warning: " + text);
}

bool GcfsegFilters::addLayers(MeshDocument &document, MeshModel &model, const MeshArrays &arrays,
                                   const gcfseg_mesh *handle, const std::vector<uint32_t> &labels,
                                   QString &error)
{
    std::vector<SegmentLayer> added;
    if (!addSegmentLayers(document, model, arrays, handle, labels, added, error))
        return false;
    for (const SegmentLayer &layer : added)
        logInfo(QString("gcfseg: layer \"%1\": segment %2, %3 vertices, %4 faces")
                               .arg(layer.name)
                               .arg(layer.segment)
                               .arg(qulonglong(layer.vertices))
                               .arg(qulonglong(layer.faces)));
    return true;
}

void GcfsegFilters::logComponents(size_t components, const std::function<QString(size_t)> &line)
{
    const size_t shown = std::min<size_t>(components, 10);
    for (size_t c = 0; c < shown; ++c) {
        const QString text = line(c);
        if (text.isEmpty())
            return;
        logInfo(text);
    }
    if (components > shown)
        logInfo(QString("gcfseg: (%1 more components not listed)").arg(components - shown));
}
