// The MeshLab headers the shared filter code needs, for the MeshLab version it is built for:
// GCFSEG_MESHLAB_API=2020 (MeshLab 2020.09, Debian bookworm's meshlab) or 2025 (MeshLab
// 2025.07, pymeshlab 2025.7). The two differ here only in where the headers live and in one
// renamed method; their plugin interfaces differ more and have a class each
// (meshlab2020/, meshlab2025/). Scalarm, MeshLab's coordinate type, is float or double as
// MESHLAB_SCALAR says, and must be what the MeshLab the plugin is loaded into was built with.
#ifndef GCFSEG_MESHLAB_API_H
#define GCFSEG_MESHLAB_API_H

#if GCFSEG_MESHLAB_API == 2025
#include <common/ml_document/mesh_document.h>
#include <common/parameters/rich_parameter_list.h>
#elif GCFSEG_MESHLAB_API == 2020
#include <common/filter_parameter/rich_parameter_list.h>
#include <common/meshmodel.h>
#else
#error "GCFSEG_MESHLAB_API must be 2020 or 2025 (the MeshLab version the plugin is built for)"
#endif

#include <wrap/callback.h>

// Parameter names and enum choices, by MeshLab version. MeshLab 2020.09 keeps the .mlx names
// its scripts use (camelCase) and descriptive enum choices. In MeshLab 2025.07 pymeshlab turns
// a parameter name into a Python keyword by lowercasing it and matches an enum given as a
// string against the choices exactly, so there the names and choices are those of gcfseg's
// Python binding (split_connected=True, weights="cotangent", initial_metric="heat").
#if GCFSEG_MESHLAB_API == 2025
#define GCFSEG_BY_API(meshlab2020, meshlab2025) meshlab2025
#else
#define GCFSEG_BY_API(meshlab2020, meshlab2025) meshlab2020
#endif

// Bounding box and normals after the vertices of a new layer are set.
inline void updateBoxAndNormalsOf(MeshModel &model)
{
#if GCFSEG_MESHLAB_API == 2025
    model.updateBoxAndNormals();
#else
    model.UpdateBoxAndNormals();
#endif
}

#endif
