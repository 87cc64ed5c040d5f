// Internal: a deterministic parallel loop over points with progress and cancellation.
#pragma once
#include <pointjet/progress.hpp>

#include <cstddef>
#include <functional>
#include <string_view>

namespace pointjet::detail {

// 0 -> number of hardware threads; otherwise max(1, threads).
int resolve_threads(int threads);

// Runs body(begin, end) over [0, n) in chunks handed out to `threads` threads. Each index
// is processed exactly once and results written per index do not depend on the thread
// count. Between chunks the progress callback is called (from one thread at a time);
// when it returns false the loop stops and pointjet::Cancelled is thrown. An exception
// thrown by body stops the loop and is rethrown here.
void parallel_for(std::size_t n, int threads,
                  const std::function<void(std::size_t begin, std::size_t end)>& body,
                  const ProgressCallback& progress = {}, std::string_view stage = {},
                  std::size_t chunk = 512);

}  // namespace pointjet::detail
