#include "filter_gcfseg.h"

#include "fiedler_filters.h"
#include "gcf_filters.h"
#include "segment_output.h"

#include <algorithm>
#include <exception>
#include <new>

FilterGcfsegPlugin::FilterGcfsegPlugin()
{
    typeList << FP_FIEDLER_SEGMENTATION << FP_FIEDLER_REFINE << FP_FIEDLER_VECTOR << FP_GCF_SEGMENTATION
             << FP_GCF_DISTANCE;
    for (FilterIDType id : types())
        actionList << new QAction(filterName(id), this);
}

QString FilterGcfsegPlugin::pluginName() const { return "FilterGcfseg"; }

// The menu entries. "(gcfseg)" tells the user which plugin a filter comes from, and the names
// are what .mlx scripts refer to: do not rename them lightly.
QString FilterGcfsegPlugin::filterName(FilterIDType filter) const
{
    switch (filter) {
    case FP_FIEDLER_SEGMENTATION: return "Fiedler Segmentation (gcfseg)";
    case FP_FIEDLER_REFINE: return "Refine Selected Segment (gcfseg Fiedler)";
    case FP_FIEDLER_VECTOR: return "Fiedler Vector to Vertex Quality (gcfseg)";
    case FP_GCF_SEGMENTATION: return "GCF Segmentation (gcfseg)";
    case FP_GCF_DISTANCE: return "GCF Distance from Vertex to Vertex Quality (gcfseg)";
    }
    return "Unknown gcfseg filter";
}

QString FilterGcfsegPlugin::filterInfo(FilterIDType filter) const
{
    switch (filter) {
    case FP_FIEDLER_SEGMENTATION: return fiedlerSegmentationInfo();
    case FP_FIEDLER_REFINE: return fiedlerRefineInfo();
    case FP_FIEDLER_VECTOR: return fiedlerVectorInfo();
    case FP_GCF_SEGMENTATION: return gcfSegmentationInfo();
    case FP_GCF_DISTANCE: return gcfDistanceInfo();
    }
    return "Unknown gcfseg filter";
}

// Segmentations colour the mesh and write quality: they appear under "Color Creation and
// Processing" and "Quality Measure and Computations"; the Fiedler vector and the GCF distance
// are quality fields.
MeshFilterInterface::FilterClass FilterGcfsegPlugin::getClass(QAction *action)
{
    switch (ID(action)) {
    case FP_FIEDLER_SEGMENTATION:
    case FP_FIEDLER_REFINE:
    case FP_GCF_SEGMENTATION: return FilterClass(FaceColoring | Quality);
    case FP_FIEDLER_VECTOR:
    case FP_GCF_DISTANCE: return Quality;
    }
    return Quality;
}

MeshFilterInterface::FILTER_ARITY FilterGcfsegPlugin::filterArity(QAction *) const { return SINGLE_MESH; }

// Greys the entries out for point clouds; applyFilter still refuses a faceless mesh itself,
// since meshlabserver does not check preconditions.
int FilterGcfsegPlugin::getPreConditions(QAction *action) const
{
    if (ID(action) == FP_FIEDLER_REFINE)
        return MeshModel::MM_FACENUMBER | MeshModel::MM_FACEFLAGSELECT;
    return MeshModel::MM_FACENUMBER;
}

int FilterGcfsegPlugin::getRequirements(QAction *action)
{
    if (ID(action) == FP_FIEDLER_VECTOR || ID(action) == FP_GCF_DISTANCE)
        return MeshModel::MM_VERTQUALITY;
    return segmentationOutputMask();
}

int FilterGcfsegPlugin::postCondition(QAction *action) const
{
    if (ID(action) == FP_FIEDLER_VECTOR || ID(action) == FP_GCF_DISTANCE)
        return MeshModel::MM_VERTQUALITY | MeshModel::MM_VERTCOLOR;
    return segmentationOutputMask();
}

void FilterGcfsegPlugin::initParameterSet(QAction *action, MeshModel &, RichParameterList &parameters)
{
    switch (ID(action)) {
    case FP_FIEDLER_SEGMENTATION: addFiedlerSegmentationParameters(parameters); break;
    case FP_FIEDLER_REFINE: addFiedlerRefineParameters(parameters); break;
    case FP_FIEDLER_VECTOR: addFiedlerVectorParameters(parameters); break;
    case FP_GCF_SEGMENTATION: addGcfSegmentationParameters(parameters); break;
    case FP_GCF_DISTANCE: addGcfDistanceParameters(parameters); break;
    }
}

bool FilterGcfsegPlugin::applyFilter(QAction *action, MeshDocument &document,
                                     const RichParameterList &parameters, vcg::CallBackPos *cb)
{
    errorMessage.clear();
    QString error;
    if (!gcfsegAbiMatches(error))
        return fail(error);
    if (document.mm() == nullptr)
        return fail("no current mesh");
    // libgcfseg never throws, but copying a large mesh can run out of memory, and an
    // exception escaping a plugin would take MeshLab down with it.
    try {
        return dispatch(ID(action), document, parameters, cb);
    } catch (const std::bad_alloc &) {
        return fail("out of memory while copying the mesh for gcfseg");
    } catch (const std::exception &e) {
        return fail(QString("unexpected error: %1").arg(e.what()));
    } catch (...) {
        return fail("unexpected error");
    }
}

bool FilterGcfsegPlugin::dispatch(FilterIDType id, MeshDocument &document,
                                  const RichParameterList &parameters, vcg::CallBackPos *cb)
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

bool FilterGcfsegPlugin::fail(const QString &message)
{
    errorMessage = message;
    Log(GLLogStream::WARNING, qUtf8Printable("gcfseg: " + message));
    return false;
}

gcfseg_mesh *FilterGcfsegPlugin::cachedHandle(MeshModel &model, const MeshArrays &arrays,
                                             vcg::CallBackPos *cb, QString &error)
{
    auto cached = cache_.find(model.id());
    if (cached == cache_.end() || !sameGeometry(arrays, cached->second.arrays))
        return nullptr;
    gcfseg_mesh *handle = cached->second.handle.get();
    return setGcfsegProgress(handle, cb, error) ? handle : nullptr;
}

void FilterGcfsegPlugin::logSegmentSizes(const QString &what, const Segmentation &segmentation)
{
    std::vector<size_t> sizes(segmentation.count, 0);
    for (uint32_t label : segmentation.faceLabels)
        if (label < sizes.size())
            ++sizes[label];
    QStringList parts;
    for (size_t size : sizes)
        parts << QString::number(size);
    Log(qUtf8Printable(QString("gcfseg: %1: %2 segments, faces per segment: %3")
                           .arg(what)
                           .arg(segmentation.count)
                           .arg(parts.join(" "))));
}

void FilterGcfsegPlugin::logWarnings(const gcfseg_mesh *handle)
{
    for (const QString &warning : gcfsegWarnings(handle))
        Log(GLLogStream::WARNING, "%s", qUtf8Printable("gcfseg: warning: " + warning));
}

bool FilterGcfsegPlugin::addLayers(MeshDocument &document, MeshModel &model, const MeshArrays &arrays,
                                   const gcfseg_mesh *handle, const std::vector<uint32_t> &labels,
                                   QString &error)
{
    std::vector<SegmentLayer> added;
    if (!addSegmentLayers(document, model, arrays, handle, labels, added, error))
        return false;
    for (const SegmentLayer &layer : added)
        Log(qUtf8Printable(QString("gcfseg: layer \"%1\": segment %2, %3 vertices, %4 faces")
                               .arg(layer.name)
                               .arg(layer.segment)
                               .arg(qulonglong(layer.vertices))
                               .arg(qulonglong(layer.faces))));
    return true;
}

MESHLAB_PLUGIN_NAME_EXPORTER(FilterGcfsegPlugin)

void FilterGcfsegPlugin::logComponents(size_t components, const std::function<QString(size_t)> &line)
{
    const size_t shown = std::min<size_t>(components, 10);
    for (size_t c = 0; c < shown; ++c) {
        const QString text = line(c);
        if (text.isEmpty())
            return;
        Log(qUtf8Printable(text));
    }
    if (components > shown)
        Log(qUtf8Printable(QString("gcfseg: (%1 more components not listed)").arg(components - shown)));
}
