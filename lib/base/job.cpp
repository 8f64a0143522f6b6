#include "base/job.h"

#include <thread>

namespace relume {

int Job::threads() const {
    if (m_threads > 0) return m_threads;
    const unsigned hw = std::thread::hardware_concurrency();
    return hw == 0 ? 1 : static_cast<int>(hw);
}

const Job& Job::quiet() {
    static const Job job;
    return job;
}

}  // namespace relume
