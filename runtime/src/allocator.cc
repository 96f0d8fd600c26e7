#include <vacgrasp/runtime/allocator.hpp>

#include <malloc.h>

namespace vacgrasp {

void tune_allocator_for_large_samples() {
  constexpr int kMmapThresholdBytes = 64 * 1024 * 1024;   // blocks below this come from the heap
  constexpr int kTrimThresholdBytes = 256 * 1024 * 1024;  // keep up to this much free memory at the heap top
  mallopt(M_MMAP_THRESHOLD, kMmapThresholdBytes);
  mallopt(M_TRIM_THRESHOLD, kTrimThresholdBytes);
}

}  // namespace vacgrasp
