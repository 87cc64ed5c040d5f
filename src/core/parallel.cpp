#include "core/parallel.hpp"

#include <pointjet/errors.hpp>

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace pointjet::detail {

int resolve_threads(int threads) {
  if (threads > 0) return threads;
  unsigned hw = std::thread::hardware_concurrency();
  return hw == 0 ? 1 : int(hw);
}

void parallel_for(std::size_t n, int threads,
                  const std::function<void(std::size_t, std::size_t)>& body,
                  const ProgressCallback& progress, std::string_view stage, std::size_t chunk) {
  if (n == 0) return;
  chunk = std::max<std::size_t>(1, chunk);
  const std::size_t chunks = (n + chunk - 1) / chunk;
  const int nt = int(std::min<std::size_t>(std::size_t(resolve_threads(threads)), chunks));

  std::atomic<std::size_t> next{0}, done{0};
  std::atomic<bool> stop{false}, cancelled{false};
  std::exception_ptr error;
  std::mutex mutex;  // guards error and the progress callback

  auto worker = [&] {
    for (;;) {
      if (stop.load(std::memory_order_relaxed)) return;
      const std::size_t c = next.fetch_add(1);
      if (c >= chunks) return;
      const std::size_t b = c * chunk, e = std::min(n, b + chunk);
      // The progress callback is the caller's code too: what it throws is rethrown.
      try {
        body(b, e);
        const std::size_t d = done.fetch_add(1) + 1;
        if (progress) {
          std::unique_lock<std::mutex> lock(mutex, std::try_to_lock);
          // try_to_lock: a busy callback never stalls the other threads; the final call
          // (d == chunks) always waits so that 1.0 is reported.
          if (!lock.owns_lock() && d == chunks) lock.lock();
          if (lock.owns_lock() && !stop && !progress(stage, double(d) / double(chunks))) {
            cancelled = true;
            stop = true;
          }
        }
      } catch (...) {
        std::lock_guard<std::mutex> lock(mutex);
        if (!error) error = std::current_exception();
        stop = true;
        return;
      }
    }
  };

  if (nt <= 1) {
    worker();
  } else {
    std::vector<std::thread> pool;
    pool.reserve(nt - 1);
    for (int t = 1; t < nt; ++t) pool.emplace_back(worker);
    worker();
    for (auto& t : pool) t.join();
  }
  if (error) std::rethrow_exception(error);
  if (cancelled) throw Cancelled();
}

}  // namespace pointjet::detail
