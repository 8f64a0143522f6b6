#pragma once
// The studio's help pages: the first-capture guide, the keyboard shortcuts, about.
#include <QString>

class QWidget;

namespace relume::studio {

enum class HelpPage { FirstCapture, Shortcuts, About };

QString helpHtml(HelpPage page);
void showHelp(QWidget* parent, HelpPage page);

}  // namespace relume::studio
