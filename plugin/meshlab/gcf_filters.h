// The GCF filters (the geodesic curvature flow metric of "GCF mesh segmentation"): their
// descriptions and parameters. Their apply functions are FilterGcfsegPlugin members
// (gcf_filters.cpp), since they log and keep the refine cache.
#ifndef GCFSEG_MESHLAB_GCF_FILTERS_H
#define GCFSEG_MESHLAB_GCF_FILTERS_H

#include "meshlab_api.h"

#include <QString>

QString gcfSegmentationInfo();
QString gcfDistanceInfo();

void addGcfSegmentationParameters(RichParameterList &parameters);
void addGcfDistanceParameters(RichParameterList &parameters);

#endif
