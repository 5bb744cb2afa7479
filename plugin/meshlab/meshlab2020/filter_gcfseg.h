// gcfseg's filters as a MeshLab 2020.09 plugin (MeshFilterInterface, Debian bookworm's
// meshlab and meshlabserver): a thin adapter; the filters are GcfsegFilters (../gcfseg_filters.h).
#ifndef GCFSEG_MESHLAB2020_FILTER_GCFSEG_H
#define GCFSEG_MESHLAB2020_FILTER_GCFSEG_H

#include "gcfseg_filters.h"

#include <common/interfaces.h>

class FilterGcfsegPlugin : public QObject, public MeshFilterInterface
{
    Q_OBJECT
    MESHLAB_PLUGIN_IID_EXPORTER(MESH_FILTER_INTERFACE_IID)
    Q_INTERFACES(MeshFilterInterface)

public:
    FilterGcfsegPlugin();

    QString pluginName() const override;
    QString filterName(FilterIDType filter) const override;
    QString filterInfo(FilterIDType filter) const override;
    FilterClass getClass(QAction *action) override;
    FILTER_ARITY filterArity(QAction *action) const override;
    int getPreConditions(QAction *action) const override;
    int getRequirements(QAction *action) override;
    int postCondition(QAction *action) const override;
    void initParameterSet(QAction *action, MeshModel &model, RichParameterList &parameters) override;
    // A failure is MeshLab 2020.09's way: false, with errorMessage for the GUI's dialog.
    bool applyFilter(QAction *action, MeshDocument &document, const RichParameterList &parameters,
                     vcg::CallBackPos *cb) override;

private:
    GcfsegFilters::FilterId filterId(QAction *action) const { return GcfsegFilters::FilterId(ID(action)); }

    GcfsegFilters filters_;
};

#endif
