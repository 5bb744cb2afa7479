// The Fiedler-vector filters: their descriptions and parameters. Their apply functions are
// FilterGcfsegPlugin members (fiedler_filters.cpp), since they log and keep the refine cache.
#ifndef GCFSEG_MESHLAB_FIEDLER_FILTERS_H
#define GCFSEG_MESHLAB_FIEDLER_FILTERS_H

#include <common/filter_parameter/rich_parameter_list.h>

#include <QString>

QString fiedlerSegmentationInfo();
QString fiedlerRefineInfo();
QString fiedlerVectorInfo();

void addFiedlerSegmentationParameters(RichParameterList &parameters);
void addFiedlerRefineParameters(RichParameterList &parameters);
void addFiedlerVectorParameters(RichParameterList &parameters);

#endif
