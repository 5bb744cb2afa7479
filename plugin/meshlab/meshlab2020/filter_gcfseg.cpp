#include "filter_gcfseg.h"

// MeshLab 2020.09's Log is printf-like: the text goes in as "%s", so that a '%' in a message
// (a file name, a percentage) is printed, not interpreted.
FilterGcfsegPlugin::FilterGcfsegPlugin()
    : filters_([this](bool warning, const QString &text) {
          Log(warning ? GLLogStream::WARNING : GLLogStream::FILTER, "%s", qUtf8Printable(text));
      })
{
    for (GcfsegFilters::FilterId id : GcfsegFilters::all())
        typeList << id;
    for (FilterIDType id : types())
        actionList << new QAction(filterName(id), this);
}

QString FilterGcfsegPlugin::pluginName() const { return "FilterGcfseg"; }

QString FilterGcfsegPlugin::filterName(FilterIDType filter) const
{
    return GcfsegFilters::name(GcfsegFilters::FilterId(filter));
}

QString FilterGcfsegPlugin::filterInfo(FilterIDType filter) const
{
    return GcfsegFilters::info(GcfsegFilters::FilterId(filter));
}

MeshFilterInterface::FilterClass FilterGcfsegPlugin::getClass(QAction *action)
{
    return GcfsegFilters::colours(filterId(action)) ? FilterClass(FaceColoring | Quality) : Quality;
}

MeshFilterInterface::FILTER_ARITY FilterGcfsegPlugin::filterArity(QAction *) const { return SINGLE_MESH; }

int FilterGcfsegPlugin::getPreConditions(QAction *action) const
{
    return GcfsegFilters::preconditions(filterId(action));
}

int FilterGcfsegPlugin::getRequirements(QAction *action)
{
    return GcfsegFilters::requirements(filterId(action));
}

int FilterGcfsegPlugin::postCondition(QAction *action) const
{
    return GcfsegFilters::postcondition(filterId(action));
}

void FilterGcfsegPlugin::initParameterSet(QAction *action, MeshModel &, RichParameterList &parameters)
{
    GcfsegFilters::addParameters(filterId(action), parameters);
}

bool FilterGcfsegPlugin::applyFilter(QAction *action, MeshDocument &document,
                                     const RichParameterList &parameters, vcg::CallBackPos *cb)
{
    errorMessage.clear();
    if (filters_.apply(filterId(action), document, parameters, cb))
        return true;
    errorMessage = filters_.lastError();
    return false;
}

MESHLAB_PLUGIN_NAME_EXPORTER(FilterGcfsegPlugin)
