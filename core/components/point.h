#pragma once
// Named points: free point masses (or cable ends, anchors, shackles) placed by the scene.
#include "components/registry.h"

namespace nf::point {
void build(Table& root, ModelBuilder& b);  // [[point]]
}
