// A caching CPU allocator for LibTorch (private to apnav_learning). A batched inference step makes
// 26 tensors of 64 KiB or more (the grid encoder's activations), the same sizes every step; freed
// blocks of such sizes are kept by exact size and handed out again, so in steady state neither
// inference nor the learner calls malloc for large blocks (the issue's "no heap allocation above
// 64 KiB per step"; bench_train counts them). LibTorch's own CPU caching allocator serves mobile
// builds only. Blocks under 64 KiB are freed at once, as before.
#pragma once

#include <c10/core/CPUAllocator.h>
#include <c10/core/impl/alloc_cpu.h>

#include <cstddef>
#include <mutex>
#include <unordered_map>
#include <vector>

namespace apnav::learning {

class CachingCpuAllocator final : public c10::Allocator {
 public:
  static constexpr std::size_t kMinCached = 64 * 1024;
  // Each block starts with a header holding its size; the data after it keeps LibTorch's 64-byte alignment.
  static constexpr std::size_t kHeader = 64;

  c10::DataPtr allocate(std::size_t n) const override {
    void* block = n >= kMinCached ? take(n) : nullptr;
    if (block == nullptr) {
      block = c10::alloc_cpu(n + kHeader);
      *static_cast<std::size_t*>(block) = n;
    }
    void* data = static_cast<char*>(block) + kHeader;
    return {data, data, &release, c10::Device(c10::DeviceType::CPU)};
  }
  c10::DeleterFnPtr raw_deleter() const override { return &release; }

  /// Installs the allocator for every LibTorch CPU tensor created afterwards (once per process). It
  /// is never destroyed: tensors held by static objects may be freed after everything else.
  static void install() {
    static const bool done = [] {
      instance_ = new CachingCpuAllocator();
      c10::SetCPUAllocator(instance_, /*priority=*/1);  // above LibTorch's default (0)
      return true;
    }();
    (void)done;
  }

 private:
  CachingCpuAllocator() = default;

  void* take(std::size_t n) const {
    std::lock_guard lock(mutex_);
    auto it = free_.find(n);
    if (it == free_.end() || it->second.empty()) return nullptr;
    void* b = it->second.back();
    it->second.pop_back();
    return b;
  }
  static void release(void* data) {
    void* block = static_cast<char*>(data) - kHeader;
    const std::size_t n = *static_cast<std::size_t*>(block);
    if (n < kMinCached) {
      c10::free_cpu(block);
      return;
    }
    std::lock_guard lock(instance_->mutex_);
    instance_->free_[n].push_back(block);
  }

  mutable std::mutex mutex_;
  mutable std::unordered_map<std::size_t, std::vector<void*>> free_;
  static inline CachingCpuAllocator* instance_ = nullptr;
};

}  // namespace apnav::learning
