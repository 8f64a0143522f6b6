#pragma once
// The photos dock: a thumbnail strip of the project's photos with each one's state (new, light
// found, doubtful, failed, projected, control, skipped) and a context menu for the edits the
// engine offers (role, remove, set the light by hand, detect it again). It asks; the main window
// hands the request to the engine.
#include <Eigen/Core>
#include <QHash>
#include <QImage>
#include <QListWidget>
#include <QMenu>
#include <memory>
#include <vector>

#include "model/project.h"
#include "pipeline/snapshots.h"

namespace relume::studio {

class PhotosPanel : public QListWidget {
    Q_OBJECT
public:
    explicit PhotosPanel(QWidget* parent = nullptr);
    // The photos of `snapshot` (all views), thumbnails read from `folder` in the background.
    void show(const pipeline::ProjectSnapshot& snapshot, const QString& folder);
    std::vector<int> selectedPhotos() const;
    // The item of a photo id (null when absent), for tests and the dial's highlight.
    QListWidgetItem* itemOf(int photo) const;
    // The context menu for these photos (what a right click shows; tests trigger its actions).
    std::unique_ptr<QMenu> contextMenu(const std::vector<int>& photos);
    // A read-only project: the menu's edits are disabled (they would be refused).
    void setEditable(bool editable) { m_editable = editable; }

signals:
    void roleRequested(const std::vector<int>& photos, model::PhotoRole role);
    void removeRequested(const std::vector<int>& photos);
    void setLightRequested(int photo);
    void redetectRequested(int photo);
    void photoActivated(int photo);

protected:
    void contextMenuEvent(QContextMenuEvent* e) override;

private:
    void loadThumbnail(const QString& path);
    QHash<QString, QImage> m_thumbnails;  // by file path
    QHash<QString, bool> m_loading;
    bool m_editable = true;
};

}  // namespace relume::studio
