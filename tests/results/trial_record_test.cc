#include "results/trial_record.h"

#include <regex>

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "common/error.h"

namespace kpam2::experiment {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

TrialRecord SampleRecord() {
  TrialRecord r;
  r.trial = 7;
  r.id = "closed_loop/7";
  r.task = "peg_hole";
  r.method = "closed_loop";
  r.instance = "peg_square_20";
  r.instance_tuned_on = true;
  r.seed = 18446744073709551615ULL;
  r.success = false;
  r.failure = Failure::kJam;
  r.failure_detail = "wedged at \"12 mm\"\n(no progress)";
  r.grasp_perturbation << 0.0012345, -0.002, 2.5 * kDeg, -1.25 * kDeg, 0.5 * kDeg, 0;
  r.placement << 0.55, -0.0314159, 12.0 * kDeg;
  r.peg_keypoint_error_m = 0.0004;
  r.peg_keypoint_error_rad = 0.75 * kDeg;
  r.hole_keypoint_error_m = 0.00123456789;
  r.hole_keypoint_error_rad = 0;
  r.final_depth_m = 0.0087;
  r.final_lateral_m = -1e-12;  // a rounding residue: written as 0, not -0
  r.peak_force_N = 31.41592;
  r.peak_penetration_m = 2e-5;
  r.penetration_flag = false;
  r.sim_time_s = 12.3456;
  return r;
}

TEST(Failure, NamesRoundTrip) {
  const Failure all[] = {Failure::kNone,       Failure::kJam,     Failure::kNoOverlap,  Failure::kCollisionWithFixture,
                         Failure::kForceLimit, Failure::kTimeout, Failure::kJointLimit, Failure::kSimDiverged,
                         Failure::kError,      Failure::kCrash};
  for (Failure f : all) EXPECT_EQ(FailureFromString(ToString(f)), f) << ToString(f);
  EXPECT_EQ(ToString(Failure::kCollisionWithFixture), "collision_with_fixture");
  EXPECT_EQ(ToString(Failure::kNoOverlap), "no_overlap");
  EXPECT_EQ(ToString(Failure::kSimDiverged), "sim_diverged");
  EXPECT_EQ(ToString(Failure::kCrash), "crash");
  EXPECT_THROW(FailureFromString("wedged"), std::invalid_argument);
}

TEST(TrialRecord, JsonLineHasFixedKeysOrderAndPrecision) {
  const std::string line = ToJsonLine(SampleRecord());
  EXPECT_EQ(line,
            R"({"id":"closed_loop/7","trial":7,"task":"peg_hole","method":"closed_loop","instance":"peg_square_20",)"
            R"("instance_tuned_on":true,"seed":18446744073709551615,"success":false,"failure":"jam",)"
            R"x("failure_detail":"wedged at \"12 mm\"\n(no progress)","grasp_along_mm":1.2345,)x"
            R"("grasp_across_mm":-2.0000,"grasp_roll_deg":2.5000,"grasp_pitch_deg":-1.2500,"grasp_yaw_deg":0.5000,)"
            R"("placement_x_mm":550.0000,"placement_y_mm":-31.4159,"placement_yaw_deg":12.0000,)"
            R"("peg_keypoint_error_mm":0.4000,"peg_keypoint_error_deg":0.7500,"hole_keypoint_error_mm":1.2346,)"
            R"("hole_keypoint_error_deg":0.0000,"estimate_error_mm":0.0000,"estimate_error_deg":0.0000,)" R"("registration_fitness":null,"registration_rmse_mm":null,"registration_points":0,"final_depth_mm":8.7000,"final_lateral_mm":0.0000,)"
            R"("peak_force_N":31.416,"peak_penetration_mm":0.0200,"penetration_flag":false,"sim_time_s":12.3456})");
  EXPECT_EQ(line.find('\n'), std::string::npos);
}

TEST(TrialRecord, RoundTripsWithinPrecisionAndIsByteStable) {
  const TrialRecord a = SampleRecord();
  const std::string line = ToJsonLine(a);
  EXPECT_EQ(ToJsonLine(a), line);  // same record, same bytes
  const TrialRecord b = FromJsonLine(line, "trials.jsonl", 1);
  EXPECT_EQ(ToJsonLine(b), line);  // written, read and written again: the same bytes
  EXPECT_EQ(b.trial, a.trial);
  EXPECT_EQ(b.id, a.id);
  EXPECT_EQ(b.task, a.task);
  EXPECT_EQ(b.method, a.method);
  EXPECT_EQ(b.instance, a.instance);
  EXPECT_EQ(b.instance_tuned_on, a.instance_tuned_on);
  EXPECT_EQ(b.seed, a.seed);
  EXPECT_EQ(b.success, a.success);
  EXPECT_EQ(b.failure, a.failure);
  EXPECT_EQ(b.failure_detail, a.failure_detail);
  for (int i = 0; i < 2; ++i) EXPECT_NEAR(b.grasp_perturbation[i], a.grasp_perturbation[i], 0.5e-7);
  for (int i = 2; i < 5; ++i) EXPECT_NEAR(b.grasp_perturbation[i], a.grasp_perturbation[i], 0.5e-4 * kDeg);
  EXPECT_NEAR(b.placement[0], a.placement[0], 0.5e-7);
  EXPECT_NEAR(b.placement[2], a.placement[2], 0.5e-4 * kDeg);
  EXPECT_NEAR(b.hole_keypoint_error_m, a.hole_keypoint_error_m, 0.5e-7);
  EXPECT_NEAR(b.final_depth_m, a.final_depth_m, 0.5e-7);
  EXPECT_NEAR(b.peak_force_N, a.peak_force_N, 0.5e-3);
  EXPECT_NEAR(b.peak_penetration_m, a.peak_penetration_m, 0.5e-7);
  EXPECT_EQ(b.penetration_flag, a.penetration_flag);
  EXPECT_NEAR(b.sim_time_s, a.sim_time_s, 0.5e-4);
}

TEST(TrialRecord, TheFreeMotionWrenchIsWrittenAfterThePenetrationFlagWhenSetAndRoundTrips) {
  TrialRecord r = SampleRecord();
  r.free_motion_force_N = 1.23456;
  const std::string line = ToJsonLine(r);
  EXPECT_NE(line.find(R"("penetration_flag":false,"free_motion_force_N":1.235,"sim_time_s")"), std::string::npos)
      << line;
  const TrialRecord b = FromJsonLine(line, "f", 1);
  ASSERT_TRUE(b.free_motion_force_N.has_value());
  EXPECT_NEAR(*b.free_motion_force_N, 1.235, 1e-9);
  EXPECT_EQ(ToJsonLine(b), line);
  EXPECT_FALSE(FromJsonLine(ToJsonLine(SampleRecord()), "f", 1).free_motion_force_N.has_value());
}

TEST(TrialRecord, WhetherALyingObjectWasStoodUpIsWrittenBeforeTheSimTimeWhenSetAndRoundTrips) {
  for (const bool stood : {true, false}) {
    TrialRecord r = SampleRecord();
    r.stood_up = stood;
    const std::string line = ToJsonLine(r);
    EXPECT_NE(line.find(std::string(R"("stood_up":)") + (stood ? "true" : "false") + R"(,"sim_time_s")"), std::string::npos)
        << line;
    const TrialRecord b = FromJsonLine(line, "f", 1);
    ASSERT_TRUE(b.stood_up.has_value());
    EXPECT_EQ(*b.stood_up, stood);
    EXPECT_EQ(ToJsonLine(b), line);
  }
  const std::string plain = ToJsonLine(SampleRecord());
  EXPECT_EQ(plain.find("stood_up"), std::string::npos);
  EXPECT_FALSE(FromJsonLine(plain, "f", 1).stood_up.has_value());
}

TEST(TrialRecord, SuccessHasNullFailureAndNonFiniteNumbersAreNull) {
  TrialRecord r = SampleRecord();
  r.success = true;
  r.failure = Failure::kNone;
  r.failure_detail = "";
  r.peak_force_N = std::nan("");
  const std::string line = ToJsonLine(r);
  EXPECT_NE(line.find(R"("success":true,"failure":null,"failure_detail":"")"), std::string::npos) << line;
  EXPECT_NE(line.find(R"("peak_force_N":null)"), std::string::npos) << line;
  const TrialRecord b = FromJsonLine(line, "f", 1);
  EXPECT_EQ(b.failure, Failure::kNone);
  EXPECT_TRUE(std::isnan(b.peak_force_N));
  EXPECT_EQ(ToJsonLine(b), line);
}

// The error names the file, the line and (for a bad field) its pointer.
void ExpectLineError(const std::string& line, const std::string& where, const std::string& fragment) {
  try {
    FromJsonLine(line, "run/trials.jsonl", 12);
    FAIL() << "accepted: " << line;
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "run/trials.jsonl");
    EXPECT_EQ(e.where(), where) << e.what();
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

std::string Replace(std::string s, const std::string& from, const std::string& to) {
  const size_t at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return s.replace(at, from.size(), to);
}

TEST(TrialRecord, CoverageIsWrittenOnlyForWipingAndReadBack) {
  TrialRecord r = SampleRecord();
  EXPECT_EQ(ToJsonLine(r).find("coverage"), std::string::npos);  // peg tasks: no key, files unchanged
  r.coverage = 0.87654321;
  r.success = false;
  r.failure = Failure::kNotAlignedWithEdge;
  const std::string line = ToJsonLine(r);
  EXPECT_NE(line.find("\"coverage\":0.8765"), std::string::npos) << line;
  const TrialRecord back = FromJsonLine(line, "t.jsonl", 1);
  ASSERT_TRUE(back.coverage.has_value());
  EXPECT_DOUBLE_EQ(*back.coverage, 0.8765);
  EXPECT_EQ(back.failure, Failure::kNotAlignedWithEdge);
  EXPECT_EQ(ToJsonLine(back), line);
}

TEST(TrialRecord, ContactProfileIsWrittenOnlyWhenThereWasContactAndReadBack) {
  TrialRecord r = SampleRecord();
  EXPECT_EQ(ToJsonLine(r).find("contact_profile"), std::string::npos);  // no contact: no key
  Vector6 a, b;
  a << 0.1, -0.2, 0.30004, 1, -2, 3.5;
  b << 0.01, 0.02, -0.03, 1.25, 0, -7;
  r.contact_profile.wrist = {a, b};
  r.contact_profile.keypoint = {b, a};
  const std::string line = ToJsonLine(r);
  EXPECT_NE(line.find(R"("contact_profile":{"wrist":[[0.1000,-0.2000,0.3000,1.0000,-2.0000,3.5000],)"),
            std::string::npos)
      << line;
  const TrialRecord back = FromJsonLine(line, "t.jsonl", 1);
  ASSERT_EQ(back.contact_profile.wrist.size(), 2u);
  ASSERT_EQ(back.contact_profile.keypoint.size(), 2u);
  EXPECT_NEAR(back.contact_profile.wrist[0][2], 0.3, 1e-12);  // 4 decimals
  EXPECT_DOUBLE_EQ(back.contact_profile.keypoint[0][5], -7);
  EXPECT_DOUBLE_EQ(back.contact_profile.keypoint[1][3], 1);
  EXPECT_EQ(ToJsonLine(back), line);
  // Malformed profiles name the key.
  EXPECT_THROW(FromJsonLine(Replace(line, R"({"wrist":[[0.1000,-0.2000,0.3000,1.0000,-2.0000,3.5000],)",
                                    R"({"wrist":[[0.1000,-0.2000,0.3000,1.0000,-2.0000],)"),
                            "t.jsonl", 3),
               InputError);
  try {
    FromJsonLine(Replace(line, R"(,[0.0100,0.0200,-0.0300,1.2500,0.0000,-7.0000]],"keypoint")", R"(],"keypoint")"),
                 "t.jsonl", 3);
    ADD_FAILURE() << "rows of different counts were accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/contact_profile"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("different numbers of rows"), std::string::npos) << e.what();
  }
}

TEST(TrialRecord, MalformedLinesNameFileLineAndField) {
  const std::string good = ToJsonLine(SampleRecord());
  ExpectLineError("{\"id\": ", "line 12", "malformed trial record");
  ExpectLineError("[1, 2]", "line 12", "expected a trial record");
  ExpectLineError(Replace(good, R"("seed":18446744073709551615,)", ""), "line 12, /seed", "missing key");
  ExpectLineError(Replace(good, R"("trial":7)", R"("trial":"7")"), "line 12, /trial", "non-negative integer");
  ExpectLineError(Replace(good, R"("success":false)", R"("success":0)"), "line 12, /success", "true or false");
  ExpectLineError(Replace(good, R"("failure":"jam")", R"("failure":"wedged")"), "line 12, /failure", "no_overlap");
  ExpectLineError(Replace(good, R"("failure":"jam")", R"("failure":null)"), "line 12, /failure",
                  "expected a failure name for a failed trial");
  ExpectLineError(Replace(good, R"("success":false)", R"("success":true)"), "line 12, /failure",
                  "expected null for a successful trial");
  ExpectLineError(Replace(good, R"("peak_force_N":31.416)", R"("peak_force_N":"big")"), "line 12, /peak_force_N",
                  "expected a number or null");
  ExpectLineError(Replace(good, R"("sim_time_s")", R"("wall_time_s":1,"sim_time_s")"), "line 12, /wall_time_s",
                  "unknown key");
  // A number beyond double is a parse problem of its own in nlohmann::json (out_of_range).
  ExpectLineError(Replace(good, R"("peak_force_N":31.416)", R"("peak_force_N":1e400)"), "line 12", "number overflow");
  ExpectLineError(Replace(good, R"("trial":7)", R"("trial":-7)"), "line 12, /trial", "non-negative integer");
  ExpectLineError(Replace(good, R"("trial":7)", R"("trial":7.5)"), "line 12, /trial", "non-negative integer");
  ExpectLineError(Replace(good, R"("trial":7)", R"("trial":99999999999)"), "line 12, /trial", "non-negative integer");
  ExpectLineError(Replace(good, R"("seed":18446744073709551615)", R"("seed":-1)"), "line 12, /seed", "integer in");
  ExpectLineError(Replace(good, R"("id":"closed_loop/7")", R"("id":7)"), "line 12, /id", "expected a string");
  ExpectLineError(Replace(good, R"("instance_tuned_on":true)", R"("instance_tuned_on":null)"),
                  "line 12, /instance_tuned_on", "true or false");
  // A field missing inside a vector's fields (fuzz/trials_fuzz.cc found this one aborting in Eigen).
  const std::string no_yaw = std::regex_replace(good, std::regex(R"("placement_yaw_deg":[^,]*,)"), "");
  ASSERT_NE(no_yaw, good);
  ExpectLineError(no_yaw, "line 12, /placement_yaw_deg", "missing key");
  const std::string no_roll = std::regex_replace(good, std::regex(R"("grasp_roll_deg":[^,]*,)"), "");
  ASSERT_NE(no_roll, good);
  ExpectLineError(no_roll, "line 12, /grasp_roll_deg", "missing key");
}

}  // namespace
}  // namespace kpam2::experiment
