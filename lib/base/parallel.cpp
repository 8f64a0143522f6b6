#include "base/parallel.h"

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace relume {

void parallelRanges(std::size_t count, int threads,
                    const std::function<void(std::size_t, std::size_t)>& body, std::size_t align) {
    if (count == 0) return;
    align = std::max<std::size_t>(align, 1);
    // Small ranges are not worth a thread start (~20 µs).
    const std::size_t minPerThread = 4096;
    std::size_t n = std::clamp<std::size_t>(count / minPerThread, 1, std::max(threads, 1));
    if (n == 1) {
        body(0, count);
        return;
    }
    std::size_t chunk = (count + n - 1) / n;
    chunk = (chunk + align - 1) / align * align;
    std::vector<std::thread> workers;
    std::exception_ptr firstError;
    std::mutex errorMutex;
    for (std::size_t begin = 0; begin < count; begin += chunk) {
        const std::size_t end = std::min(count, begin + chunk);
        workers.emplace_back([&, begin, end] {
            try {
                body(begin, end);
            } catch (...) {
                std::lock_guard lock(errorMutex);
                if (!firstError) firstError = std::current_exception();
            }
        });
    }
    for (auto& w : workers) w.join();
    if (firstError) std::rethrow_exception(firstError);
}

void parallelTasks(int taskCount, int threads, const std::function<void(int)>& body) {
    const int n = std::clamp(threads, 1, std::max(taskCount, 1));
    if (n == 1) {
        for (int i = 0; i < taskCount; ++i) body(i);
        return;
    }
    std::atomic<int> next{0};
    std::exception_ptr firstError;
    std::mutex errorMutex;
    std::vector<std::thread> workers;
    for (int k = 0; k < n; ++k)
        workers.emplace_back([&] {
            for (int i; (i = next.fetch_add(1)) < taskCount;) {
                try {
                    body(i);
                } catch (...) {
                    std::lock_guard lock(errorMutex);
                    if (!firstError) firstError = std::current_exception();
                }
            }
        });
    for (auto& w : workers) w.join();
    if (firstError) std::rethrow_exception(firstError);
}

}  // namespace relume
