// What the machine has, for the estimates a long run is checked against before it starts.
#pragma once

namespace trunkfes {

// Bytes of memory a run may still take: the kernel's MemAvailable, or less when a limit on the
// address space (ulimit -v) leaves less beyond what this process has mapped; negative when neither
// is known.
double available_memory_bytes();

// Bytes this process holds in memory now (resident).
double resident_memory_bytes();

}  // namespace trunkfes
