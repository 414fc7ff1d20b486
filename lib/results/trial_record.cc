#include "results/trial_record.h"

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "common/error.h"
#include "common/json_strict.h"
#include "scenario/json_fields.h"

namespace kpam2::experiment {
namespace {

using internal::Json;
using internal::Unit;

constexpr int kLengthDecimals = 4;  // mm: 0.1 µm
constexpr int kAngleDecimals = 4;   // deg
constexpr int kForceDecimals = 3;   // N
constexpr int kTimeDecimals = 4;    // s
constexpr int kProfileDecimals = 4; // N, N·m

struct FailureName {
  Failure failure;
  const char* name;
};
constexpr FailureName kFailureNames[] = {
    {Failure::kNone, "none"},
    {Failure::kJam, "jam"},
    {Failure::kNoOverlap, "no_overlap"},
    {Failure::kCollisionWithFixture, "collision_with_fixture"},
    {Failure::kForceLimit, "force_limit"},
    {Failure::kTimeout, "timeout"},
    {Failure::kJointLimit, "joint_limit"},
    {Failure::kSimDiverged, "sim_diverged"},
    {Failure::kError, "error"},
    {Failure::kCrash, "crash"},
    {Failure::kRegistrationFailed, "registration_failed"},
    {Failure::kWrongWayRound, "wrong_way_round"},
    {Failure::kOffByStud, "off_by_stud"},
    {Failure::kNotSeated, "not_seated"},
    {Failure::kGraspFailed, "grasp_failed"},
    {Failure::kObjectDropped, "object_dropped"},
    {Failure::kIkFailed, "ik_failed"},
    {Failure::kCollisionInTransit, "collision_in_transit"},
    {Failure::kCollisionWithTable, "collision_with_table"},
    {Failure::kNotAlignedWithEdge, "not_aligned_with_edge"},
    {Failure::kContactLost, "contact_lost"},
    {Failure::kAgentError, "agent_error"},
};

// Appends "key": value pairs in call order; one line, no spaces.
class LineWriter {
 public:
  void String(const char* key, const std::string& s) {
    Key(key);
    out_ += Json(s).dump(-1, ' ', false, Json::error_handler_t::replace);
  }
  void Integer(const char* key, long long v) {
    Key(key);
    out_ += std::to_string(v);
  }
  void Unsigned(const char* key, std::uint64_t v) {
    Key(key);
    out_ += std::to_string(v);
  }
  void Bool(const char* key, bool v) {
    Key(key);
    out_ += v ? "true" : "false";
  }
  void Null(const char* key) {
    Key(key);
    out_ += "null";
  }
  // Non-finite values (a diverged simulation) are written as null.
  void Number(const char* key, double si, Unit unit, int decimals) {
    Key(key);
    const double v = unit == Unit::kMm ? si * 1000.0 : unit == Unit::kDeg ? si * (180.0 / 3.14159265358979323846) : si;
    out_ += std::isfinite(v) ? internal::FormatFixed(v, decimals) : "null";
  }
  // "key":[[a,b,…],…] in SI units.
  void Rows(const char* key, const std::vector<Vector6>& rows, int decimals) {
    Key(key);
    out_ += '[';
    for (size_t i = 0; i < rows.size(); ++i) {
      out_ += i ? ",[" : "[";
      for (int c = 0; c < 6; ++c) {
        if (c) out_ += ',';
        out_ += std::isfinite(rows[i][c]) ? internal::FormatFixed(rows[i][c], decimals) : "null";
      }
      out_ += ']';
    }
    out_ += ']';
  }
  // A nested object: {"key":{…}} with the inner writer's pairs.
  void Object(const char* key, const LineWriter& inner) {
    Key(key);
    out_ += inner.out_ + "}";
  }
  std::string Finish() { return out_ + "}"; }

 private:
  void Key(const char* key) {
    out_ += out_.empty() ? "{\"" : ",\"";
    out_ += key;
    out_ += "\":";
  }
  std::string out_;
};

// The record's keys, in the order ToJsonLine writes them.
const std::vector<std::string> kKeys = {"id",
                                        "trial",
                                        "task",
                                        "method",
                                        "instance",
                                        "instance_tuned_on",
                                        "seed",
                                        "success",
                                        "failure",
                                        "failure_detail",
                                        "grasp_along_mm",
                                        "grasp_across_mm",
                                        "grasp_roll_deg",
                                        "grasp_pitch_deg",
                                        "grasp_yaw_deg",
                                        "placement_x_mm",
                                        "placement_y_mm",
                                        "placement_yaw_deg",
                                        "peg_keypoint_error_mm",
                                        "peg_keypoint_error_deg",
                                        "hole_keypoint_error_mm",
                                        "hole_keypoint_error_deg",
                                        "estimate_error_mm",
                                        "estimate_error_deg",
                                        "registration_fitness",
                                        "registration_rmse_mm",
                                        "registration_points",
                                        "final_depth_mm",
                                        "final_lateral_mm",
                                        "peak_force_N",
                                        "peak_penetration_mm",
                                        "penetration_flag",
                                        "free_motion_force_N",
                                        "grasp_settle_mm",
                                        "grasp_settle_deg",
                                        "grasp_slip_mm",
                                        "grasp_slip_deg",
                                        "stood_up",
                                        "sim_time_s",
                                        "coverage",
                                        "contact_profile"};

// Reads one parsed line; the first problem throws.
class LineReader {
 public:
  LineReader(const Json& j, std::string file, int line) : j_(j), file_(std::move(file)), line_(line) {}

  [[noreturn]] void Fail(const std::string& key, const std::string& what) const {
    std::string where = "line " + std::to_string(line_);
    if (!key.empty()) where += ", " + internal::Child("", key);
    throw InputError(file_, where, what);
  }
  const Json& At(const std::string& key) const {
    if (!j_.contains(key)) Fail(key, "missing key \"" + key + "\"");
    return j_.at(key);
  }
  std::string String(const std::string& key) const {
    const Json& v = At(key);
    if (!v.is_string()) Fail(key, "expected a string, got " + internal::Excerpt(v));
    return v.get<std::string>();
  }
  bool Bool(const std::string& key) const {
    const Json& v = At(key);
    if (!v.is_boolean()) Fail(key, "expected true or false, got " + internal::Excerpt(v));
    return v.get<bool>();
  }
  int Integer(const std::string& key) const {
    const Json& v = At(key);
    if (!v.is_number_integer() || (v.is_number_unsigned() && v.get<std::uint64_t>() > 2147483647ULL) ||
        v.get<std::int64_t>() < 0 || v.get<std::int64_t>() > 2147483647LL) {
      Fail(key, "expected a non-negative integer, got " + internal::Excerpt(v));
    }
    return static_cast<int>(v.get<std::int64_t>());
  }
  std::uint64_t Unsigned(const std::string& key) const {
    const Json& v = At(key);
    if (!v.is_number_unsigned())
      Fail(key, "expected an integer in [0, 18446744073709551615], got " + internal::Excerpt(v));
    return v.get<std::uint64_t>();
  }
  // null reads as NaN (what LineWriter writes for non-finite values).
  double Number(const std::string& key, Unit unit) const {
    const Json& v = At(key);
    if (v.is_null()) return std::numeric_limits<double>::quiet_NaN();
    if (!v.is_number()) Fail(key, "expected a number or null, got " + internal::Excerpt(v));
    return internal::ToSi(v.get<double>(), unit);
  }
  // {"wrist": [[6 numbers], …], "keypoint": [[6 numbers], …]} with as many rows in each.
  ContactProfile Profile(const std::string& key) const {
    const Json& v = At(key);
    if (!v.is_object() || v.size() != 2 || !v.contains("wrist") || !v.contains("keypoint"))
      Fail(key, "expected {\"wrist\": [...], \"keypoint\": [...]}, got " + internal::Excerpt(v));
    ContactProfile p;
    for (const char* part : {"wrist", "keypoint"}) {
      const Json& rows = v.at(part);
      auto& out = part[0] == 'w' ? p.wrist : p.keypoint;
      if (!rows.is_array()) Fail(key, std::string("expected an array of rows at \"") + part + "\"");
      for (const Json& row : rows) {
        if (!row.is_array() || row.size() != 6)
          Fail(key, std::string("expected rows of 6 numbers at \"") + part + "\", got " + internal::Excerpt(row));
        Vector6 x;
        for (int c = 0; c < 6; ++c) {
          if (row[c].is_null()) {
            x[c] = std::numeric_limits<double>::quiet_NaN();
          } else if (row[c].is_number()) {
            x[c] = row[c].get<double>();
          } else {
            Fail(key, std::string("expected a number or null in \"") + part + "\", got " + internal::Excerpt(row[c]));
          }
        }
        out.push_back(x);
      }
    }
    if (p.wrist.size() != p.keypoint.size()) Fail(key, "\"wrist\" and \"keypoint\" have different numbers of rows");
    return p;
  }

 private:
  const Json& j_;
  std::string file_;
  int line_;
};

}  // namespace

std::string ToString(Failure failure) {
  for (const auto& f : kFailureNames) {
    if (f.failure == failure) return f.name;
  }
  return "unknown";
}

Failure FailureFromString(const std::string& s) {
  for (const auto& f : kFailureNames) {
    if (s == f.name) return f.failure;
  }
  std::string names;
  for (const auto& f : kFailureNames) names += std::string(names.empty() ? "" : ", ") + f.name;
  throw std::invalid_argument("unknown failure \"" + s + "\"; expected one of: " + names);
}

std::string ToJsonLine(const TrialRecord& r) {
  LineWriter w;
  w.String("id", r.id);
  w.Integer("trial", r.trial);
  w.String("task", r.task);
  w.String("method", r.method);
  w.String("instance", r.instance);
  w.Bool("instance_tuned_on", r.instance_tuned_on);
  w.Unsigned("seed", r.seed);
  w.Bool("success", r.success);
  if (r.failure == Failure::kNone) {
    w.Null("failure");
  } else {
    w.String("failure", ToString(r.failure));
  }
  w.String("failure_detail", r.failure_detail);
  w.Number("grasp_along_mm", r.grasp_perturbation[0], Unit::kMm, kLengthDecimals);
  w.Number("grasp_across_mm", r.grasp_perturbation[1], Unit::kMm, kLengthDecimals);
  w.Number("grasp_roll_deg", r.grasp_perturbation[2], Unit::kDeg, kAngleDecimals);
  w.Number("grasp_pitch_deg", r.grasp_perturbation[3], Unit::kDeg, kAngleDecimals);
  w.Number("grasp_yaw_deg", r.grasp_perturbation[4], Unit::kDeg, kAngleDecimals);
  w.Number("placement_x_mm", r.placement[0], Unit::kMm, kLengthDecimals);
  w.Number("placement_y_mm", r.placement[1], Unit::kMm, kLengthDecimals);
  w.Number("placement_yaw_deg", r.placement[2], Unit::kDeg, kAngleDecimals);
  w.Number("peg_keypoint_error_mm", r.peg_keypoint_error_m, Unit::kMm, kLengthDecimals);
  w.Number("peg_keypoint_error_deg", r.peg_keypoint_error_rad, Unit::kDeg, kAngleDecimals);
  w.Number("hole_keypoint_error_mm", r.hole_keypoint_error_m, Unit::kMm, kLengthDecimals);
  w.Number("hole_keypoint_error_deg", r.hole_keypoint_error_rad, Unit::kDeg, kAngleDecimals);
  w.Number("estimate_error_mm", r.estimate_error_m, Unit::kMm, kLengthDecimals);
  w.Number("estimate_error_deg", r.estimate_error_rad, Unit::kDeg, kAngleDecimals);
  w.Number("registration_fitness", r.registration_fitness, Unit::kSi, 4);
  w.Number("registration_rmse_mm", r.registration_rmse_m, Unit::kMm, kLengthDecimals);
  w.Integer("registration_points", r.registration_points);
  w.Number("final_depth_mm", r.final_depth_m, Unit::kMm, kLengthDecimals);
  w.Number("final_lateral_mm", r.final_lateral_m, Unit::kMm, kLengthDecimals);
  w.Number("peak_force_N", r.peak_force_N, Unit::kSi, kForceDecimals);
  w.Number("peak_penetration_mm", r.peak_penetration_m, Unit::kMm, kLengthDecimals);
  w.Bool("penetration_flag", r.penetration_flag);
  if (r.free_motion_force_N) w.Number("free_motion_force_N", *r.free_motion_force_N, Unit::kSi, kForceDecimals);
  if (r.grasp_settle_m) w.Number("grasp_settle_mm", *r.grasp_settle_m, Unit::kMm, kLengthDecimals);
  if (r.grasp_settle_rad) w.Number("grasp_settle_deg", *r.grasp_settle_rad, Unit::kDeg, kAngleDecimals);
  if (r.grasp_slip_m) w.Number("grasp_slip_mm", *r.grasp_slip_m, Unit::kMm, kLengthDecimals);
  if (r.grasp_slip_rad) w.Number("grasp_slip_deg", *r.grasp_slip_rad, Unit::kDeg, kAngleDecimals);
  if (r.stood_up) w.Bool("stood_up", *r.stood_up);
  w.Number("sim_time_s", r.sim_time_s, Unit::kSi, kTimeDecimals);
  if (r.coverage) w.Number("coverage", *r.coverage, Unit::kSi, 4);
  if (!r.contact_profile.wrist.empty()) {
    LineWriter p;
    p.Rows("wrist", r.contact_profile.wrist, kProfileDecimals);
    p.Rows("keypoint", r.contact_profile.keypoint, kProfileDecimals);
    w.Object("contact_profile", p);
  }
  return w.Finish();
}

TrialRecord FromJsonLine(const std::string& line, const std::string& file, int line_number) {
  const std::string where = "line " + std::to_string(line_number);
  Json j;
  try {
    j = Json::parse(line);
  } catch (const Json::exception& e) {  // parse_error, and out_of_range for a number beyond double (1e400)
    std::string what = e.what();
    const auto bracket = what.find("] ");
    if (what.rfind("[json.exception", 0) == 0 && bracket != std::string::npos) what = what.substr(bracket + 2);
    throw InputError(file, where, "malformed trial record: " + what);
  }
  try {
    RejectDuplicateKeys(line, file);
  } catch (const InputError& e) {  // the pointer inside the record, after its line
    throw InputError(file, where + ", " + e.where(), "malformed trial record: " + e.detail());
  }
  if (!j.is_object())
    throw InputError(file, where, "expected a trial record (a JSON object), got " + internal::Excerpt(j));
  const LineReader in(j, file, line_number);
  for (auto it = j.begin(); it != j.end(); ++it) {
    bool known = false;
    for (const auto& k : kKeys) known = known || k == it.key();
    if (!known) in.Fail(it.key(), "unknown key \"" + it.key() + "\" in a trial record");
  }
  TrialRecord r;
  r.id = in.String("id");
  r.trial = in.Integer("trial");
  r.task = in.String("task");
  r.method = in.String("method");
  r.instance = in.String("instance");
  r.instance_tuned_on = in.Bool("instance_tuned_on");
  r.seed = in.Unsigned("seed");
  r.success = in.Bool("success");
  const Json& failure = in.At("failure");
  if (failure.is_null()) {
    r.failure = Failure::kNone;
  } else if (failure.is_string() && failure.get<std::string>() != "none") {
    try {
      r.failure = FailureFromString(failure.get<std::string>());
    } catch (const std::invalid_argument& e) {
      in.Fail("failure", e.what());
    }
  } else {
    in.Fail("failure", "expected a failure name or null, got " + internal::Excerpt(failure));
  }
  if (r.success != (r.failure == Failure::kNone)) {
    in.Fail("failure",
            r.success ? "expected null for a successful trial" : "expected a failure name for a failed trial");
  }
  r.failure_detail = in.String("failure_detail");
  // Each read before any goes into a vector: a missing field throws, and an Eigen comma
  // initializer left unfinished by an exception asserts (found by fuzz/trials_fuzz.cc).
  const double along = in.Number("grasp_along_mm", Unit::kMm), across = in.Number("grasp_across_mm", Unit::kMm);
  const double roll = in.Number("grasp_roll_deg", Unit::kDeg), pitch = in.Number("grasp_pitch_deg", Unit::kDeg);
  const double yaw = in.Number("grasp_yaw_deg", Unit::kDeg);
  r.grasp_perturbation << along, across, roll, pitch, yaw, 0.0;
  const double x = in.Number("placement_x_mm", Unit::kMm), y = in.Number("placement_y_mm", Unit::kMm);
  const double placement_yaw = in.Number("placement_yaw_deg", Unit::kDeg);
  r.placement << x, y, placement_yaw;
  r.peg_keypoint_error_m = in.Number("peg_keypoint_error_mm", Unit::kMm);
  r.peg_keypoint_error_rad = in.Number("peg_keypoint_error_deg", Unit::kDeg);
  r.hole_keypoint_error_m = in.Number("hole_keypoint_error_mm", Unit::kMm);
  r.hole_keypoint_error_rad = in.Number("hole_keypoint_error_deg", Unit::kDeg);
  // Written since the pose baseline; older files read with the detection as the estimate.
  r.estimate_error_m = j.contains("estimate_error_mm") ? in.Number("estimate_error_mm", Unit::kMm) : r.peg_keypoint_error_m;
  r.estimate_error_rad =
      j.contains("estimate_error_deg") ? in.Number("estimate_error_deg", Unit::kDeg) : r.peg_keypoint_error_rad;
  if (j.contains("registration_fitness")) r.registration_fitness = in.Number("registration_fitness", Unit::kSi);
  if (j.contains("registration_rmse_mm")) r.registration_rmse_m = in.Number("registration_rmse_mm", Unit::kMm);
  if (j.contains("registration_points")) r.registration_points = in.Integer("registration_points");
  r.final_depth_m = in.Number("final_depth_mm", Unit::kMm);
  r.final_lateral_m = in.Number("final_lateral_mm", Unit::kMm);
  r.peak_force_N = in.Number("peak_force_N", Unit::kSi);
  r.peak_penetration_m = in.Number("peak_penetration_mm", Unit::kMm);
  r.penetration_flag = in.Bool("penetration_flag");
  // Written for grasps held by the fingers only.
  if (j.contains("grasp_settle_mm")) r.grasp_settle_m = in.Number("grasp_settle_mm", Unit::kMm);
  if (j.contains("grasp_settle_deg")) r.grasp_settle_rad = in.Number("grasp_settle_deg", Unit::kDeg);
  if (j.contains("free_motion_force_N")) r.free_motion_force_N = in.Number("free_motion_force_N", Unit::kSi);
  if (j.contains("grasp_slip_mm")) r.grasp_slip_m = in.Number("grasp_slip_mm", Unit::kMm);
  if (j.contains("grasp_slip_deg")) r.grasp_slip_rad = in.Number("grasp_slip_deg", Unit::kDeg);
  if (j.contains("stood_up")) r.stood_up = in.Bool("stood_up");  // (a pick with lying_pick "regrasp" only)
  r.sim_time_s = in.Number("sim_time_s", Unit::kSi);
  if (j.contains("coverage")) r.coverage = in.Number("coverage", Unit::kSi);
  if (j.contains("contact_profile")) r.contact_profile = in.Profile("contact_profile");
  return r;
}

}  // namespace kpam2::experiment
