#pragma once
// Cable grid generator: a rectangular net of cables (nu x nv cells) spanned by two edge
// vectors from an origin, optionally anchored along its border. A scene-level generator:
// it only adds nodes and cable bars, so it has no stages of its own.
#include "components/registry.h"

namespace nf::cable_grid {
void build(Table& root, ModelBuilder& b);  // [[cable_grid]]
}
