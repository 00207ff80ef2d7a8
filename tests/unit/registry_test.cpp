// The component table: a kind absent from a scene never enters the step loop (its
// kernels are not in the Model's lists), and each present kind is called once per stage.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>

#include "components/cable.h"
#include "components/dissipator.h"
#include "components/post.h"
#include "components/registry.h"
#include "components/ring_net.h"
#include "components/sliding_cable.h"
#include "model/builder.h"
#include "scene/reader.h"

namespace {

nf::Model build(const std::string& t) { return nf::build_model(nf::SceneDoc::parse(t, "r.toml")); }

template <class V, class F>
bool has(const V& v, F f) {
  return std::find(v.begin(), v.end(), f) != v.end();
}

const std::string kBase = R"(
[solver]
dt = 1e-5
[[point]]
name = "a"
position = [0.0, 0.0, 0.0]
[[point]]
name = "b"
position = [2.0, 0.0, 0.0]
mass = 1.0
[[anchor]]
point = "a"
[[phase]]
name = "p"
duration = 0.001
)";

TEST(Registry, EveryKindHasOneEntryAndAFactory) {
  std::vector<std::string> names;
  for (const nf::ComponentKind& k : nf::component_kinds()) {
    EXPECT_NE(k.build, nullptr) << k.name;
    EXPECT_EQ(std::count(names.begin(), names.end(), k.name), 0) << k.name;
    names.push_back(k.name);
  }
  for (const char* n : {"point", "post", "ring_net", "cable", "sliding_cable", "cable_grid", "dissipator", "clip",
                        "anchor", "boulder", "load"})
    EXPECT_EQ(std::count(names.begin(), names.end(), n), 1) << n;
}

// The contract's two obligations outside the kind's own files: its tests, in a file named
// after it, and its rows in the dossier's kit table (its describe hook).
TEST(Registry, EveryKindHasATestFileAndADossierRow) {
  const std::string root = NETFALL_SOURCE_DIR;
  for (const nf::ComponentKind& k : nf::component_kinds()) {
    const std::string test = root + "/tests/unit/" + k.name + "_test.cpp";
    EXPECT_TRUE(std::filesystem::exists(test)) << "kind '" << k.name << "' has no test file " << test;
    EXPECT_TRUE(k.describe) << "kind '" << k.name << "' has no dossier row (describe)";
  }
}

// Every kind a scene has describes itself in the kit table, from the Model as built.
std::vector<nf::KitRow> rows_of(const nf::Model& m, const std::string& kind) {
  std::vector<nf::KitRow> rows;
  nf::component_kinds()[nf::kind_index(kind)].describe(m, rows);
  return rows;
}

TEST(Registry, EveryKindPresentHasKitRows) {
  const std::string root = NETFALL_SOURCE_DIR;
  const nf::Model a = nf::build_model(nf::SceneDoc::load(root + "/templates/scenes/barrier_a.toml"));
  const nf::Model load = build(kBase + "[[load]]\nname = \"pull\"\nnodes = [\"b\"]\nforce = [0.0, 0.0, -10.0]\n");
  std::vector<std::string> seen;
  for (const nf::Model* m : {&a, &load})
    for (const nf::ComponentKind& k : nf::component_kinds()) {
      if (!k.count || k.count(*m) == 0) continue;
      const std::vector<nf::KitRow> rows = rows_of(*m, k.name);
      EXPECT_FALSE(rows.empty()) << "kind '" << k.name << "' is in the scene and has no kit row";
      for (const nf::KitRow& r : rows) EXPECT_FALSE(r.kind.empty() || r.spec.empty()) << k.name;
      seen.push_back(k.name);
    }
  // A grid's cables and border anchors are the grid's rows, not listed twice.
  const nf::Model grid = nf::build_model(nf::SceneDoc::load(root + "/templates/scenes/cable_net.toml"));
  const std::vector<nf::KitRow> g = rows_of(grid, "cable_grid");
  ASSERT_EQ(g.size(), 2u);
  EXPECT_EQ(g[0].kind, "Cable net (grid)");
  EXPECT_EQ(g[1].kind, "Anchors (grid border)");
  EXPECT_TRUE(rows_of(grid, "cable").empty());
  EXPECT_TRUE(rows_of(grid, "anchor").empty());
  seen.push_back("cable_grid");
  for (const nf::ComponentKind& k : nf::component_kinds())
    EXPECT_NE(std::find(seen.begin(), seen.end(), k.name), seen.end()) << "no scene here has kind '" << k.name << "'";
}

TEST(Registry, AbsentKindsNeverEnterTheStepLoop) {
  const nf::Model cable = build(kBase + "[[cable]]\nname = \"c\"\npoints = [\"a\", \"b\"]\ndiameter = 0.01\n");
  ASSERT_EQ(cable.force_kernels.size(), 1u);
  EXPECT_TRUE(has(cable.force_kernels, &nf::cable::forces));
  EXPECT_FALSE(has(cable.force_kernels, &nf::dissipator::forces));
  EXPECT_FALSE(has(cable.force_kernels, &nf::ring_net::forces));
  EXPECT_FALSE(has(cable.force_kernels, &nf::sliding_cable::forces));
  EXPECT_TRUE(cable.kick_kernels.empty());
  EXPECT_TRUE(cable.drift_kernels.empty());
  EXPECT_TRUE(cable.gather_kernels.empty());
  EXPECT_FALSE(cable.has(nf::kBrakes) || cable.has(nf::kPlasticity) || cable.has(nf::kSliding) ||
               cable.has(nf::kPosts) || cable.has(nf::kContact));

  const nf::Model dev = build(kBase +
                              "[[dissipator]]\nname = \"d\"\npoints = [\"a\", \"b\"]\nk1 = 2.5e5\nfy = 2.5e4\n"
                              "k2 = 7150.0\nstroke = 2.5\n");
  ASSERT_EQ(dev.force_kernels.size(), 1u);
  EXPECT_TRUE(has(dev.force_kernels, &nf::dissipator::forces));
  EXPECT_TRUE(dev.has(nf::kBrakes));
  EXPECT_FALSE(has(dev.force_kernels, &nf::cable::forces));  // no bars: the bar kernel is out
}

}  // namespace
