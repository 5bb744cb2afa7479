// The Fiedler-vector filters: their descriptions and parameters. Their apply functions are
// FilterGcfsegPlugin members (fiedler_filters.cpp), since they log and keep the refine cache.
#ifndef GCFSEG_MESHLAB_FIEDLER_FILTERS_H
#define GCFSEG_MESHLAB_FIEDLER_FILTERS_H

#include "meshlab_api.h"
#include <gcfseg.h>

#include <QString>

QString fiedlerSegmentationInfo();
QString fiedlerRefineInfo();
QString fiedlerVectorInfo();

void addFiedlerSegmentationParameters(RichParameterList &parameters);

// The homogenise option of both segmentation filters: segment an isotropically remeshed copy
// and carry the labels back (gcfseg_*_segment_homogenised). `homogenise` and
// `targetEdgeLength` (0: the library's default length).
void addHomogeniseParameters(RichParameterList &parameters);
bool homogeniseChosen(const RichParameterList &parameters, gcfseg_remesh_params &remesh, QString &error);
void addFiedlerRefineParameters(RichParameterList &parameters);
void addFiedlerVectorParameters(RichParameterList &parameters);

#endif
