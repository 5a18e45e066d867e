#include "sortsim/core/memory.hpp"

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace sortsim {

void keep_freed_memory() {
#if defined(__GLIBC__)
  // Fixed thresholds also switch off glibc's own adjustment of them.
  mallopt(M_MMAP_THRESHOLD, 16 << 20);
  mallopt(M_TRIM_THRESHOLD, 64 << 20);
#endif
}

}  // namespace sortsim
