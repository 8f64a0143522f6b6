#pragma once
// What relume-studio does before it has a window: --help and --version without a display, and a
// clear message instead of Qt's abort() (and core dump) when no display can be opened.

namespace relume::studio {

// The command line asks only for text (--help, --help-all, --version): no display is needed.
bool asksOnlyForText(int argc, char** argv);

// Between these two calls (around the QApplication's construction), a fatal Qt message (no
// platform plugin could start: no display, or one that refuses the connection) prints what to do
// and exits with status 2.
void guardDisplay();
void releaseDisplayGuard();

}  // namespace relume::studio
