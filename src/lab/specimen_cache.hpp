// Specimens saved as checkpoints and reused: every test of a sweep (and every
// later run with the same specimen settings) starts from the same particles,
// as the paper tests all parameter sets on one specimen. The file name holds
// a hash of every setting that shapes the specimen, so a changed setting
// makes a new specimen instead of reusing a stale one.
#pragma once
#include <string>

#include "lab/specimen.hpp"

namespace terron {

// Hash of everything make_specimen reads.
std::uint64_t specimen_hash(const SpecimenSpec& spec);

// Loads cache_dir/specimen-<hash>.h5 when it exists, otherwise makes the
// specimen and saves it there (atomically, with its report beside it as
// .json). reused says which happened. An empty cache_dir only makes it.
World load_or_make_specimen(const SpecimenSpec& spec, const std::string& cache_dir,
                            SpecimenReport& report, bool* reused = nullptr);

}  // namespace terron
