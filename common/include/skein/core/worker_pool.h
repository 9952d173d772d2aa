#pragma once
/// @file
/// A fixed set of threads that run one function together and wait for each other: the fork/join
/// of the simulator's threaded step and of the Monte Carlo ensembles. Which thread does which part
/// is fixed by the part index, so results never depend on scheduling.

#include <atomic>
#include <cstdint>
#include <functional>
#include <thread>
#include <vector>

namespace skein::core {

class WorkerPool {
 public:
  /// `threads` >= 1 workers in all, the calling thread being worker 0 (threads - 1 are started).
  explicit WorkerPool(int threads);
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  int size() const { return static_cast<int>(threads_.size()) + 1; }
  /// Runs fn(k) for every k in [0, size()), k = 0 on the calling thread, and returns when all have
  /// returned. fn must not throw.
  void Run(const std::function<void(int)>& fn);

 private:
  void Loop(int k);

  std::vector<std::jthread> threads_;
  const std::function<void(int)>* fn_ = nullptr;
  std::atomic<std::uint64_t> generation_{0};
  std::atomic<int> pending_{0};
  std::atomic<bool> stop_{false};
};

/// Threads to use for `requested` (0: std::thread::hardware_concurrency(), at least 1).
int ResolveThreads(int requested);

}  // namespace skein::core
