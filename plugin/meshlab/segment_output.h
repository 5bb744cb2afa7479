// Writes gcfseg's results into MeshLab's mesh: colours, quality, one layer per segment.
#ifndef GCFSEG_MESHLAB_SEGMENT_OUTPUT_H
#define GCFSEG_MESHLAB_SEGMENT_OUTPUT_H

#include "gcfseg_handle.h"
#include "mesh_arrays.h"

#include <common/meshmodel.h>

// MeshLab's mask of what writeSegmentation changes (the filters' postCondition).
int segmentationOutputMask();

// A colour per segment on faces and vertices, and the segment id as face and vertex quality
// (so that MeshLab's "Select by Face Quality" and "Split" filters work on it). A vertex of no
// face gets quality -1 and grey.
void writeSegmentation(MeshModel &model, const MeshArrays &arrays, const Segmentation &segmentation);

// A new layer for each segment of `labels`, named "<mesh> segment <id>", holding that segment's
// faces (with the colours and qualities just written). The source mesh stays the current one,
// and its selection is left as it was.
void addSegmentLayers(MeshDocument &document, MeshModel &model, const MeshArrays &arrays,
                      const Segmentation &segmentation, const std::vector<uint32_t> &labels);

// A per-vertex field (the Fiedler vector, a GCF distance) as vertex quality; NaN or infinity (a
// vertex the field does not cover) becomes `fill`. With `colour`, vertices are also coloured by
// MeshLab's quality ramp over the field's finite values.
void writeVertexField(MeshModel &model, const MeshArrays &arrays, const std::vector<double> &field,
                      float fill, bool colour);

#endif
