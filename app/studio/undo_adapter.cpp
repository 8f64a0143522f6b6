#include "undo_adapter.h"

#include <QAction>
#include <QUndoCommand>
#include <QWidget>

#include "engine.h"

namespace relume::studio {

// One journal command on the stack.
class JournalCommand final : public QUndoCommand {
public:
    JournalCommand(UndoAdapter& adapter, std::int64_t seq, const QString& text)
        : QUndoCommand(text), m_adapter(adapter), m_seq(seq) {}
    void undo() override {
        if (!m_adapter.m_silent) m_adapter.requestUndo();
    }
    void redo() override {
        if (!m_adapter.m_silent) m_adapter.requestRedo();
    }
    int id() const override { return -1; }

private:
    UndoAdapter& m_adapter;
    std::int64_t m_seq;
};

UndoAdapter::UndoAdapter(Engine& engine, QObject* parent) : QObject(parent), m_engine(engine) {
    m_undo = new QAction("&Undo", this);
    m_undo->setShortcut(QKeySequence::Undo);
    m_undo->setObjectName("undo");
    m_redo = new QAction("&Redo", this);
    m_redo->setShortcut(QKeySequence::Redo);
    m_redo->setObjectName("redo");
    connect(m_undo, &QAction::triggered, this, [this] {
        if (m_stack.canUndo() && !m_engine.busy()) m_stack.undo();
    });
    connect(m_redo, &QAction::triggered, this, [this] {
        if (m_stack.canRedo() && !m_engine.busy()) m_stack.redo();
    });
    connect(&m_engine, &Engine::historyChanged, this, &UndoAdapter::rebuild);
    connect(&m_engine, &Engine::busyChanged, this, &UndoAdapter::updateActions);
    connect(&m_engine, &Engine::closed, this, &UndoAdapter::rebuild);
    updateActions();
}

void UndoAdapter::requestUndo() { m_engine.undo(); }
void UndoAdapter::requestRedo() { m_engine.redo(); }

void UndoAdapter::rebuild() {
    m_silent = true;
    m_stack.clear();
    if (m_engine.hasProject()) {
        const auto& h = m_engine.history();
        for (const auto& [seq, text] : h.done) m_stack.push(new JournalCommand(*this, seq, text));
        // The next redo is the newest undone: it goes on the stack first, after the done ones.
        for (auto it = h.undone.rbegin(); it != h.undone.rend(); ++it)
            m_stack.push(new JournalCommand(*this, it->first, it->second));
        m_stack.setIndex(static_cast<int>(h.done.size()));
    }
    m_silent = false;
    updateActions();
}

void UndoAdapter::guardView(QWidget* view) {
    m_view = view;
    updateActions();
}

void UndoAdapter::updateActions() {
    const bool idle = !m_engine.busy() && m_engine.writable();
    if (m_view) m_view->setEnabled(idle);
    m_undo->setEnabled(idle && m_stack.canUndo());
    m_redo->setEnabled(idle && m_stack.canRedo());
    m_undo->setText(m_stack.canUndo() ? "&Undo " + m_stack.undoText() : "&Undo");
    m_redo->setText(m_stack.canRedo() ? "&Redo " + m_stack.redoText() : "&Redo");
}

}  // namespace relume::studio
