#include "segment_output.h"

#include <vcg/complex/append.h>

#include <algorithm>
#include <cmath>

namespace {

const vcg::Color4b kNoSegmentColour(128, 128, 128, 255);

// MeshLab's own distinct-colour palette, so segments look as MeshLab's other tools colour them.
vcg::Color4b segmentColour(uint32_t label, size_t count)
{
    if (label == GCFSEG_NO_LABEL)
        return kNoSegmentColour;
    return vcg::Color4b::Scatter(int(count), int(label));
}

Scalarm segmentQuality(uint32_t label) { return label == GCFSEG_NO_LABEL ? Scalarm(-1) : Scalarm(label); }

}  // namespace

int segmentationOutputMask()
{
    return MeshModel::MM_VERTCOLOR | MeshModel::MM_FACECOLOR | MeshModel::MM_VERTQUALITY |
           MeshModel::MM_FACEQUALITY;
}

void writeSegmentation(MeshModel &model, const MeshArrays &arrays, const Segmentation &segmentation)
{
    model.updateDataMask(segmentationOutputMask());
    for (size_t f = 0; f < arrays.faceCount(); ++f) {
        arrays.faces[f]->C() = segmentColour(segmentation.faceLabels[f], segmentation.count);
        arrays.faces[f]->Q() = segmentQuality(segmentation.faceLabels[f]);
    }
    for (size_t v = 0; v < arrays.vertexCount(); ++v) {
        arrays.vertices[v]->C() = segmentColour(segmentation.vertexLabels[v], segmentation.count);
        arrays.vertices[v]->Q() = segmentQuality(segmentation.vertexLabels[v]);
    }
}

bool showsSegmentation(const MeshModel &model, const MeshArrays &arrays, const Segmentation &segmentation)
{
    if (!model.hasDataMask(MeshModel::MM_FACEQUALITY))
        return false;
    for (size_t f = 0; f < arrays.faceCount(); ++f)
        if (arrays.faces[f]->Q() != segmentQuality(segmentation.faceLabels[f]))
            return false;
    return true;
}

bool addSegmentLayers(MeshDocument &document, MeshModel &model, const MeshArrays &arrays,
                      const gcfseg_mesh *handle, const std::vector<uint32_t> &labels,
                      std::vector<SegmentLayer> &added, QString &error)
{
    for (uint32_t label : labels) {
        // The segment as the C API gives it: the caller's vertex and face ids, and triangles
        // re-indexed onto those vertices. Sizes first, then the arrays.
        gcfseg_segment_mesh part{};
        part.struct_size = sizeof part;
        gcfseg_status status = gcfseg_get_segment_mesh(handle, label, &part);
        std::vector<uint32_t> vertices(part.n_vertices), faces(part.n_faces), triangles(3 * part.n_faces);
        part.vertex_capacity = vertices.size();
        part.vertices = vertices.data();
        part.face_capacity = faces.size();
        part.faces = faces.data();
        part.triangles = triangles.data();
        if (status == GCFSEG_OK)
            status = gcfseg_get_segment_mesh(handle, label, &part);
        if (status != GCFSEG_OK) {
            error = gcfsegFailure(QString("segment %1 as a mesh").arg(label), status);
            return false;
        }
        MeshModel *layer = document.addNewMesh("", QString("segment %1").arg(label), false);
        layer->updateDataMask(&model);
        CMeshO &cm = layer->cm;
        cm.textures = model.cm.textures;
        cm.normalmaps = model.cm.normalmaps;
        vcg::tri::Allocator<CMeshO>::AddVertices(cm, vertices.size());
        for (size_t i = 0; i < vertices.size(); ++i)
            cm.vert[i].ImportData(*arrays.vertices[vertices[i]]);
        vcg::tri::Allocator<CMeshO>::AddFaces(cm, faces.size());
        for (size_t j = 0; j < faces.size(); ++j) {
            CFaceO &face = cm.face[j];
            for (int corner = 0; corner < 3; ++corner)
                face.V(corner) = &cm.vert[triangles[3 * j + size_t(corner)]];
            face.ImportData(*arrays.faces[faces[j]]);  // colour, quality, flags, wedge data
        }
        cm.Tr = model.cm.Tr;
        vcg::tri::UpdateSelection<CMeshO>::Clear(cm);
        updateBoxAndNormalsOf(*layer);
        added.push_back(SegmentLayer{label, layer->label(), size_t(cm.vn), size_t(cm.fn)});
    }
    return true;
}

void writeVertexField(MeshModel &model, const MeshArrays &arrays, const std::vector<double> &field,
                      Scalarm fill, bool colour)
{
    model.updateDataMask(MeshModel::MM_VERTQUALITY | (colour ? MeshModel::MM_VERTCOLOR : 0));
    for (size_t v = 0; v < arrays.vertexCount(); ++v)
        arrays.vertices[v]->Q() = std::isfinite(field[v]) ? Scalarm(field[v]) : fill;
    if (!colour)
        return;
    // The ramp spans the field's own values, so that `fill` (a vertex the field does not
    // reach) does not squeeze the colours of the others.
    Scalarm low = INFINITY, high = -INFINITY;
    for (double value : field)
        if (std::isfinite(value)) {
            low = std::min(low, Scalarm(value));
            high = std::max(high, Scalarm(value));
        }
    if (low <= high)
        vcg::tri::UpdateColor<CMeshO>::PerVertexQualityRamp(model.cm, low, high);
    else
        vcg::tri::UpdateColor<CMeshO>::PerVertexQualityRamp(model.cm);
}
