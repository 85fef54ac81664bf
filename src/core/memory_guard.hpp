// Refuses, before anything is allocated, a run whose particles would need
// more memory than the machine has: a run that grows until the kernel kills
// it (or swaps for hours) has only cost time. The estimate is the one
// `terron check` prints (see derive() in run/setup.cpp).
#pragma once
#include <string>

namespace terron {

// Per particle ~12 arrays (~220 B), per listed pair ~45 B, ~7 pairs each.
constexpr double kBytesPerParticle = 220.0 + 7 * 45.0;

// The machine's memory: MemTotal in /proc/meminfo (else sysconf), or the
// container's memory limit where that is lower; 0 if unknown.
double machine_memory_bytes();

// How many grains of radii r_min..r_max fill `volume` at a dense random
// packing (a solid fraction of 0.64); an upper bound for a deposited bed.
double particles_in_volume(double volume, double radius_min, double radius_max);

// "" when `particles` fit in the machine's memory; else why not, with the
// estimate and the memory, for a message that names the key.
std::string memory_refusal(double particles);

}  // namespace terron
