#include "help.h"

#include <QDialog>
#include <QTextBrowser>
#include <QVBoxLayout>

namespace relume::studio {

QString helpHtml(HelpPage page) {
    switch (page) {
    case HelpPage::FirstCapture:
        return R"(<h2>Your first capture</h2>
<ol>
<li><b>Set up.</b> Camera on a tripod, the object and a chrome sphere in the frame, the room dark. Keep the camera and
the object still for the whole capture: every photo of a view shares its camera.</li>
<li><b>New project</b> (Ctrl+N): the object's mesh, then the view's camera (a camera file from your photogrammetry
tool) or a first photo (the pose is aligned later: Calibration ▸ Align view), and optionally a colour chart photo.</li>
<li><b>Add photos</b> (Ctrl+Shift+A, or drop them on the window). Each photo's light is found on the chrome sphere; photos whose
highlight is doubtful are marked orange in the Photos dock: right-click to set the light by hand or detect it again.</li>
<li>After every photo the model is refitted and drawn. The <b>Light</b> dial shows the lights you have (dots) and where to
put the lamp next (numbered, with the expected gain): move the lamp there, shoot, repeat.</li>
<li>Switch the viewport to <b>Coverage gap</b> (Ctrl+2) to see where the object is still thin; keep shooting until it is
green where it matters.</li>
<li>Mark a few photos as <b>control</b> (right-click ▸ Role ▸ control) and <b>Validate</b> (Ctrl+Shift+V): the table
gives each one's PSNR and the error map.</li>
<li><b>Export</b> PLY (Ctrl+E) or glTF (Ctrl+Shift+E). Nothing needs saving: every change is committed at once, and
Undo (Ctrl+Z) takes back any edit.</li>
</ol>)";
    case HelpPage::Shortcuts:
        return R"(<h2>Keyboard shortcuts</h2><table cellpadding="3">
<tr><td>Ctrl+N</td><td>New project</td></tr><tr><td>Ctrl+O</td><td>Open a project</td></tr>
<tr><td>Ctrl+Shift+R</td><td>Import an RTI folder</td></tr><tr><td>Ctrl+Shift+A</td><td>Add photos</td></tr>
<tr><td>Ctrl+E / Ctrl+Shift+E</td><td>Export PLY / glTF</td></tr><tr><td>Ctrl+W</td><td>Close the project</td></tr>
<tr><td>Ctrl+Z / Ctrl+Shift+Z</td><td>Undo / redo</td></tr><tr><td>Ctrl+F</td><td>Fit</td></tr>
<tr><td>Ctrl+L</td><td>Suggest the next light</td></tr><tr><td>Ctrl+Shift+V</td><td>Validate</td></tr>
<tr><td>Esc</td><td>Cancel the running work (nothing changes)</td></tr><tr><td>Ctrl+0</td><td>Snap to the view's camera</td></tr>
<tr><td>Ctrl+1 … Ctrl+6</td><td>Relit, coverage gap, sample count, vertex state, control-photo error, normals</td></tr>
<tr><td>Left drag / right drag / wheel</td><td>Turn / move / zoom the viewport</td></tr>
<tr><td>F1</td><td>The first capture guide</td></tr></table>
<h3>Display modes</h3><p>Coverage gap: each vertex's largest angular gap, green 0° to red 45°, grey facing away.
Sample count: dark blue (1) to white (64 and more), grey none. Vertex state: green fitted, orange under-determined,
magenta unobserved. Control-photo error: the validation's error map over the view.</p>)";
    case HelpPage::About:
        return R"(<h2>Relume Studio</h2><p>Relightable appearance models of heritage objects from photos lit by a
hand-held lamp, a chrome sphere and the object's 3D scan. The studio and the <code>relume</code> command line work
on the same project folders.</p>)";
    }
    return {};
}

void showHelp(QWidget* parent, HelpPage page) {
    QDialog dialog(parent);
    dialog.setWindowTitle("Relume Studio help");
    auto* text = new QTextBrowser(&dialog);
    text->setHtml(helpHtml(page));
    auto* layout = new QVBoxLayout(&dialog);
    layout->addWidget(text);
    dialog.resize(560, 480);
    dialog.exec();
}

}  // namespace relume::studio
