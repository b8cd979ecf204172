// The pipeline's error type: invalid draws (index out of range, bad viewport, mismatched
// geometry shader) throw it with a message naming what and where.
#pragma once

#include <stdexcept>

namespace penumbra {

class PipelineError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace penumbra
