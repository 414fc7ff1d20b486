#include <fstream>
#include <random>
#include <set>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "test_util.h"
#include "common/error.h"
#include "objects/peg_params_json.h"

namespace kpam2::objects {
namespace {

using Json = nlohmann::json;

const std::string kObjectsDir = std::string(KPAM2_SOURCE_DIR) + "/objects";

void WriteText(const std::string& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
}

// The error names `file`, has a pointer containing `where` and a message containing `what`.
template <typename F>
void ExpectInputError(F f, const std::string& file, const std::string& where, const std::string& what) {
  try {
    f();
    ADD_FAILURE() << "no InputError for " << file << " " << where;
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), file) << e.what();
    EXPECT_NE(std::string(e.what()).find(where), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
  }
}

TEST(KeypointFile, RoundTrips) {
  const std::string path = testing::FreshTestDir() + "/k.json";
  std::mt19937 rng(3);
  std::normal_distribution<double> g;
  std::map<std::string, Isometry3> keypoints;
  for (const char* name : {"peg_end", "handle", "a/b~c"}) {
    Isometry3 X = Isometry3::Identity();
    X.translation() = Vector3(g(rng), g(rng), g(rng)) * 0.01;
    X.linear() = Quaternion(g(rng), g(rng), g(rng), g(rng)).normalized().toRotationMatrix();
    keypoints[name] = X;
  }
  WriteKeypointFile("thing", keypoints, path);
  const auto back = LoadKeypointFile(path);
  ASSERT_EQ(back.size(), keypoints.size());
  for (const auto& [name, X] : keypoints) EXPECT_LT((back.at(name).matrix() - X.matrix()).norm(), 1e-15) << name;
}

TEST(KeypointFile, BadFilesNameTheFileAndPointer) {
  const std::string dir = testing::FreshTestDir();
  ExpectInputError([&] { LoadKeypointFile(dir + "/none.json"); }, dir + "/none.json", "", "cannot open");
  const std::vector<std::tuple<std::string, std::string, std::string>> cases = {
      {"{", "", "not valid JSON"},
      {"[]", "", "expected an object"},
      {R"({"frame": "O"})", "/keypoints", "missing"},
      {R"({"keypoints": {"peg_end": {"position_m": [0, 0], "quaternion_wxyz": [1, 0, 0, 0]}}})",
       "/keypoints/peg_end/position_m", "array of 3 numbers"},
      {R"({"keypoints": {"peg_end": {"position_m": [0, "x", 0], "quaternion_wxyz": [1, 0, 0, 0]}}})",
       "/keypoints/peg_end/position_m/1", "finite number"},
      {R"({"keypoints": {"peg_end": {"position_m": [0, 0, 0], "quaternion_wxyz": [2, 0, 0, 0]}}})",
       "/keypoints/peg_end/quaternion_wxyz", "unit quaternion"},
      {R"({"keypoints": {"peg_end": {"position_m": [0, 0, 0], "quaternion_wxyz": [1, 0, 0, 0], "x": 1}}})",
       "/keypoints/peg_end/x", "unknown key"},
      {R"({"frame": "W", "keypoints": {}})", "/frame", "\"O\""},
      {R"({"keypoints": {}, "colour": 1})", "/colour", "unknown key"},
  };
  for (const auto& [text, where, what] : cases) {
    const std::string path = dir + "/bad.json";
    WriteText(path, text);
    ExpectInputError([&] { LoadKeypointFile(path); }, path, where, what);
  }
}

TEST(PegParamsJson, ReadsUnitsAndRoundTrips) {
  const Json j = Json::parse(R"({"section": "polygon", "sides": 5, "width_mm": 18, "length_mm": 75,
      "chamfer_mm": 1, "handle": "cylinder", "handle_size_mm": [22, 22, 40], "handle_offset_mm": 6,
      "density_kg_m3": 1100})");
  InputErrors errors;
  const PegParams p = PegParamsFromJson(j, "f.json", "/params", errors);
  ASSERT_TRUE(errors.empty()) << (errors.empty() ? "" : errors.errors().front().what());
  EXPECT_EQ(p.section, Section::kPolygon);
  EXPECT_EQ(p.sides, 5);
  EXPECT_EQ(p.width_m, 0.018);
  EXPECT_EQ(p.length_m, 0.075);
  EXPECT_EQ(p.chamfer_m, 0.001);
  EXPECT_EQ(p.handle, HandleShape::kCylinder);
  EXPECT_EQ(p.handle_size_m, Vector3(0.022, 0.022, 0.040));
  EXPECT_EQ(p.handle_offset_m, 0.006);
  EXPECT_EQ(p.density_kg_m3, 1100);
  EXPECT_EQ(PegParamsToJson(p), j);
  const PegParams q = PegParamsFromJson(PegParamsToJson(p), "f.json", "", errors);
  EXPECT_TRUE(errors.empty());
  EXPECT_EQ(q.width_m, p.width_m);
  EXPECT_EQ(q.handle_size_m, p.handle_size_m);
  // Missing keys take the defaults.
  const PegParams d = PegParamsFromJson(Json::object(), "f.json", "", errors);
  EXPECT_TRUE(errors.empty());
  EXPECT_EQ(d.width_m, PegParams().width_m);
  EXPECT_EQ(PegParamsFromJson(PegParamsToJson(PegParams()), "f", "", errors).length_m, PegParams().length_m);
}

TEST(PegParamsJson, EveryProblemIsReportedWithFileAndPointer) {
  const std::string ptr = "/instances/3/params";
  const std::vector<std::tuple<std::string, std::string, std::string>> cases = {
      {R"({"widht_mm": 20})", "/widht_mm", "unknown key"},
      {R"({"width_mm": "20"})", "/width_mm", "expected a number of millimetres"},
      {R"({"width_mm": 40})", "/width_mm", "out of range [8, 30] mm"},
      {R"({"length_mm": 20})", "/length_mm", "out of range [40, 150] mm"},
      {R"({"section": "hexagon"})", "/section", "expected square, rectangle, round, polygon or usb_a"},
      {R"({"section": 6})", "/section", "expected square"},
      {R"({"section": "polygon", "sides": 9})", "/sides", "3 to 8 sides"},
      {R"({"section": "polygon", "sides": 6.5})", "/sides", "expected an integer"},
      {R"({"sides": 6})", "/sides", "only to section \"polygon\""},
      {R"({"depth_mm": 12})", "/depth_mm", "only to section \"rectangle\""},
      {R"({"chamfer_mm": 5})", "/chamfer_mm", "quarter of the width"},
      {R"({"handle": "knob"})", "/handle", "expected box, cylinder, tee or none"},
      {R"({"handle_size_mm": [30, 20]})", "/handle_size_mm", "array of 3 numbers"},
      {R"({"handle_size_mm": [30, null, 40]})", "/handle_size_mm/1", "expected a number"},
      {R"({"handle_size_mm": [30, 20, 90]})", "/handle_size_mm", "(0, 80] mm"},
      {R"({"handle_offset_mm": 40})", "/handle_offset_mm", "overlapping"},
      {R"({"density_kg_m3": -5})", "/density_kg_m3", "positive"},
      {R"({"density_kg_m3": true})", "/density_kg_m3", "expected a positive number"},
  };
  for (const auto& [text, where, what] : cases) {
    InputErrors errors;
    PegParamsFromJson(Json::parse(text), "scenario.json", ptr, errors);
    ASSERT_EQ(errors.size(), 1u) << text;
    const InputError& e = errors.errors().front();
    EXPECT_EQ(e.file(), "scenario.json");
    EXPECT_EQ(e.where(), ptr + where) << text << ": " << e.what();
    EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << text << ": " << e.what();
  }
  InputErrors errors;
  PegParamsFromJson(Json::parse(R"({"width_mm": 3, "length_mm": 1, "bogus": 0})"), "s.json", ptr, errors);
  EXPECT_EQ(errors.size(), 3u);
  PegParamsFromJson(Json::parse("[1]"), "s.json", ptr, errors);
  EXPECT_EQ(errors.errors().back().where(), ptr);
}

TEST(Catalog, HasAtLeastTwelvePegsSpanningTheRangesAndAllGenerate) {
  const std::vector<std::string> names = ListCatalogPegs(kObjectsDir);
  ASSERT_GE(names.size(), 12u);
  const std::string dir = testing::FreshTestDir();
  std::set<std::string> sections, handles;
  std::set<int> polygon_sides;
  double w_min = 1, w_max = 0, l_min = 1, l_max = 0;
  bool chamfered = false, sharp = false, offset = false;
  for (const std::string& name : names) {
    SCOPED_TRACE(name);
    const PegParams p = LoadCatalogPeg(kObjectsDir, name);
    EXPECT_EQ(p.name, name);
    const ObjectInstance peg = MakePeg(p, dir);
    const ObjectInstance hole = MakeHoleFor(peg, HoleParams(), dir);
    EXPECT_GT(peg.inertia.mass, 0);
    EXPECT_FALSE(hole.collision.empty());
    sections.insert(ToString(p.section));
    handles.insert(ToString(p.handle));
    if (p.section == Section::kPolygon) polygon_sides.insert(p.sides);
    w_min = std::min(w_min, p.width_m);
    w_max = std::max(w_max, p.width_m);
    l_min = std::min(l_min, p.length_m);
    l_max = std::max(l_max, p.length_m);
    (p.chamfer_m > 0 ? chamfered : sharp) = true;
    offset = offset || (p.handle != HandleShape::kNone && p.handle_offset_m != 0);
  }
  EXPECT_EQ(sections, (std::set<std::string>{"square", "rectangle", "round", "polygon"}));
  for (int n : {3, 5, 6, 8}) EXPECT_TRUE(polygon_sides.count(n)) << n;
  for (const char* h : {"box", "cylinder", "tee"}) EXPECT_TRUE(handles.count(h)) << h;
  EXPECT_LE(w_min, 0.010);
  EXPECT_GE(w_max, 0.028);
  EXPECT_LE(l_min, 0.050);
  EXPECT_GE(l_max, 0.140);
  EXPECT_TRUE(chamfered && sharp && offset);
}

TEST(Catalog, BadEntriesNameTheFileAndPointer) {
  const std::string dir = testing::FreshTestDir();
  std::filesystem::create_directories(dir + "/pegs");
  const std::string file = dir + "/pegs/p.json";
  ExpectInputError([&] { LoadCatalogPeg(dir, "p"); }, file, "", "cannot open");
  WriteText(file, R"({"name": "q", "params": {}, "notes": ""})");
  ExpectInputError([&] { LoadCatalogPeg(dir, "p"); }, file, "/name", "\"p\"");
  WriteText(file, R"({"name": "p", "params": {"width_mm": 50}, "notes": ""})");
  ExpectInputError([&] { LoadCatalogPeg(dir, "p"); }, file, "/params/width_mm", "out of range");
  WriteText(file, R"({"name": "p", "params": {}, "notes": "", "extra": 1})");
  ExpectInputError([&] { LoadCatalogPeg(dir, "p"); }, file, "/extra", "unknown key");
  WriteText(file, R"({"name": "p", "notes": ""})");
  ExpectInputError([&] { LoadCatalogPeg(dir, "p"); }, file, "/params", "missing");
  WriteText(file, "{\"name\": ");
  ExpectInputError([&] { LoadCatalogPeg(dir, "p"); }, file, "", "not valid JSON");
  EXPECT_EQ(ListCatalogPegs(dir), std::vector<std::string>{"p"});
  EXPECT_THROW(ListCatalogPegs(dir + "/nowhere"), InputError);
}

}  // namespace
}  // namespace kpam2::objects
