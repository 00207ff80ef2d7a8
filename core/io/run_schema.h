#pragma once
// run.h5's schema in one place: every path the writer, the reader and the XDMF index use,
// with its shape, type and unit. viz/ and reports/ read run.h5 only through RunReader.
// Root attributes: scene_text (as run), scene_file_text (the file as written),
// scene_overrides (what changed it, one "--set key=value" or "erase key" per line),
// scene_path, program_version, source_revision, run_id, scene_hash (strings), dt [s], frame_rate [Hz], force_rate [Hz]
// (float64), format_version (int32, 1). Empty kinds keep their datasets with a zero dimension. Strings are
// variable-length UTF-8; /frames/* and /sensors/{time,values} are chunked with an unlimited first dimension (n_f
// frames, n_s sensor samples).

namespace nf::h5 {

inline constexpr const char* kTopology = "/topology";                      // group: what the run's Model is made of
inline constexpr const char* kTopologyNodeNames = "/topology/node_names";  // (n_node) string: node names
inline constexpr const char* kTopologyNodeMass = "/topology/node_mass";    // (n_node) f64 [kg]: lumped masses
inline constexpr const char* kTopologyBarNodes = "/topology/bar_nodes";    // (n_bar, 2) i32: cable bars' end nodes
inline constexpr const char* kTopologyBarRestLength =
    "/topology/bar_rest_length";                                         // (n_bar) f64 [m]: bars' unstretched lengths
inline constexpr const char* kTopologyBarCable = "/topology/bar_cable";  // (n_bar) i32: each bar's cable
inline constexpr const char* kTopologyCableNames = "/topology/cable_names";    // (n_cable) string: cable names
inline constexpr const char* kTopologyAnchorNodes = "/topology/anchor_nodes";  // (n_anchor) i32: anchored nodes
inline constexpr const char* kTopologyAnchorNames = "/topology/anchor_names";  // (n_anchor) string: anchor names
inline constexpr const char* kTopologySegments =
    "/topology/segments";  // (n_seg, 2) i32: every drawn (contact) segment's end nodes
inline constexpr const char* kTopologySegmentKind =
    "/topology/segment_kind";  // (n_seg) i32: its kind: an index into segment_kind_names
inline constexpr const char* kTopologySegmentGroup =
    "/topology/segment_group";  // (n_seg) i32: its element in that kind (bar, segment, ring, device)
inline constexpr const char* kTopologySegmentKindNames =
    "/topology/segment_kind_names";  // (n_seg_kind) string: component kinds' names ("ring_net", ...)
inline constexpr const char* kTopologyPostNodes =
    "/topology/post_nodes";  // (n_post, 2) i32: posts' head and base nodes
inline constexpr const char* kTopologyPostDiameter =
    "/topology/post_diameter";                                             // (n_post) f64 [m]: posts' outer diameters
inline constexpr const char* kTopologyPostNames = "/topology/post_names";  // (n_post) string: post names
inline constexpr const char* kBodies =
    "/bodies";  // group: one subgroup /bodies/<i> per rigid body (attrs name, kind, radius [m], mass [kg]; vertices
                // (n_vert, 3) f64 [m], faces i32, face_offsets i32)
inline constexpr const char* kFrames = "/frames";                        // group: the frames
inline constexpr const char* kFramesTime = "/frames/time";               // (n_f) f64 [s]: frame times
inline constexpr const char* kFramesPhase = "/frames/phase";             // (n_f) i32: the phase of each frame
inline constexpr const char* kFramesPositions = "/frames/positions";     // (n_f, n_node, 3) f64 [m]: node positions
inline constexpr const char* kFramesBarTension = "/frames/bar_tension";  // (n_f, n_bar) f32 [N]: cable bar tensions
inline constexpr const char* kFramesSegmentForce =
    "/frames/segment_force";  // (n_f, n_seg) f32 [N]: each segment's force
inline constexpr const char* kFramesBodyPosition =
    "/frames/body_position";  // (n_f, n_body, 3) f64 [m]: bodies' centres of mass
inline constexpr const char* kFramesBodyOrientation =
    "/frames/body_orientation";                      // (n_f, n_body, 4) f64: bodies' quaternions (w, x, y, z)
inline constexpr const char* kSensors = "/sensors";  // group: the named sensors
inline constexpr const char* kSensorsNames = "/sensors/names";      // (n_sensor) string: sensor names
inline constexpr const char* kSensorsKinds = "/sensors/kinds";      // (n_sensor) string: each sensor's component kind
inline constexpr const char* kSensorsTargets = "/sensors/targets";  // (n_sensor) string: the element it reads, in words
inline constexpr const char* kSensorsQuantities = "/sensors/quantities";  // (n_sensor) string: the quantity, in words
inline constexpr const char* kSensorsTime = "/sensors/time";              // (n_s) f64 [s]: sample times
inline constexpr const char* kSensorsValues = "/sensors/values";          // (n_s, n_sensor) f64 [N]: sampled values
inline constexpr const char* kTopologyDissipatorNames =
    "/topology/dissipator_names";  // (n_dev) string: energy dissipating devices' names
inline constexpr const char* kTopologyDissipatorNodes =
    "/topology/dissipator_nodes";  // (n_dev, 2) i32: each device's end nodes
inline constexpr const char* kTopologyDissipatorRestLength =
    "/topology/dissipator_rest_length";  // (n_dev) f64 [m]: each device's unstretched length
inline constexpr const char* kTopologyClipNames = "/topology/clip_names";  // (n_clip) string: clips' names
inline constexpr const char* kTopologyClipNodes = "/topology/clip_nodes";  // (n_clip, 2) i32: net node, cable node
inline constexpr const char* kTopologySlidingCableNames =
    "/topology/sliding_cable_names";  // (n_sliding) string: sliding cables' names
inline constexpr const char* kTopologyEnergyTerms =
    "/topology/energy_terms";  // (n_term) string: the ledger's terms, the columns of /frames/energy
inline constexpr const char* kFramesDissipatorElongation =
    "/frames/dissipator_elongation";  // (n_f, n_dev) f32 [m]: each device's elongation L - L0
inline constexpr const char* kFramesAnchorReaction =
    "/frames/anchor_reaction";  // (n_f, n_anchor, 3) f32 [N]: each anchor's reaction on the barrier
inline constexpr const char* kFramesEnergy =
    "/frames/energy";  // (n_f, n_term) f64 [J]: the energy ledger at each frame (terms in /topology/energy_terms)
inline constexpr const char* kTopologyPhaseNames =
    "/topology/phase_names";  // (n_phase) string: every phase's full name (UTF-8); row k of /phases is phase k
inline constexpr const char* kPhases =
    "/phases";  // (n_phase) compound: {name char[64], type char[16], t_start f64 [s], t_end f64 [s], steps i64}

// The unit of every dataset, written as its "units" attribute ("1": a number without unit,
// "-": names and indices). /bodies/<i>/vertices are [m], their faces "-".
struct DatasetUnit {
  const char* path;
  const char* units;
};
inline constexpr DatasetUnit kUnits[] = {
    {kTopologyNodeNames, "-"},
    {kTopologyNodeMass, "kg"},
    {kTopologyBarNodes, "-"},
    {kTopologyBarRestLength, "m"},
    {kTopologyBarCable, "-"},
    {kTopologyCableNames, "-"},
    {kTopologyAnchorNodes, "-"},
    {kTopologyAnchorNames, "-"},
    {kTopologySegments, "-"},
    {kTopologySegmentKind, "-"},
    {kTopologySegmentGroup, "-"},
    {kTopologySegmentKindNames, "-"},
    {kTopologyPostNodes, "-"},
    {kTopologyPostDiameter, "m"},
    {kTopologyPostNames, "-"},
    {kTopologyDissipatorNames, "-"},
    {kTopologyDissipatorNodes, "-"},
    {kTopologyDissipatorRestLength, "m"},
    {kTopologyClipNames, "-"},
    {kTopologyClipNodes, "-"},
    {kTopologySlidingCableNames, "-"},
    {kTopologyEnergyTerms, "-"},
    {kTopologyPhaseNames, "-"},
    {kFramesTime, "s"},
    {kFramesPhase, "-"},
    {kFramesPositions, "m"},
    {kFramesBarTension, "N"},
    {kFramesSegmentForce, "N"},
    {kFramesBodyPosition, "m"},
    {kFramesBodyOrientation, "1"},
    {kFramesDissipatorElongation, "m"},
    {kFramesAnchorReaction, "N"},
    {kFramesEnergy, "J"},
    {kSensorsNames, "-"},
    {kSensorsKinds, "-"},
    {kSensorsTargets, "-"},
    {kSensorsQuantities, "-"},
    {kSensorsTime, "s"},
    {kSensorsValues, "N"},
    {kPhases, "s"},  // t_start, t_end [s]; name, type, steps have none
};

}  // namespace nf::h5
