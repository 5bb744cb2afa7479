#include "filter_gcfseg.h"

FilterGcfsegPlugin::FilterGcfsegPlugin()
    : filters_([this](bool warning, const QString &text) {
          log(warning ? GLLogStream::WARNING : GLLogStream::FILTER, text.toStdString());
      })
{
    for (GcfsegFilters::FilterId id : GcfsegFilters::all()) {
        typeList.push_back(id);
        actionList.push_back(new QAction(filterName(id), this));
    }
}

QString FilterGcfsegPlugin::pluginName() const { return "FilterGcfseg"; }

QString FilterGcfsegPlugin::vendor() const { return "gcfseg"; }

QString FilterGcfsegPlugin::filterName(ActionIDType filter) const
{
    return GcfsegFilters::name(GcfsegFilters::FilterId(filter));
}

QString FilterGcfsegPlugin::pythonFilterName(ActionIDType filter) const
{
    return GcfsegFilters::pythonName(GcfsegFilters::FilterId(filter));
}

QString FilterGcfsegPlugin::filterInfo(ActionIDType filter) const
{
    return GcfsegFilters::info(GcfsegFilters::FilterId(filter));
}

FilterPlugin::FilterClass FilterGcfsegPlugin::getClass(const QAction *action) const
{
    return GcfsegFilters::colours(filterId(action)) ? FilterClass(FaceColoring | Quality) : Quality;
}

FilterPlugin::FilterArity FilterGcfsegPlugin::filterArity(const QAction *) const { return SINGLE_MESH; }

int FilterGcfsegPlugin::getPreConditions(const QAction *action) const
{
    return GcfsegFilters::preconditions(filterId(action));
}

int FilterGcfsegPlugin::getRequirements(const QAction *action)
{
    return GcfsegFilters::requirements(filterId(action));
}

int FilterGcfsegPlugin::postCondition(const QAction *action) const
{
    return GcfsegFilters::postcondition(filterId(action));
}

RichParameterList FilterGcfsegPlugin::initParameterList(const QAction *action, const MeshModel &)
{
    RichParameterList parameters;
    GcfsegFilters::addParameters(filterId(action), parameters);
    return parameters;
}

std::map<std::string, QVariant> FilterGcfsegPlugin::applyFilter(const QAction *action,
                                                                const RichParameterList &parameters,
                                                                MeshDocument &document, unsigned int &,
                                                                vcg::CallBackPos *cb)
{
    if (!filters_.apply(filterId(action), document, parameters, cb))
        throw MLException("gcfseg: " + filters_.lastError());
    return {};
}
