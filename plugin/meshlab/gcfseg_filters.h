// gcfseg's MeshLab filters, independent of MeshLab's plugin interface: their names,
// descriptions, parameters, and the apply functions that convert MeshLab's mesh to the C API's
// arrays, call libgcfseg and write the results back (no mathematics of their own). The plugin
// classes of each MeshLab version (meshlab2020/, meshlab2025/) forward to one GcfsegFilters.
#ifndef GCFSEG_MESHLAB_GCFSEG_FILTERS_H
#define GCFSEG_MESHLAB_GCFSEG_FILTERS_H

#include "gcfseg_handle.h"
#include "mesh_arrays.h"
#include "meshlab_api.h"

#include <functional>
#include <map>
#include <vector>

class GcfsegFilters
{
public:
    // One id per filter: a new filter needs an id, a row in each switch of gcfseg_filters.cpp,
    // and its parameters and apply function (fiedler_filters.cpp, gcf_filters.cpp).
    enum FilterId {
        FP_FIEDLER_SEGMENTATION,
        FP_FIEDLER_REFINE,
        FP_FIEDLER_VECTOR,
        FP_GCF_SEGMENTATION,
        FP_GCF_DISTANCE,
    };
    static std::vector<FilterId> all();

    // The menu entry (also what .mlx scripts name); pymeshlab's name for apply_filter.
    static QString name(FilterId id);
    static QString pythonName(FilterId id);
    static QString info(FilterId id);
    // True for the segmentations (colour and quality), false for the quality fields.
    static bool colours(FilterId id);
    // MeshModel::MM_* masks: what the filter needs, which data it enables, what it changes.
    static int preconditions(FilterId id);
    static int requirements(FilterId id);
    static int postcondition(FilterId id);
    static void addParameters(FilterId id, RichParameterList &parameters);

    // Receives every log line; `warning` for MeshLab's warning level.
    using LogSink = std::function<void(bool warning, const QString &text)>;
    explicit GcfsegFilters(LogSink sink) : sink_(std::move(sink)) {}

    // Runs the filter on the current mesh. Never throws: false with lastError() set (and
    // logged as a warning) when the library, the mesh or a parameter refuses, or on an
    // exception (out of memory copying the mesh); the plugin class reports it MeshLab's way.
    bool apply(FilterId id, MeshDocument &document, const RichParameterList &parameters,
               vcg::CallBackPos *cb);
    const QString &lastError() const { return lastError_; }

    // The last segmentation of a mesh (Fiedler or GCF), kept for "Refine Selected Segment": the
    // C API refines the segmentation a handle holds and has no way to be handed labels from
    // outside, so the handle that made them is kept with the geometry it was made from.
    struct CachedSegmentation {
        MeshArrays arrays;
        GcfsegHandle handle;
    };

private:
    bool applyFiedlerSegmentation(MeshDocument &document, const RichParameterList &parameters,
                                  vcg::CallBackPos *cb);
    bool applyFiedlerRefine(MeshDocument &document, const RichParameterList &parameters,
                            vcg::CallBackPos *cb);
    bool applyFiedlerVector(MeshDocument &document, const RichParameterList &parameters,
                            vcg::CallBackPos *cb);
    bool applyGcfSegmentation(MeshDocument &document, const RichParameterList &parameters,
                              vcg::CallBackPos *cb);
    bool applyGcfDistance(MeshDocument &document, const RichParameterList &parameters,
                          vcg::CallBackPos *cb);
    bool dispatch(FilterId id, MeshDocument &document, const RichParameterList &parameters,
                  vcg::CallBackPos *cb);

    void logInfo(const QString &text) const { sink_(false, text); }
    void logWarning(const QString &text) const { sink_(true, text); }
    // Keeps the message for lastError() and logs it as a warning (meshlabserver and pymeshlab
    // print the log, not only the message). Returns false, for `return fail(...)`.
    bool fail(const QString &message);
    // The handle of this mesh's last segmentation when the mesh is unchanged since, its progress
    // routed to `cb`; else null. It keeps the GCF metric, so GCF calls with other k, sigma,
    // split... (or GCF weights again) skip the long computation. On failure (error set) null too.
    gcfseg_mesh *cachedHandle(MeshModel &model, const MeshArrays &arrays, vcg::CallBackPos *cb,
                              QString &error);
    void logSegmentSizes(const QString &what, const Segmentation &segmentation);
    // Logs each warning of the handle's last segmentation call as a MeshLab warning,
    // "gcfseg: warning: <text>" (best effort: a k too large was clamped; the filter succeeds).
    void logWarnings(const gcfseg_mesh *handle);
    // addSegmentLayers (segment_output.h), each new layer logged with its name and sizes
    // ("gcfseg: layer \"segment 2\": 130 vertices, 240 faces").
    bool addLayers(MeshDocument &document, MeshModel &model, const MeshArrays &arrays,
                   const gcfseg_mesh *handle, const std::vector<uint32_t> &labels, QString &error);
    // Logs line(c) for the first 10 of `components` (stopping at an empty line: a getter
    // failed), then how many were not listed.
    void logComponents(size_t components, const std::function<QString(size_t)> &line);
    // Logs the evidence of the last GCF segmentation's k per component (gcfseg_get_gcf_spectrum):
    // the clusters asked for, the automatic count, the eigengap k, the eigenvalues of N and their
    // gaps.
    void logGcfSpectra(gcfseg_mesh *handle);
    // Logs the evidence of the last Fiedler segmentation's automatic k per component
    // (gcfseg_get_fiedler_peaks): the automatic k and the ranked peak prominences.
    void logFiedlerPeaks(gcfseg_mesh *handle);

    LogSink sink_;
    QString lastError_;
    std::map<int, CachedSegmentation> cache_;  // by MeshModel::id()
};

#endif
