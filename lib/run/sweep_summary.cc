#include "run/sweep_summary.h"

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "common/error.h"
#include "common/version.h"
#include "report/tables.h"
#include "scenario/json_fields.h"

namespace kpam2::experiment {
namespace {

namespace fs = std::filesystem;
using internal::FormatFixed;
using OrderedJson = nlohmann::ordered_json;

std::string CsvField(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

std::string MarkdownField(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '|') out += '\\';
    out += c == '\n' ? ' ' : c;
  }
  return out;
}

std::string Percent(double fraction) { return FormatFixed(100.0 * fraction, 1); }

std::vector<std::string> StringList(const nlohmann::json& j, const std::string& file, const std::string& where) {
  if (!j.is_array()) throw InputError(file, where, "expected an array of strings");
  std::vector<std::string> out;
  for (const auto& v : j) {
    if (!v.is_string()) throw InputError(file, where, "expected an array of strings");
    out.push_back(v.get<std::string>());
  }
  return out;
}

// The tallies of one point, by method, in the order of the point's scenario.
std::vector<std::pair<std::string, Tally>> PointTallies(const std::string& point_dir) {
  const ResultDirInfo info = InspectResultDir(point_dir);
  if (!info.has_scenario) {
    throw InputError(point_dir, "", "not a run directory of the sweep (no scenario.resolved.json): the point has not "
                                    "run; resume the sweep");
  }
  std::vector<std::pair<std::string, Tally>> out;
  std::map<std::string, size_t> index;
  for (const MethodSpec& m : info.methods) {
    index[m.name] = out.size();
    out.push_back({m.name, Tally{}});
  }
  for (const TrialRecord& r : ReadTrials({point_dir})) {
    auto it = index.find(r.method);
    if (it == index.end()) {
      it = index.emplace(r.method, out.size()).first;
      out.push_back({r.method, Tally{}});
    }
    Tally& t = out[it->second].second;
    ++t.trials;
    if (!r.success) {
      ++t.failures;
      if (r.failure != Failure::kNone) ++t.reasons[r.failure];
    }
  }
  return out;
}

}  // namespace

std::string ToString(SweepMode mode) { return mode == SweepMode::kZip ? "zip" : "grid"; }

std::string SweepManifestText(const SweepManifest& m) {
  OrderedJson j;
  j["scenario"] = m.scenario;
  j["scenario_name"] = m.scenario_name;
  j["scenario_hash"] = m.scenario_hash;
  j["mode"] = ToString(m.mode);
  j["vary"] = OrderedJson::array();
  for (const SweepAxis& a : m.axes) j["vary"].push_back({{"pointer", a.pointer}, {"values", a.values}});
  if (!m.shard.whole()) j["shard"] = m.shard.ToString();
  j["points"] = OrderedJson::array();
  for (const auto& p : m.points)
    j["points"].push_back({{"name", p.name}, {"values", p.values}, {"scenario_hash", p.scenario_hash}});
  j["kpam2"] = {{"version", Version()}, {"git_revision", GitRevision()}};
  return j.dump(2) + "\n";
}

SweepManifest ReadSweepManifest(const std::string& dir) {
  const std::string path = dir + "/sweep.json";
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "", "cannot open the sweep's manifest (not a kpam2 sweep directory?)");
  std::stringstream text;
  text << in.rdbuf();
  const nlohmann::json j = nlohmann::json::parse(text.str(), nullptr, false);
  if (!j.is_object()) throw InputError(path, "", "not a sweep manifest (not a JSON object)");
  SweepManifest m;
  try {
    m.scenario = j.at("scenario").get<std::string>();
    m.scenario_name = j.at("scenario_name").get<std::string>();
    m.scenario_hash = j.at("scenario_hash").get<std::string>();
    const std::string mode = j.at("mode").get<std::string>();
    if (mode != "grid" && mode != "zip") throw InputError(path, "/mode", "expected \"grid\" or \"zip\"");
    m.mode = mode == "zip" ? SweepMode::kZip : SweepMode::kGrid;
    for (size_t i = 0; i < j.at("vary").size(); ++i) {
      const auto& a = j["vary"][i];
      m.axes.push_back({a.at("pointer").get<std::string>(),
                        StringList(a.at("values"), path, "/vary/" + std::to_string(i) + "/values")});
    }
    if (j.contains("shard")) m.shard = ParseShard(j["shard"].get<std::string>(), path + ": /shard");
    for (size_t i = 0; i < j.at("points").size(); ++i) {
      const auto& p = j["points"][i];
      m.points.push_back({p.at("name").get<std::string>(),
                          StringList(p.at("values"), path, "/points/" + std::to_string(i) + "/values"),
                          p.at("scenario_hash").get<std::string>()});
      if (m.points.back().values.size() != m.axes.size())
        throw InputError(path, "/points/" + std::to_string(i) + "/values", "expected one value per varied key");
    }
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path, "", std::string("not a sweep manifest: ") + e.what());
  }
  return m;
}

bool SameSweep(const SweepManifest& a, const SweepManifest& b) {
  if (a.scenario_hash != b.scenario_hash || a.mode != b.mode || a.axes.size() != b.axes.size() ||
      a.points.size() != b.points.size()) {
    return false;
  }
  for (size_t i = 0; i < a.axes.size(); ++i)
    if (a.axes[i].pointer != b.axes[i].pointer || a.axes[i].values != b.axes[i].values) return false;
  for (size_t i = 0; i < a.points.size(); ++i) {
    const auto &p = a.points[i], &q = b.points[i];
    if (p.name != q.name || p.values != q.values || p.scenario_hash != q.scenario_hash) return false;
  }
  return true;
}

SweepSummary CalcSweepSummary(const std::string& dir) {
  const SweepManifest m = ReadSweepManifest(dir);
  SweepSummary s;
  s.csv = "point,method,failures,trials,rate,wilson_lo,wilson_hi";
  for (const SweepAxis& a : m.axes) s.csv += "," + CsvField(a.pointer);
  s.csv += "\n";

  std::string what;
  for (size_t i = 0; i < m.axes.size(); ++i)
    what += (i ? (m.mode == SweepMode::kZip ? " zipped with " : " × ") : "") + std::string("`") + m.axes[i].pointer +
            "` (" + std::to_string(m.axes[i].values.size()) + " values)";
  std::string rows;
  int trials = 0;
  for (const auto& p : m.points) {
    for (const auto& [method, t] : PointTallies(dir + "/points/" + p.name)) {
      const RateInterval w = t.wilson();
      s.csv += CsvField(p.name) + "," + CsvField(method) + "," + std::to_string(t.failures) + "," +
               std::to_string(t.trials) + "," + FormatFixed(t.rate(), 6) + "," + FormatFixed(w.lo, 6) + "," +
               FormatFixed(w.hi, 6);
      rows += "| " + MarkdownField(p.name) + " |";
      for (const std::string& v : p.values) {
        s.csv += "," + CsvField(v);
        rows += " " + MarkdownField(v) + " |";
      }
      s.csv += "\n";
      const std::string reasons = FormatReasons(t);
      rows += " " + MarkdownField(MethodDisplayName(method)) + " | " +
              (t.trials == 0 ? std::string("—") : FormatCell(t.failures, t.trials)) + " | " +
              (t.trials == 0 ? std::string("—") : Percent(w.lo) + "–" + Percent(w.hi) + " %") + " | " +
              (reasons.empty() ? std::string("—") : MarkdownField(reasons)) + " |\n";
      trials += t.trials;
    }
  }
  s.markdown = "## Sweep of " + m.scenario_name + ": " + ToString(m.mode) + " over " + what + "\n\n";
  s.markdown += std::to_string(m.points.size()) + " points, " + std::to_string(trials) + " trials" +
                (m.shard.whole() ? std::string("") : " (shard " + m.shard.ToString() + " only)") +
                ". Each point is a run directory under points/; the same draws at every point. In the interval "
                "column: the 95 % Wilson score interval of the failure rate.\n\n";
  s.markdown += "| point |";
  for (const SweepAxis& a : m.axes) s.markdown += " " + MarkdownField(a.pointer) + " |";
  s.markdown += " method | failures | 95 % interval | reasons |\n|---|";
  for (size_t i = 0; i < m.axes.size(); ++i) s.markdown += "---|";
  s.markdown += "---|---|---|---|\n" + rows;
  return s;
}

SweepSummary WriteSweepSummary(const std::string& dir) {
  SweepSummary s = CalcSweepSummary(dir);
  WriteFileAtomically(dir + "/sweep.csv", s.csv);
  WriteFileAtomically(dir + "/sweep.md", s.markdown);
  return s;
}

void RemoveSweepSummary(const std::string& dir) {
  fs::remove(dir + "/sweep.csv");
  fs::remove(dir + "/sweep.md");
}

}  // namespace kpam2::experiment
