#include "components/registry.h"

#include <stdexcept>

#include "components/anchor.h"
#include "components/boulder.h"
#include "components/cable.h"
#include "components/cable_grid.h"
#include "components/clip.h"
#include "components/dissipator.h"
#include "components/load.h"
#include "components/point.h"
#include "components/post.h"
#include "components/ring_net.h"
#include "components/sliding_cable.h"

namespace nf {

const std::vector<ComponentKind>& component_kinds() {
  // In build order: points before the cables that use them, the posts before what hangs on
  // them, the anchors after everything they may hold.
  static const std::vector<ComponentKind> kinds = {
      {.name = "point", .build = point::build, .count = point::count, .describe = point::describe},
      {.name = "post",
       .build = post::build,
       .count = post::count,
       .effects = post::effects,
       .init_state = post::init_state,
       .kick = post::kick,
       .drift = post::drift,
       .gather = post::gather,
       .energy = post::energy,
       .begin_phase = post::begin_phase,
       .phase_summary = post::phase_summary,
       .run_summary = post::run_summary,
       .describe = post::describe},
      {.name = "ring_net",
       .build = ring_net::build,
       .count = ring_net::count,
       .effects = ring_net::effects,
       .init_state = ring_net::init_state,
       .forces = ring_net::forces,
       .stiffness_damping = ring_net::stiffness_damping,
       .energy = ring_net::energy,
       .stiffness = ring_net::stiffness,
       .stiffest_at = ring_net::stiffest_at,
       .begin_phase = ring_net::begin_phase,
       .phase_summary = ring_net::phase_summary,
       .segments = ring_net::segments,
       .segment_force = ring_net::segment_force,
       .segment_order = 2,
       .describe = ring_net::describe},
      {.name = "cable",
       .build = cable::build,
       .count = cable::count,
       .forces = cable::forces,
       .stiffness_damping = cable::stiffness_damping,
       .energy = cable::energy,
       .stiffness = cable::stiffness,
       .stiffest_at = cable::stiffest_at,
       .sensor_key = "cable",
       .sensor_find = cable::sensor_find,
       .sensor_read = cable::sensor_read,
       .sensor_quantity = "cable tension",
       .segments = cable::segments,
       .segment_force = cable::segment_force,
       .segment_order = 0,
       .describe = cable::describe,
       .peak_quantity = "cable tension (largest over its bars)",
       .peak_count = cable::peak_count,
       .peak_name = cable::peak_name,
       .peak_read = cable::peak_read},
      {.name = "sliding_cable",
       .build = sliding_cable::build,
       .count = sliding_cable::count,
       .effects = sliding_cable::effects,
       .init_state = sliding_cable::init_state,
       .forces = sliding_cable::forces,
       .stiffness_damping = sliding_cable::stiffness_damping,
       .energy = sliding_cable::energy,
       .stiffness = sliding_cable::stiffness,
       .stiffest_at = sliding_cable::stiffest_at,
       .run_summary = sliding_cable::run_summary,
       .sensor_key = "cable",
       .sensor_find = sliding_cable::sensor_find,
       .sensor_read = sliding_cable::sensor_read,
       .sensor_quantity = "cable tension (sliding segment)",
       .segments = sliding_cable::segments,
       .segment_force = sliding_cable::segment_force,
       .segment_order = 1,
       .describe = sliding_cable::describe,
       .peak_quantity = "cable tension (largest over its segments)",
       .peak_count = sliding_cable::peak_count,
       .peak_name = sliding_cable::peak_name,
       .peak_read = sliding_cable::peak_read},
      {.name = "cable_grid", .build = cable_grid::build, .count = cable_grid::count, .describe = cable_grid::describe},
      {.name = "dissipator",
       .build = dissipator::build,
       .count = dissipator::count,
       .effects = dissipator::effects,
       .init_state = dissipator::init_state,
       .forces = dissipator::forces,
       .stiffness_damping = dissipator::stiffness_damping,
       .energy = dissipator::energy,
       .stiffness = dissipator::stiffness,
       .stiffest_at = dissipator::stiffest_at,
       .begin_phase = dissipator::begin_phase,
       .phase_summary = dissipator::phase_summary,
       .run_summary = dissipator::run_summary,
       .sensor_key = "dissipator",
       .sensor_find = dissipator::sensor_find,
       .sensor_read = dissipator::sensor_read,
       .sensor_quantity = "device force",
       .segments = dissipator::segments,
       .segment_force = dissipator::segment_force,
       .segment_order = 3,
       .describe = dissipator::describe},
      {.name = "clip",
       .build = clip::build,
       .count = clip::count,
       .effects = clip::effects,
       .init_state = clip::init_state,
       .forces = clip::forces,
       .stiffness_damping = clip::stiffness_damping,
       .energy = clip::energy,
       .stiffness = clip::stiffness,
       .stiffest_at = clip::stiffest_at,
       .begin_phase = clip::begin_phase,
       .phase_summary = clip::phase_summary,
       .sensor_key = "clip",
       .sensor_find = clip::sensor_find,
       .sensor_read = clip::sensor_read,
       .sensor_quantity = "clip tension",
       .describe = clip::describe},
      {.name = "anchor",
       .build = anchor::build,
       .count = anchor::count,
       .effects = anchor::effects,
       .sensor_key = "anchor",
       .sensor_find = anchor::sensor_find,
       .sensor_read = anchor::sensor_read,
       .sensor_quantity = "anchor reaction (magnitude)",
       .describe = anchor::describe,
       .peak_quantity = "anchor reaction (magnitude)",
       .peak_count = anchor::peak_count,
       .peak_name = anchor::peak_name,
       .peak_read = anchor::peak_read},
      {.name = "boulder",
       .build = boulder::build,
       .count = boulder::count,
       .sensor_key = "boulder",
       .sensor_find = boulder::sensor_find,
       .sensor_read = boulder::sensor_read,
       .sensor_quantity = "force on the boulder (magnitude, without its weight)",
       .describe = boulder::describe},
      {.name = "load",
       .build = load::build,
       .count = load::count,
       .init_state = load::init_state,
       .forces = load::forces,
       .begin_phase = load::begin_phase,
       .phase_summary = load::phase_summary,
       .sensor_key = "load",
       .sensor_find = load::sensor_find,
       .sensor_read = load::sensor_read,
       .sensor_quantity = "applied load (total over its nodes, magnitude)",
       .describe = load::describe},
  };
  return kinds;
}

int kind_index(const std::string& name) {
  const std::vector<ComponentKind>& kinds = component_kinds();
  for (size_t k = 0; k < kinds.size(); ++k)
    if (name == kinds[k].name) return static_cast<int>(k);
  return -1;
}

void collect_kernels(Model& m) {
  m.force_kernels.clear();
  m.damping_kernels.clear();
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
    if (k.stiffness_damping) m.damping_kernels.push_back(k.stiffness_damping);
    if (k.kick) m.kick_kernels.push_back(k.kick);
    if (k.drift) m.drift_kernels.push_back(k.drift);
    if (k.gather) m.gather_kernels.push_back(k.gather), m.gather_kernel_kind.push_back(kind);
  }
}

}  // namespace nf
