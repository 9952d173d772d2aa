#pragma once
/// @file
/// An exception raised in a middleware callback, kept for the owning thread: a callback must not
/// let it escape into Fast DDS, and must not swallow it either.

#include <atomic>
#include <exception>
#include <mutex>

namespace skein::dds {

/// Capture() inside a callback's catch (...) block; RethrowIfAny() on the owning thread (the
/// endpoints call it on every Take, Wait and Write). The first exception wins.
class CallbackError {
 public:
  void Capture() noexcept {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!error_) error_ = std::current_exception();
    set_.store(true, std::memory_order_release);
  }
  void RethrowIfAny() {
    if (!set_.load(std::memory_order_acquire)) return;
    std::lock_guard<std::mutex> lock(mutex_);
    if (error_) std::rethrow_exception(error_);
  }

 private:
  std::mutex mutex_;
  std::exception_ptr error_;
  std::atomic<bool> set_{false};
};

}  // namespace skein::dds
