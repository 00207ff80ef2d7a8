#pragma once
// Data of the sliding cables: Model part and State part (filled by the sliding model).
#include <vector>

#include "model/types.h"

namespace nf {

struct SlidingCables {
  int size() const { return 0; }
};

struct SlidingCableState {};

}  // namespace nf
