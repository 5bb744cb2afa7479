#include "gcfseg_handle.h"

#include <exception>
#include <string>

namespace {

// gcfseg's progress callback calling MeshLab's. MeshLab's takes a percentage; both return
// false to cancel. Nothing may unwind into the library, hence the catch-all.
bool forwardProgress(void *userData, float fraction, const char *stage)
{
    vcg::CallBackPos *cb = reinterpret_cast<vcg::CallBackPos *>(userData);
    try {
        int percent = int(fraction * 100.0f + 0.5f);
        return cb(percent < 0 ? 0 : (percent > 100 ? 100 : percent), stage);
    } catch (...) {
        return false;
    }
}

// MeshLab's coordinates as they are stored (float in MeshLab 2020.09's Debian build, double in
// pymeshlab's 2025.07), so the library sees exactly the positions MeshLab holds. One of the two
// is unused in each build.
[[gnu::unused]] gcfseg_status newGcfsegMesh(const float *positions, size_t n, const uint32_t *triangles, size_t m,
                            gcfseg_mesh **out)
{
    return gcfseg_mesh_new_float(positions, n, triangles, m, out);
}

[[gnu::unused]] gcfseg_status newGcfsegMesh(const double *positions, size_t n, const uint32_t *triangles, size_t m,
                            gcfseg_mesh **out)
{
    return gcfseg_mesh_new(positions, n, triangles, m, out);
}

}  // namespace

QString gcfsegFailure(const QString &what, gcfseg_status status)
{
    size_t length = gcfseg_last_error_message(nullptr, 0);
    std::string message(length + 1, '\0');
    gcfseg_last_error_message(&message[0], message.size());
    message.resize(length);
    QString text = QString("%1: %2").arg(what, gcfseg_status_str(int(status)));
    if (!message.empty())
        text += QString(": ") + QString::fromStdString(message);
    return text;
}

bool gcfsegAbiMatches(QString &error)
{
    if (gcfseg_abi_version() == GCFSEG_ABI_VERSION)
        return true;
    error = QString("libgcfseg %1 has ABI version %2 but the plugin was built for ABI %3: "
                    "reinstall the plugin together with its libgcfseg.so")
                .arg(gcfseg_version())
                .arg(gcfseg_abi_version())
                .arg(GCFSEG_ABI_VERSION);
    return false;
}

GcfsegHandle newGcfsegHandle(const MeshArrays &arrays, vcg::CallBackPos *cb, QString &error)
{
    gcfseg_mesh *raw = nullptr;
    gcfseg_status status = newGcfsegMesh(arrays.positions.data(), arrays.vertexCount(),
                                         arrays.triangles.data(), arrays.faceCount(), &raw);
    GcfsegHandle handle(raw);
    if (status != GCFSEG_OK) {
        error = gcfsegFailure("the mesh was rejected", status);
        return nullptr;
    }
    if (!setGcfsegProgress(handle.get(), cb, error))
        return nullptr;
    return handle;
}

bool setGcfsegProgress(gcfseg_mesh *mesh, vcg::CallBackPos *cb, QString &error)
{
    gcfseg_status status = cb ? gcfseg_mesh_set_progress(mesh, forwardProgress, reinterpret_cast<void *>(cb))
                              : gcfseg_mesh_set_progress(mesh, nullptr, nullptr);
    if (status != GCFSEG_OK) {
        error = gcfsegFailure("gcfseg_mesh_set_progress", status);
        return false;
    }
    return true;
}

bool computeDefaultGcfMetric(gcfseg_mesh *mesh, QString &error)
{
    gcfseg_gcf_params params;
    gcfseg_gcf_params_default(&params);
    gcfseg_status status = gcfseg_compute_gcf_metric(mesh, &params);
    if (status != GCFSEG_OK) {
        error = gcfsegFailure("the GCF metric for GCF weights", status);
        return false;
    }
    return true;
}

bool readSegmentation(const gcfseg_mesh *mesh, const MeshArrays &arrays, Segmentation &out,
                      QString &error)
{
    out.vertexLabels.assign(arrays.vertexCount(), GCFSEG_NO_LABEL);
    out.faceLabels.assign(arrays.faceCount(), GCFSEG_NO_LABEL);
    gcfseg_status status = gcfseg_segment_count(mesh, &out.count);
    if (status == GCFSEG_OK)
        status = gcfseg_get_labels(mesh, GCFSEG_VERTEX, out.vertexLabels.data(), out.vertexLabels.size());
    if (status == GCFSEG_OK)
        status = gcfseg_get_labels(mesh, GCFSEG_FACE, out.faceLabels.data(), out.faceLabels.size());
    if (status != GCFSEG_OK) {
        error = gcfsegFailure("reading gcfseg's labels", status);
        return false;
    }
    return true;
}

QStringList gcfsegWarnings(const gcfseg_mesh *mesh)
{
    QStringList out;
    size_t count = 0;
    if (gcfseg_warning_count(mesh, &count) != GCFSEG_OK)
        return out;
    for (size_t i = 0; i < count; ++i) {
        // Two calls, as for the error message; 0 means none (never for a valid index).
        const size_t length = gcfseg_get_warning(mesh, i, nullptr, 0);
        if (length == 0)
            break;
        std::string text(length + 1, '\0');
        gcfseg_get_warning(mesh, i, &text[0], text.size());
        text.resize(length);
        out << QString::fromStdString(text);
    }
    return out;
}
