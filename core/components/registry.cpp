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
  // In build order: points before the cables that use them, the posts before what hangs on
  // them, the anchors after everything they may hold.
  static const std::vector<ComponentKind> kinds = {
      {.name = "point", .build = point::build},
      {.name = "post", .build = post::build, .count = post::count, .init_state = post::init_state,
       .kick = post::kick, .drift = post::drift, .gather = post::gather, .energy = post::energy},
      {.name = "ring_net", .build = ring_net::build, .count = ring_net::count, .init_state = ring_net::init_state,
       .forces = ring_net::forces, .energy = ring_net::energy, .stiffness = ring_net::stiffness,
       .stiffest_at = ring_net::stiffest_at},
      {.name = "cable", .build = cable::build, .count = cable::count, .forces = cable::forces,
       .energy = cable::energy, .stiffness = cable::stiffness, .stiffest_at = cable::stiffest_at},
      {.name = "sliding_cable", .build = sliding_cable::build, .count = sliding_cable::count,
       .init_state = sliding_cable::init_state, .forces = sliding_cable::forces, .energy = sliding_cable::energy,
       .stiffness = sliding_cable::stiffness, .stiffest_at = sliding_cable::stiffest_at},
      {.name = "cable_grid", .build = cable_grid::build},
      {.name = "dissipator", .build = dissipator::build, .count = dissipator::count,
       .init_state = dissipator::init_state, .forces = dissipator::forces, .energy = dissipator::energy,
       .stiffness = dissipator::stiffness, .stiffest_at = dissipator::stiffest_at},
      {.name = "clip", .build = clip::build, .count = clip::count, .init_state = clip::init_state,
       .forces = clip::forces, .energy = clip::energy, .stiffness = clip::stiffness, .stiffest_at = clip::stiffest_at},
      {.name = "anchor", .build = anchor::build, .count = anchor::count},
      {.name = "boulder", .build = boulder::build, .count = boulder::count},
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
