#include "components/registry.h"

#include <stdexcept>

#include "components/anchor.h"
#include "components/boulder.h"
#include "components/cable.h"
#include "components/cable_grid.h"
#include "components/clip.h"
#include "components/dissipator.h"
#include "components/point.h"
#include "components/post.h"
#include "components/ring_net.h"
#include "components/sliding_cable.h"

namespace nf {

const std::vector<ComponentKind>& component_kinds() {
  // name, factory, count, init_state, forces, kick, drift, gather, energy, stiffness,
  // stiffest element
  static const std::vector<ComponentKind> kinds = {
      {"point", point::build, nullptr, nullptr, nullptr, nullptr, nullptr, nullptr, nullptr, nullptr, nullptr},
      {"post", post::build, post::count, post::init_state, nullptr, post::kick, post::drift, post::gather,
       post::energy, nullptr, nullptr},
      {"ring_net", ring_net::build, ring_net::count, ring_net::init_state, ring_net::forces, nullptr, nullptr,
       nullptr, ring_net::energy, ring_net::stiffness, ring_net::stiffest_at},
      {"cable", cable::build, cable::count, nullptr, cable::forces, nullptr, nullptr, nullptr, cable::energy,
       cable::stiffness, cable::stiffest_at},
      {"sliding_cable", sliding_cable::build, sliding_cable::count, sliding_cable::init_state,
       sliding_cable::forces, nullptr, nullptr, nullptr, sliding_cable::energy, sliding_cable::stiffness,
       sliding_cable::stiffest_at},
      {"cable_grid", cable_grid::build, nullptr, nullptr, nullptr, nullptr, nullptr, nullptr, nullptr, nullptr, nullptr},
      {"dissipator", dissipator::build, dissipator::count, dissipator::init_state, dissipator::forces, nullptr,
       nullptr, nullptr, dissipator::energy, dissipator::stiffness, dissipator::stiffest_at},
      {"clip", clip::build, clip::count, clip::init_state, clip::forces, nullptr, nullptr, nullptr, clip::energy, clip::stiffness, clip::stiffest_at},
      {"anchor", anchor::build, anchor::count, nullptr, nullptr, nullptr, nullptr, nullptr, nullptr, nullptr, nullptr},
      {"boulder", boulder::build, boulder::count, nullptr, nullptr, nullptr, nullptr, nullptr, nullptr, nullptr, nullptr},
  };
  return kinds;
}

void collect_kernels(Model& m) {
  m.force_kernels.clear();
  m.kick_kernels.clear();
  m.drift_kernels.clear();
  m.gather_kernels.clear();
  m.force_kernel_kind.clear();
  m.gather_kernel_kind.clear();
  int kind = -1;
  for (const ComponentKind& k : component_kinds()) {
    // StageStats::kind_seconds has room for 32 kinds.
    if (++kind >= 32) throw std::logic_error("more than 32 component kinds: enlarge StageStats::kind_seconds");
    if (!k.count || k.count(m) == 0) continue;
    if (k.forces) m.force_kernels.push_back(k.forces), m.force_kernel_kind.push_back(kind);
    if (k.kick) m.kick_kernels.push_back(k.kick);
    if (k.drift) m.drift_kernels.push_back(k.drift);
    if (k.gather) m.gather_kernels.push_back(k.gather), m.gather_kernel_kind.push_back(kind);
  }
}

}  // namespace nf
