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

float segmentQuality(uint32_t label) { return label == GCFSEG_NO_LABEL ? -1.0f : float(label); }

struct SavedSelection {
    std::vector<bool> vertices;
    std::vector<bool> faces;
};

SavedSelection saveSelection(const CMeshO &mesh)
{
    SavedSelection saved;
    for (const CVertexO &v : mesh.vert)
        saved.vertices.push_back(v.IsS());
    for (const CFaceO &f : mesh.face)
        saved.faces.push_back(f.IsS());
    return saved;
}

void restoreSelection(CMeshO &mesh, const SavedSelection &saved)
{
    for (size_t i = 0; i < mesh.vert.size(); ++i)
        saved.vertices[i] ? mesh.vert[i].SetS() : mesh.vert[i].ClearS();
    for (size_t i = 0; i < mesh.face.size(); ++i)
        saved.faces[i] ? mesh.face[i].SetS() : mesh.face[i].ClearS();
}

// Selects exactly the faces of `label` and their vertices: what Append copies.
void selectSegment(CMeshO &mesh, const MeshArrays &arrays, const Segmentation &segmentation, uint32_t label)
{
    vcg::tri::UpdateSelection<CMeshO>::Clear(mesh);
    for (size_t f = 0; f < arrays.faceCount(); ++f)
        if (segmentation.faceLabels[f] == label)
            arrays.faces[f]->SetS();
    vcg::tri::UpdateSelection<CMeshO>::VertexFromFaceLoose(mesh);
}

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

void addSegmentLayers(MeshDocument &document, MeshModel &model, const MeshArrays &arrays,
                      const Segmentation &segmentation, const std::vector<uint32_t> &labels)
{
    SavedSelection saved = saveSelection(model.cm);
    for (uint32_t label : labels) {
        selectSegment(model.cm, arrays, segmentation, label);
        QString name = QString("%1 segment %2").arg(model.label()).arg(label);
        MeshModel *layer = document.addNewMesh("", name, false);
        layer->updateDataMask(&model);
        vcg::tri::Append<CMeshO, CMeshO>::Mesh(layer->cm, model.cm, true);
        layer->cm.Tr = model.cm.Tr;
        layer->UpdateBoxAndNormals();
        vcg::tri::UpdateSelection<CMeshO>::Clear(layer->cm);
    }
    restoreSelection(model.cm, saved);
}

void writeVertexField(MeshModel &model, const MeshArrays &arrays, const std::vector<double> &field,
                      float fill, bool colour)
{
    model.updateDataMask(MeshModel::MM_VERTQUALITY | (colour ? MeshModel::MM_VERTCOLOR : 0));
    for (size_t v = 0; v < arrays.vertexCount(); ++v)
        arrays.vertices[v]->Q() = std::isfinite(field[v]) ? float(field[v]) : fill;
    if (!colour)
        return;
    // The ramp spans the field's own values, so that `fill` (a vertex the field does not
    // reach) does not squeeze the colours of the others.
    float low = INFINITY, high = -INFINITY;
    for (double value : field)
        if (std::isfinite(value)) {
            low = std::min(low, float(value));
            high = std::max(high, float(value));
        }
    if (low <= high)
        vcg::tri::UpdateColor<CMeshO>::PerVertexQualityRamp(model.cm, low, high);
    else
        vcg::tri::UpdateColor<CMeshO>::PerVertexQualityRamp(model.cm);
}
