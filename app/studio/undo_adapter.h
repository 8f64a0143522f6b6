#pragma once
// The engine's journal as a QUndoStack (for the Edit menu and the history dock). The stack is
// rebuilt from the journal after every change (Engine::history), so that it always says what
// Session::undo and redo will do, commands made by the CLI meanwhile included; its commands
// only ask the engine to undo or redo. The actions are disabled while the engine works.
#include <QObject>
#include <QUndoStack>

class QAction;
class QWidget;

namespace relume::studio {

class Engine;

class UndoAdapter : public QObject {
    Q_OBJECT
public:
    UndoAdapter(Engine& engine, QObject* parent = nullptr);
    QUndoStack* stack() { return &m_stack; }
    QAction* undoAction() const { return m_undo; }
    QAction* redoAction() const { return m_redo; }
    // A view of the stack (QUndoView), enabled only when undo and redo may run.
    void guardView(QWidget* view);
    // Called by the stack's commands.
    void requestUndo();
    void requestRedo();

private:
    void rebuild();
    void updateActions();
    Engine& m_engine;
    QUndoStack m_stack;
    QAction *m_undo, *m_redo;
    QWidget* m_view = nullptr;
    bool m_silent = false;  // rebuilding: the commands' undo/redo must not reach the engine
    friend class JournalCommand;
};

}  // namespace relume::studio
