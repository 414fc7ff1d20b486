// Parameter sweeps without running them: parsing --vary, the points of a grid and of a zip, xF
// scaling, errors that name the point and the pointer, and the manifest's round trip.
#include "run/param_sweep.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "common/error.h"

namespace kpam2::experiment {
namespace {

namespace fs = std::filesystem;

constexpr double kDeg = M_PI / 180;
const std::string kObjects = std::string(KPAM2_SOURCE_DIR) + "/objects";

// A small scenario file in a fresh directory; returns its path.
std::string WriteScenario(const std::string& test) {
  const fs::path dir = fs::path(::testing::TempDir()) / ("param_sweep_" + test);
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path path = dir / "base.json";
  std::ofstream(path) << R"({"name": "base", "seed": 4,
    "instances": [{"name": "square_20", "catalog": "peg_square_20"}],
    "grasp": {"roll_deg": [-2, 2], "along_mm": [-1, 3]},
    "perception": {"grasped": {"position_sigma_mm": 0.5}},
    "methods": [{"name": "closed_loop", "trials": 3}, {"name": "open_loop", "trials": 2}]})";
  return path.string();
}

SweepSpec Spec(const std::string& path, std::vector<std::string> vary, SweepMode mode = SweepMode::kGrid) {
  SweepSpec spec;
  spec.scenario_path = path;
  for (const auto& v : vary) spec.axes.push_back(ParseSweepAxis(v));
  spec.mode = mode;
  return spec;
}

TEST(ParseSweepAxis, SplitsAtCommasOutsideBracketsAndQuotes) {
  const SweepAxis a = ParseSweepAxis("/grasp/roll_deg=[-1, 1],x2, [0,3]");
  EXPECT_EQ(a.pointer, "/grasp/roll_deg");
  EXPECT_EQ(a.values, (std::vector<std::string>{"[-1, 1]", "x2", "[0,3]"}));
  EXPECT_EQ(ParseSweepAxis(R"(/start/detector="a,b",oracle)").values,
            (std::vector<std::string>{"\"a,b\"", "oracle"}));
  EXPECT_EQ(ParseSweepAxis(R"(/x={"a": [1, 2], "b": 3},4)").values,
            (std::vector<std::string>{R"({"a": [1, 2], "b": 3})", "4"}));
}

TEST(ParseSweepAxis, RefusesMalformedInputNamingTheOption) {
  for (const char* text : {"grasp=1", "=1", "/hole/clearance_mm", "/a=1,,2", "/a=", "/a~2=1"}) {
    try {
      ParseSweepAxis(text);
      ADD_FAILURE() << "accepted: " << text;
    } catch (const InputError& e) {
      EXPECT_EQ(e.where().rfind("--vary", 0), 0u) << e.what();
    }
  }
}

TEST(PlanSweep, GridScalesRangesBlocksAndIntegers) {
  const std::string path = WriteScenario("grid");
  const SweepPlan plan =
      PlanSweep(Spec(path, {"/grasp=x0.5,x2", "/sim/solver_iterations=x0.5,30"}), kObjects, "/tmp/out");
  ASSERT_EQ(plan.points.size(), 4u);
  // The first key varies slowest.
  EXPECT_EQ(plan.points[0].name, "0_grasp=x0.5_solver_iterations=x0.5");
  EXPECT_EQ(plan.points[1].name, "1_grasp=x0.5_solver_iterations=30");
  EXPECT_EQ(plan.points[3].values, (std::vector<std::string>{"x2", "30"}));
  const Scenario& p0 = plan.points[0].scenario;
  EXPECT_NEAR(p0.grasp.roll_rad.lo, -1 * kDeg, 1e-15);
  EXPECT_NEAR(p0.grasp.roll_rad.hi, 1 * kDeg, 1e-15);
  EXPECT_NEAR(p0.grasp.along_m.lo, -0.0005, 1e-15);  // both ends of [-1, 3] mm
  EXPECT_NEAR(p0.grasp.along_m.hi, 0.0015, 1e-15);
  EXPECT_EQ(p0.grasp.yaw_rad.hi, 0);  // a default of 0 stays 0
  EXPECT_EQ(p0.sim.solver_iterations, 10);  // 20 × 0.5, still an integer
  EXPECT_NE(plan.points[0].scenario_text.find("\"solver_iterations\": 10,"), std::string::npos);
  EXPECT_NEAR(plan.points[3].scenario.grasp.roll_rad.hi, 4 * kDeg, 1e-15);
  EXPECT_EQ(plan.points[3].scenario.sim.solver_iterations, 30);
  // Everything else is the base's.
  EXPECT_EQ(plan.points[3].scenario.perception.grasped.position_sigma_m, plan.base.perception.grasped.position_sigma_m);
  EXPECT_EQ(plan.points[3].scenario.methods.size(), 2u);
}

TEST(PlanSweep, ZipPairsTheValues) {
  const std::string path = WriteScenario("zip");
  const SweepPlan plan =
      PlanSweep(Spec(path, {"/hole/clearance_mm=0.1,0.3", "/force_limit_N=30,50"}, SweepMode::kZip), kObjects, "/o");
  ASSERT_EQ(plan.points.size(), 2u);
  EXPECT_DOUBLE_EQ(plan.points[1].scenario.hole.clearance_m, 0.0003);
  EXPECT_DOUBLE_EQ(plan.points[1].scenario.force_limit_N, 50);
  EXPECT_THROW(PlanSweep(Spec(path, {"/hole/clearance_mm=0.1,0.3", "/force_limit_N=30"}, SweepMode::kZip), kObjects,
                         "/o"),
               InputError);
}

TEST(PlanSweep, APointAtTheBaseValuesHasTheBaseScenario) {
  const std::string path = WriteScenario("same");
  const SweepPlan plan = PlanSweep(Spec(path, {"/force_limit_N=40,x1", "/grasp=x1"}), kObjects, "/o");
  for (const SweepPoint& p : plan.points) EXPECT_EQ(ScenarioHash(p.scenario), ScenarioHash(plan.base)) << p.name;
}

TEST(PlanSweep, ErrorsNameEveryBadPointAndThePointer) {
  const std::string path = WriteScenario("bad");
  try {
    PlanSweep(Spec(path, {"/hole/clearance_mm=0.2,-1,0"}), kObjects, "/tmp/sweep_out");
    FAIL() << "accepted a negative clearance";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("sweep point 1 (/hole/clearance_mm=-1): /tmp/sweep_out/points/1_clearance_mm=-1/scenario.json: "
                        "at /hole/clearance_mm"),
              std::string::npos)
        << what;
    EXPECT_NE(what.find("sweep point 2 (/hole/clearance_mm=0)"), std::string::npos) << what;
    EXPECT_EQ(what.find("sweep point 0"), std::string::npos) << what;
  }
  for (const std::vector<std::string>& vary : std::vector<std::vector<std::string>>{
           {"/hole/clearence_mm=1"},            // no such key
           {"/task=x2"},                        // nothing to scale
           {"/grasp=x-1"},                      // a negative factor
           {"/grasp=x1", "/grasp/roll_deg=1"},  // overlapping keys
           {"/instances/3/name=a"}}) {          // no such element
    EXPECT_THROW(PlanSweep(Spec(path, vary), kObjects, "/o"), InputError) << vary[0];
  }
  EXPECT_FALSE(fs::exists("/tmp/sweep_out"));
}

TEST(SweepManifest, RoundTrips) {
  const std::string path = WriteScenario("manifest");
  const SweepPlan plan = PlanSweep(Spec(path, {"/grasp/roll_deg=[-1,1],x3"}), kObjects, "/o");
  SweepManifest m;
  m.scenario = path;
  m.scenario_name = plan.base.name;
  m.scenario_hash = ScenarioHash(plan.base);
  m.mode = SweepMode::kZip;
  m.axes = plan.spec.axes;
  m.shard = Shard{1, 3};
  for (const SweepPoint& p : plan.points) m.points.push_back({p.name, p.values, ScenarioHash(p.scenario)});
  const std::string dir = fs::path(path).parent_path().string();
  std::ofstream(dir + "/sweep.json") << SweepManifestText(m);
  const SweepManifest back = ReadSweepManifest(dir);
  EXPECT_TRUE(SameSweep(m, back));
  EXPECT_EQ(back.shard.ToString(), "1/3");
  EXPECT_EQ(back.points[0].name, "0_roll_deg=-1_1");
  SweepManifest other = back;
  other.points[1].scenario_hash = "0";
  EXPECT_FALSE(SameSweep(m, other));
}

}  // namespace
}  // namespace kpam2::experiment
