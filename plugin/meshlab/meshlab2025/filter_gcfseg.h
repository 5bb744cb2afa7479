// gcfseg's filters as a MeshLab 2025.07 plugin (FilterPlugin: MeshLab 2025.07 and pymeshlab
// 2025.7, whose load_plugin loads it): a thin adapter; the filters are GcfsegFilters
// (../gcfseg_filters.h).
#ifndef GCFSEG_MESHLAB2025_FILTER_GCFSEG_H
#define GCFSEG_MESHLAB2025_FILTER_GCFSEG_H

#include "gcfseg_filters.h"

#include <common/plugins/interfaces/filter_plugin.h>

class FilterGcfsegPlugin : public QObject, public FilterPlugin
{
    Q_OBJECT
    MESHLAB_PLUGIN_IID_EXPORTER(FILTER_PLUGIN_IID)
    Q_INTERFACES(FilterPlugin)

public:
    FilterGcfsegPlugin();

    QString pluginName() const override;
    QString vendor() const override;
    QString filterName(ActionIDType filter) const override;
    QString pythonFilterName(ActionIDType filter) const override;
    QString filterInfo(ActionIDType filter) const override;
    FilterClass getClass(const QAction *action) const override;
    FilterArity filterArity(const QAction *action) const override;
    int getPreConditions(const QAction *action) const override;
    int getRequirements(const QAction *action) override;
    int postCondition(const QAction *action) const override;
    RichParameterList initParameterList(const QAction *action, const MeshModel &model) override;
    // A failure is MeshLab 2025.07's way: an MLException with gcfseg's message (the GUI's
    // dialog; pymeshlab.PyMeshLabException in Python).
    std::map<std::string, QVariant> applyFilter(const QAction *action, const RichParameterList &parameters,
                                                MeshDocument &document, unsigned int &postConditionMask,
                                                vcg::CallBackPos *cb) override;

private:
    GcfsegFilters::FilterId filterId(const QAction *action) const { return GcfsegFilters::FilterId(ID(action)); }

    GcfsegFilters filters_;
};

#endif
