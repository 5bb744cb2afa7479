// gcfseg's MeshLab filter plugin: spectral segmentation in MeshLab's Filters menu and in
// meshlabserver scripts. The plugin converts MeshLab's mesh to the C API's arrays, calls
// libgcfseg, and writes the results back; it holds no mathematics of its own.
#ifndef GCFSEG_MESHLAB_FILTER_GCFSEG_H
#define GCFSEG_MESHLAB_FILTER_GCFSEG_H

#include "gcfseg_handle.h"
#include "mesh_arrays.h"

#include <common/interfaces.h>

#include <functional>
#include <map>

class FilterGcfsegPlugin : public QObject, public MeshFilterInterface
{
    Q_OBJECT
    MESHLAB_PLUGIN_IID_EXPORTER(MESH_FILTER_INTERFACE_IID)
    Q_INTERFACES(MeshFilterInterface)

public:
    // One id per menu entry: a new filter needs an id, a row in each switch of
    // filter_gcfseg.cpp, and its parameters and apply function (fiedler_filters.cpp,
    // gcf_filters.cpp).
    enum FilterId {
        FP_FIEDLER_SEGMENTATION,
        FP_FIEDLER_REFINE,
        FP_FIEDLER_VECTOR,
        FP_GCF_SEGMENTATION,
        FP_GCF_DISTANCE,
    };

    FilterGcfsegPlugin();

    QString pluginName() const override;
    QString filterName(FilterIDType filter) const override;
    QString filterInfo(FilterIDType filter) const override;
    FilterClass getClass(QAction *action) override;
    FILTER_ARITY filterArity(QAction *action) const override;
    int getPreConditions(QAction *action) const override;
    int getRequirements(QAction *action) override;
    int postCondition(QAction *action) const override;
    void initParameterSet(QAction *action, MeshModel &model, RichParameterList &parameters) override;
    bool applyFilter(QAction *action, MeshDocument &document, const RichParameterList &parameters,
                     vcg::CallBackPos *cb) override;

    // The last segmentation of a mesh (Fiedler or GCF), kept for "Refine Selected Segment": the C API refines
    // the segmentation a handle holds and has no way to be handed labels from outside, so the
    // handle that made them is kept with the geometry it was made from.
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
    bool dispatch(FilterIDType id, MeshDocument &document, const RichParameterList &parameters,
                  vcg::CallBackPos *cb);

    // Sets MeshLab's error message (shown in the GUI's dialog) and logs it as a warning
    // (meshlabserver prints the log, not the message). Returns false, for `return fail(...)`.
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
    // the k used, the automatic k, the eigenvalues of N and their gaps.
    void logGcfSpectra(gcfseg_mesh *handle);
    // Logs the evidence of the last Fiedler segmentation's automatic k per component
    // (gcfseg_get_fiedler_peaks): the automatic k and the ranked peak prominences.
    void logFiedlerPeaks(gcfseg_mesh *handle);

    std::map<int, CachedSegmentation> cache_;  // by MeshModel::id()
};

#endif
