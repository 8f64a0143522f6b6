#pragma once
// Progress reporting and cancellation for long work. Every long function takes a `const Job&`;
// the CLI prints progress to stderr, the studio throttles it onto the GUI thread, tests ignore it.
#include <atomic>
#include <functional>
#include <string>

namespace relume {

// Thrown only from Job::checkCancelled and caught at the top of a run (CLI main, pipeline runner).
struct Cancelled {};

class Job {
public:
    // fraction in [0, 1] of the current stage; stage is a short human label ("projecting photo 3").
    using ProgressFn = std::function<void(double fraction, const std::string& stage)>;

    Job() = default;
    explicit Job(ProgressFn progress, const std::atomic<bool>* cancel = nullptr, int threads = 0)
        : m_progress(std::move(progress)), m_cancel(cancel), m_threads(threads) {}

    void report(double fraction, const std::string& stage) const {
        if (m_progress) m_progress(fraction, stage);
    }
    bool cancelled() const { return m_cancel && m_cancel->load(std::memory_order_relaxed); }
    void checkCancelled() const {
        if (cancelled()) throw Cancelled{};
    }
    // Worker threads for data-parallel loops; 0 means one per hardware thread.
    int threads() const;
    // Whether someone can cancel it.
    bool cancellable() const { return m_cancel != nullptr; }
    // The same job (cancellation, threads), its progress also given to `also`, after its own.
    Job alsoReporting(ProgressFn also) const {
        ProgressFn own = m_progress;
        return Job(
            [own, also](double f, const std::string& stage) {
                if (own) own(f, stage);
                also(f, stage);
            },
            m_cancel, m_threads);
    }

    // A job that reports nothing and is never cancelled, for tests and one-off calls.
    static const Job& quiet();

private:
    ProgressFn m_progress;
    const std::atomic<bool>* m_cancel = nullptr;
    int m_threads = 0;
};

}  // namespace relume
