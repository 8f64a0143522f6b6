#include "studio_resources.h"

#include <QCoreApplication>
#include <QSurfaceFormat>
#include <QtGlobal>

// Q_INIT_RESOURCE names a function at global scope.
static void initStudioQrc() { Q_INIT_RESOURCE(studio); }

namespace relume::studio {

void prepareApplication() {
    QCoreApplication::setAttribute(Qt::AA_ShareOpenGLContexts);
    QSurfaceFormat format;
    format.setVersion(4, 3);
    format.setProfile(QSurfaceFormat::CoreProfile);
    QSurfaceFormat::setDefaultFormat(format);
}

void initResources() { initStudioQrc(); }

}  // namespace relume::studio
