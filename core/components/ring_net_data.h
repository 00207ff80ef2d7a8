#pragma once
// Data of the ring nets: Model part and State part (filled by the ring net model).
#include <vector>

#include "model/types.h"

namespace nf {

struct RingNets {
  int size() const { return 0; }
};

struct RingNetState {};

}  // namespace nf
