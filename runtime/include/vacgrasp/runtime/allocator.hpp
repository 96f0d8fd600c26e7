// Process-wide allocator policy for samples of several MB (depth clouds).
#pragma once

namespace vacgrasp {

// Keeps freed large buffers in the heap instead of returning them to the
// kernel. glibc maps every block above its mmap threshold fresh, and on these
// VMs the first touch of a page costs ~12 us: a 3.7 MB cloud then pays ~11 ms
// per allocation, twice per hop (receive buffer, decoded message). Measured
// with bench/runtime/transport_bench: 640x480 clouds, same-participant median
// latency 21.0 ms with glibc defaults, 1.3 ms with this policy (docs/benchmarks.md).
// Call once at the start of main(), before threads start.
void tune_allocator_for_large_samples();

}  // namespace vacgrasp
