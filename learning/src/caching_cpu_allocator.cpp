#include "caching_cpu_allocator.hpp"

#include <c10/core/CPUAllocator.h>
#include <c10/core/impl/alloc_cpu.h>

#include <cstddef>
#include <mutex>
#include <unordered_map>
#include <vector>

namespace apnav::learning {
namespace {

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

  /// The one instance, never destroyed: tensors held by static objects may be freed after
  /// everything else.
  static CachingCpuAllocator* instance() {
    static CachingCpuAllocator* const a = new CachingCpuAllocator();
    return a;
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
    CachingCpuAllocator* a = instance();
    std::lock_guard lock(a->mutex_);
    a->free_[n].push_back(block);
  }

  mutable std::mutex mutex_;
  mutable std::unordered_map<std::size_t, std::vector<void*>> free_;
};

}  // namespace

void install_caching_cpu_allocator() {
  static const bool done = [] {
    c10::SetCPUAllocator(CachingCpuAllocator::instance(), /*priority=*/1);  // above LibTorch's default (0)
    return true;
  }();
  (void)done;
}

}  // namespace apnav::learning
