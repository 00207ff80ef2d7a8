#pragma once
// ModelBuilder: the mutable workspace the component factories fill while a scene is read.
// It owns the Model under construction and the table of named points (every node has a
// name, so routes and anchors can refer to generated nodes too).
#include <set>
#include <string>
#include <unordered_map>
#include <vector>

#include "model/model.h"
#include "scene/reader.h"

namespace nf {

class ModelBuilder {
 public:
  Model m;

  // Adds a node; an empty name is replaced by "node[i]". Returns its index.
  int add_node(const std::string& name, const Vec3& x, double mass, NodeKind kind = NodeKind::kPoint);
  // Index of a named node, or -1.
  int find_node(const std::string& name) const;
  // Looks a reference up; records an error at t.key ("unknown point ...") when absent.
  int node_ref(Table& t, std::string_view key, const std::string& name);

  // Route groups: named ordered node lists a route entry may name instead of a node (ring
  // nets register "<net>.top", "<net>.bottom", "<net>.left", "<net>.right", "<net>.row:J").
  // add_group also registers the reversed list as "<name>:rev". Returns false (and adds
  // nothing) when the name is already a group or a node.
  bool add_group(const std::string& name, const std::vector<int>& nodes);
  // The nodes of a group in order, or nullptr.
  const std::vector<int>* find_group(const std::string& name) const;
  // Expands a route (node names and group names, in order) into node indices. An unknown
  // entry records an error at t.key (naming file and line, and the groups) and gives an
  // empty result; so does an empty expansion.
  std::vector<int> route_ref(Table& t, std::string_view key, const std::vector<std::string>& names);

  // Names must be unique within a kind: records an error at t.key on a clash.
  bool claim_name(Table& t, std::string_view key, const std::string& kind, const std::string& name);
  // A table that failed (its error reported) built nothing: a reference to its name is then
  // a consequence of that error, not a new one ("unknown boulder"), and is not reported.
  void failed_table(const std::string& kind, const std::string& name) { failed_.insert(kind + ":" + name); }
  // Also true when a failed table generated names starting with what it recorded under
  // kind + "*" (a grid "g" that failed: its border anchors "g[i,j]").
  bool is_failed(const std::string& kind, const std::string& name) const {
    if (failed_.count(kind + ":" + name)) return true;
    for (auto it = failed_.lower_bound(kind + "*:"); it != failed_.end() && it->rfind(kind + "*:", 0) == 0; ++it)
      if (name.rfind(it->substr(kind.size() + 2), 0) == 0) return true;
    return false;
  }

 private:
  std::unordered_map<std::string, int> node_index_;
  std::set<std::string> failed_;  // "kind:name" of the tables that failed
  // Where each node comes from ("file:line:col" and key of the table that made it), for
  // messages about nodes after reading; set by claim_name() as each table is read.
  std::string origin_where_, origin_key_;
  std::vector<std::string> node_where_, node_key_;

 public:
  const std::string& node_where(int i) const { return node_where_[i]; }
  const std::string& node_key(int i) const { return node_key_[i]; }
  // Nodes whose name an earlier node already had (the second of each pair): reported by
  // build_model, since a name must name one node.
  const std::vector<std::pair<int, int>>& name_clashes() const { return clashes_; }

 private:
  std::vector<std::pair<int, int>> clashes_;                  // (earlier node, node)
  std::unordered_map<std::string, std::string> names_;        // "kind/name" -> owner path
  std::unordered_map<std::string, std::vector<int>> groups_;  // route groups (and ":rev")
};

// Builds the Model from a parsed scene. Throws SceneError listing every problem.
Model build_model(const SceneDoc& doc);
// Loads a scene file, applies "key=value" overrides, builds. Throws SceneError.
Model load_model(const std::string& path, const std::vector<std::string>& overrides = {});

}  // namespace nf
