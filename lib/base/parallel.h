#pragma once
// Data-parallel loops over index ranges. Chunks are contiguous so that per-vertex loops stream
// through memory; `align` keeps chunk borders on multiples (e.g. 64 for bitset words).
#include <cstddef>
#include <functional>

namespace relume {

// Calls body(begin, end) on disjoint sub-ranges of [0, count) from up to `threads` threads and
// returns when all are done. Exceptions from a body are rethrown on the calling thread.
void parallelRanges(std::size_t count, int threads,
                    const std::function<void(std::size_t begin, std::size_t end)>& body,
                    std::size_t align = 1);

// Runs body(task) for task in [0, taskCount) on up to `threads` threads (tasks handed out in
// order); for coarse work such as image bands. Exceptions are rethrown on the calling thread.
void parallelTasks(int taskCount, int threads, const std::function<void(int task)>& body);

}  // namespace relume
