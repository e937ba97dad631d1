#pragma once
// The frame range [first, last) of fuseSequence and fuseSequenceTracked: `last` clamped to
// the sequence, an empty range a UsageError naming the field (the CLI maps it to --frames).
#include <algorithm>
#include <cstddef>
#include <string>

#include "probgrasp/core/error.hpp"
#include "probgrasp/core/sequence.hpp"

namespace probgrasp::fusion {

/// Returns `last` clamped to seq.size(); throws when no frame is left.
inline size_t clampFrameRange(const Sequence& seq, size_t first, size_t last) {
  last = std::min(last, seq.size());
  if (first >= last)
    throwUsageError("fuseSequence::frames",
                    "the frame range is empty (the sequence has " + std::to_string(seq.size()) + " frames)");
  return last;
}

}  // namespace probgrasp::fusion
