// A thin C++ layer over gcfseg's C API: an owning handle, error messages for MeshLab, and
// MeshLab's progress callback. No mathematics here: everything is computed by libgcfseg.
#ifndef GCFSEG_MESHLAB_HANDLE_H
#define GCFSEG_MESHLAB_HANDLE_H

#include "mesh_arrays.h"

#include <gcfseg.h>
#include <wrap/callback.h>

#include <QString>
#include <QStringList>
#include <memory>
#include <vector>

struct GcfsegMeshDeleter {
    void operator()(gcfseg_mesh *mesh) const { gcfseg_mesh_free(mesh); }
};
using GcfsegHandle = std::unique_ptr<gcfseg_mesh, GcfsegMeshDeleter>;

// "what failed: status name: the library's message", for MeshLab's error dialog and log.
// Call right after the failed call: the library's message is per thread and per call.
QString gcfsegFailure(const QString &what, gcfseg_status status);

// False (with `error` set) when the loaded libgcfseg has another ABI than the header the
// plugin was built with: a stale libgcfseg.so beside the plugin must not be called.
bool gcfsegAbiMatches(QString &error);

// A handle on a copy of `arrays`, its progress reported to `cb` (may be null); null with
// `error` set when the library rejects the mesh (no face, a non-finite coordinate, ...).
GcfsegHandle newGcfsegHandle(const MeshArrays &arrays, vcg::CallBackPos *cb, QString &error);

// Routes a handle's progress to another MeshLab callback (a later filter call's).
bool setGcfsegProgress(gcfseg_mesh *mesh, vcg::CallBackPos *cb, QString &error);

// Computes the GCF metric with the library's default GCF parameters on the handle (a no-op when
// it holds that metric already): what GCFSEG_WEIGHTS_GCF needs before a Fiedler call.
bool computeDefaultGcfMetric(gcfseg_mesh *mesh, QString &error);

// The labels of the handle's last segmentation, per dense vertex and face.
struct Segmentation {
    size_t count = 0;
    std::vector<uint32_t> vertexLabels;  // GCFSEG_NO_LABEL for a vertex of no face
    std::vector<uint32_t> faceLabels;
};

bool readSegmentation(const gcfseg_mesh *mesh, const MeshArrays &arrays, Segmentation &out,
                      QString &error);

// The warnings of the handle's last segmentation call (gcfseg_warning_count,
// gcfseg_get_warning): what a best-effort call did instead of what was asked (a k above what
// the mesh allows, clamped to the most it allows); empty when it did as asked.
QStringList gcfsegWarnings(const gcfseg_mesh *mesh);

#endif
