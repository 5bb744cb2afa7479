// Writes gcfseg's results into MeshLab's mesh: colours, quality, one layer per segment.
#ifndef GCFSEG_MESHLAB_SEGMENT_OUTPUT_H
#define GCFSEG_MESHLAB_SEGMENT_OUTPUT_H

#include "gcfseg_handle.h"
#include "mesh_arrays.h"

#include "meshlab_api.h"

// MeshLab's mask of what writeSegmentation changes (the filters' postCondition).
int segmentationOutputMask();

// A colour per segment on faces and vertices, and the segment id as face and vertex quality
// (so that MeshLab's "Select by Face Quality" and "Split" filters work on it). A vertex of no
// face gets quality -1 and grey.
void writeSegmentation(MeshModel &model, const MeshArrays &arrays, const Segmentation &segmentation);

// True when the face quality of `model` is `segmentation`'s face labels as writeSegmentation
// writes them: the mesh still shows that segmentation.
bool showsSegmentation(const MeshModel &model, const MeshArrays &arrays, const Segmentation &segmentation);

// A new layer for each segment of `labels`, named "segment <id>" (MeshLab appends "(1)", ...
// to a name already taken), holding the mesh gcfseg_get_segment_mesh gives for it on `handle`:
// that segment's faces in increasing order and the vertices they use, re-indexed, each with
// the colour, quality and other data of its element in `model` (written just before). The
// source mesh stays the current one, untouched. `added` gets each layer's segment, name and
// sizes. False with `error` set when the C API fails.
struct SegmentLayer {
    uint32_t segment;
    QString name;
    size_t vertices, faces;
};
bool addSegmentLayers(MeshDocument &document, MeshModel &model, const MeshArrays &arrays,
                      const gcfseg_mesh *handle, const std::vector<uint32_t> &labels,
                      std::vector<SegmentLayer> &added, QString &error);

// A per-vertex field (the Fiedler vector, a GCF distance) as vertex quality; NaN or infinity (a
// vertex the field does not cover) becomes `fill`. With `colour`, vertices are also coloured by
// MeshLab's quality ramp over the field's finite values.
void writeVertexField(MeshModel &model, const MeshArrays &arrays, const std::vector<double> &field,
                      Scalarm fill, bool colour);

#endif
