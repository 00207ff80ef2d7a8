#include "components/registry.h"

#include "components/anchor.h"
#include "components/boulder.h"
#include "components/cable.h"
#include "components/cable_grid.h"
#include "components/point.h"

namespace nf {

const std::vector<ComponentKind>& component_kinds() {
  // name, factory, count, forces, elastic energy, stiffness, stiffest element
  static const std::vector<ComponentKind> kinds = {
      {"point", point::build, nullptr, nullptr, nullptr, nullptr, nullptr},
      {"cable", cable::build, cable::count, cable::forces, cable::elastic_energy,
       cable::stiffness, cable::stiffest_at},
      {"cable_grid", cable_grid::build, nullptr, nullptr, nullptr, nullptr, nullptr},
      {"anchor", anchor::build, anchor::count, nullptr, nullptr, nullptr, nullptr},
      {"boulder", boulder::build, boulder::count, nullptr, nullptr, nullptr, nullptr},
  };
  return kinds;
}

}  // namespace nf
