#include "panels/photos_panel.h"

#include <QContextMenuEvent>
#include <QFutureWatcher>
#include <QImageReader>
#include <QMenu>
#include <QPainter>
#include <QtConcurrent/QtConcurrentRun>

#include "panels/photo_status.h"

namespace relume::studio {
namespace {

constexpr int kThumb = 96;

QImage readThumbnail(const QString& path) {
    QImageReader reader(path);
    reader.setAutoTransform(true);
    const QSize size = reader.size();
    if (size.isValid()) reader.setScaledSize(size.scaled(kThumb, kThumb, Qt::KeepAspectRatio));
    return reader.read();  // null when Qt cannot decode it (RAW): the item shows its state only
}

QIcon stateIcon(const QImage& thumbnail, PhotoState state) {
    QImage canvas(kThumb, kThumb, QImage::Format_ARGB32_Premultiplied);
    canvas.fill(Qt::transparent);
    QPainter p(&canvas);
    if (!thumbnail.isNull())
        p.drawImage(QPointF((kThumb - thumbnail.width()) / 2.0, (kThumb - thumbnail.height()) / 2.0), thumbnail);
    p.setPen(Qt::NoPen);
    p.setBrush(photoStateColour(state));
    p.drawRect(0, kThumb - 8, kThumb, 8);  // the state as a coloured bar under the picture
    return QIcon(QPixmap::fromImage(canvas));
}

}  // namespace

PhotosPanel::PhotosPanel(QWidget* parent) : QListWidget(parent) {
    setViewMode(QListView::IconMode);
    setIconSize(QSize(kThumb, kThumb));
    setResizeMode(QListView::Adjust);
    setMovement(QListView::Static);
    setSelectionMode(QAbstractItemView::ExtendedSelection);
    setUniformItemSizes(true);
    setWordWrap(true);
    connect(this, &QListWidget::itemDoubleClicked, this,
            [this](QListWidgetItem* item) { emit photoActivated(item->data(Qt::UserRole).toInt()); });
}

void PhotosPanel::show(const pipeline::ProjectSnapshot& snapshot, const QString& folder) {
    const std::vector<int> keep = selectedPhotos();
    clear();
    for (const auto& photo : snapshot.project.photos) {
        const QString path = folder + "/" + QString::fromStdString(photo.file);
        const PhotoState state = photoState(photo);
        auto* item = new QListWidgetItem(stateIcon(m_thumbnails.value(path), state),
                                         QString("%1 · %2").arg(photo.id).arg(photoStateName(state)), this);
        item->setData(Qt::UserRole, photo.id);
        item->setData(Qt::UserRole + 1, path);
        item->setData(Qt::UserRole + 2, photoStateName(state));
        QString tip = QString::fromStdString(photo.originalName) + "\n" + photoStateName(state);
        if (!photo.message.empty()) tip += "\n" + QString::fromStdString(photo.message);
        if (!photo.lightMessage.empty()) tip += "\n" + QString::fromStdString(photo.lightMessage);
        item->setToolTip(tip);
        if (std::find(keep.begin(), keep.end(), photo.id) != keep.end()) item->setSelected(true);
        if (!m_thumbnails.contains(path)) loadThumbnail(path);
    }
}

void PhotosPanel::loadThumbnail(const QString& path) {
    if (m_loading.value(path)) return;
    m_loading[path] = true;
    auto* watcher = new QFutureWatcher<QImage>(this);
    connect(watcher, &QFutureWatcher<QImage>::finished, this, [this, watcher, path] {
        m_thumbnails[path] = watcher->result();
        m_loading.remove(path);
        watcher->deleteLater();
        for (int i = 0; i < count(); ++i) {
            QListWidgetItem* it = item(i);
            if (it->data(Qt::UserRole + 1).toString() != path) continue;
            const QString stateName = it->data(Qt::UserRole + 2).toString();
            for (PhotoState s : {PhotoState::New, PhotoState::LightFound, PhotoState::Doubtful, PhotoState::Failed,
                                 PhotoState::Projected, PhotoState::Control, PhotoState::Skipped})
                if (photoStateName(s) == stateName) it->setIcon(stateIcon(m_thumbnails[path], s));
        }
    });
    watcher->setFuture(QtConcurrent::run(readThumbnail, path));
}

std::vector<int> PhotosPanel::selectedPhotos() const {
    std::vector<int> ids;
    for (const auto* item : selectedItems()) ids.push_back(item->data(Qt::UserRole).toInt());
    std::sort(ids.begin(), ids.end());
    return ids;
}

QListWidgetItem* PhotosPanel::itemOf(int photo) const {
    for (int i = 0; i < count(); ++i)
        if (item(i)->data(Qt::UserRole).toInt() == photo) return item(i);
    return nullptr;
}

std::unique_ptr<QMenu> PhotosPanel::contextMenu(const std::vector<int>& ids) {
    auto menu = std::make_unique<QMenu>(this);
    QMenu* role = menu->addMenu("Role");
    role->setObjectName("roleMenu");
    for (auto r : {model::PhotoRole::Fit, model::PhotoRole::Control, model::PhotoRole::Skipped})
        role->addAction(model::roleName(r), this, [this, ids, r] { emit roleRequested(ids, r); })->setObjectName(model::roleName(r));
    menu->addAction("Remove", this, [this, ids] { emit removeRequested(ids); })->setObjectName("remove");
    if (ids.size() == 1) {
        menu->addAction("Set the light by hand…", this, [this, ids] { emit setLightRequested(ids.front()); })->setObjectName("setLight");
        menu->addAction("Detect the light again", this, [this, ids] { emit redetectRequested(ids.front()); })->setObjectName("redetect");
    }
    if (!m_editable)
        for (QAction* a : menu->findChildren<QAction*>()) a->setEnabled(false);
    return menu;
}

void PhotosPanel::contextMenuEvent(QContextMenuEvent* e) {
    QListWidgetItem* under = itemAt(e->pos());
    if (under && !under->isSelected()) {
        clearSelection();
        under->setSelected(true);
    }
    const std::vector<int> ids = selectedPhotos();
    if (ids.empty()) return;
    auto menu = contextMenu(ids);
    menu->exec(e->globalPos());
}

}  // namespace relume::studio
