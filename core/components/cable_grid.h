#pragma once
// Cable grid generator: a rectangular net of cables (nu x nv cells) spanned by two edge
// vectors from an origin, optionally anchored along its border. A scene-level generator:
// it only adds nodes and cable bars, so it has no stages of its own.
#include "components/registry.h"

namespace nf::cable_grid {
// Cold description of the grids (the kit table), in the Model's kind slots.
struct Grids {
  std::vector<int> cable;             // (n_grid) index in m.cables
  std::vector<int> cells_u, cells_v;  // (n_grid)
  std::vector<double> len_u, len_v;   // (n_grid) [m] edge lengths
  std::vector<uint8_t> anchored;      // (n_grid) 1: every border node fixed
  int size() const { return static_cast<int>(cable.size()); }
};

void build(Table& root, ModelBuilder& b);  // [[cable_grid]]
int count(const Model& m);
void describe(const Model& m, std::vector<KitRow>& rows);
}  // namespace nf::cable_grid
