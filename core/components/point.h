#pragma once
// Named points: free point masses (or cable ends, anchors, shackles) placed by the scene.
#include "components/registry.h"

namespace nf::point {
// Cold list of the scene's points (the kit table), in the Model's kind slots.
struct Points {
  std::vector<int> node;     // (n_point)
  std::vector<double> mass;  // (n_point) [kg] lumped mass the scene gave
  int size() const { return static_cast<int>(node.size()); }
};

void build(Table& root, ModelBuilder& b);  // [[point]]
int count(const Model& m);
void describe(const Model& m, std::vector<KitRow>& rows);  // one row for all points
}  // namespace nf::point
