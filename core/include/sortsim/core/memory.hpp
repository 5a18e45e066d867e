// Process-wide settings of the C library's allocator, for programs (sortsim, the benchmarks) to call
// once at start; a library never changes them behind its caller's back.
#pragma once

namespace sortsim {

// Keeps freed blocks in the heap instead of handing them back to the system: glibc maps every block
// above 128 KiB on its own and trims the heap's top after a free, so a LibTorch forward pass, whose
// tensors of 100-200 KiB are made and freed op by op, took page faults on every frame (GridSort's
// streaming frame on two threads 5.0-5.6 ms instead of 2.6-4.0 in float32, 2.8-3.0 instead of
// 1.9-2.0 in bfloat16; bench_gridsort, 2026-12-25). Costs at most the
// thresholds' worth of memory held per heap. No effect where the C library is not glibc.
void keep_freed_memory();

}  // namespace sortsim
