#include "report/wrench_spread.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>

#include "report/tables.h"

namespace kpam2::experiment {
namespace {

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// σ of a set of 3-vectors: the square root of the trace of their covariance (population).
double Spread(const std::vector<Vector3>& v) {
  Vector3 mean = Vector3::Zero();
  for (const auto& x : v) mean += x;
  mean /= static_cast<double>(v.size());
  double ss = 0;
  for (const auto& x : v) ss += (x - mean).squaredNorm();
  return std::sqrt(ss / static_cast<double>(v.size()));
}

double Rms(const std::vector<Vector3>& v) {
  double ss = 0;
  for (const auto& x : v) ss += x.squaredNorm();
  return std::sqrt(ss / static_cast<double>(v.size()));
}

WrenchSpread CalcCell(const std::string& task, const std::string& method, const std::vector<const ContactProfile*>& p) {
  WrenchSpread w;
  w.task = task;
  w.method = method;
  w.trials = static_cast<int>(p.size());
  std::vector<double> fig[4], abs[4];  // wrist force, keypoint force, wrist torque, keypoint torque
  for (int k = 0; k < kContactProfileSamples; ++k) {
    std::vector<Vector3> sf, kf, st, kt;
    for (const ContactProfile* c : p) {
      if (static_cast<int>(c->wrist.size()) <= k) continue;
      st.push_back(Angular(c->wrist[k]));
      sf.push_back(Linear(c->wrist[k]));
      kt.push_back(Angular(c->keypoint[k]));
      kf.push_back(Linear(c->keypoint[k]));
    }
    if (static_cast<int>(sf.size()) < kMinSpreadTrials) continue;
    ++w.samples;
    const double M[2] = {Rms(sf), Rms(st)};
    const double s[4] = {Spread(sf), Spread(kf), Spread(st), Spread(kt)};
    for (int i = 0; i < 4; ++i) {
      abs[i].push_back(s[i]);
      // A wrist reading that did not change at all (M = 0): the figure is 0 if neither spread,
      // and the sample time does not count for this quantity otherwise.
      const double m = M[i / 2];
      if (m > 0) {
        fig[i].push_back(s[i] / m);
      } else if (s[i] == 0) {
        fig[i].push_back(0);
      }
    }
  }
  if (w.samples == 0) return w;
  for (auto& f : fig) {
    if (f.empty()) f.push_back(std::numeric_limits<double>::quiet_NaN());
  }
  w.wrist_force = Median(fig[0]);
  w.keypoint_force = Median(fig[1]);
  w.wrist_torque = Median(fig[2]);
  w.keypoint_torque = Median(fig[3]);
  w.wrist_force_N = Median(abs[0]);
  w.keypoint_force_N = Median(abs[1]);
  w.wrist_torque_Nm = Median(abs[2]);
  w.keypoint_torque_Nm = Median(abs[3]);
  return w;
}

std::string Fixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

// The keypoint's figure against the raw one's: "smaller", "larger", or "alike" within
// kSpreadTolerance of the raw figure.
const char* Compare(double keypoint, double raw) {
  if (keypoint < raw * (1 - kSpreadTolerance)) return "smaller";
  if (keypoint > raw * (1 + kSpreadTolerance)) return "larger";
  return "alike";
}

}  // namespace

std::vector<WrenchSpread> CalcWrenchSpreads(const std::vector<TrialRecord>& records) {
  const ResultTables t = CalcResultTables(records);
  std::map<std::pair<std::string, std::string>, std::vector<const ContactProfile*>> cells;
  for (const TrialRecord& r : records) {
    auto& cell = cells[{r.task, r.method}];
    if (!r.contact_profile.wrist.empty()) cell.push_back(&r.contact_profile);
  }
  std::vector<WrenchSpread> out;
  for (const auto& row : t.tasks) {
    for (const auto& m : t.methods) {
      const auto it = cells.find({row.task, m});
      if (it != cells.end()) out.push_back(CalcCell(row.task, m, it->second));
    }
  }
  return out;
}

std::string FormatWrenchSpreadMarkdown(const std::vector<TrialRecord>& records) {
  const std::vector<WrenchSpread> spreads = CalcWrenchSpreads(records);
  bool any = false;
  for (const auto& w : spreads) any = any || w.trials > 0;
  if (!any) return "";
  std::string s = "\n## Fig. 6: contact wrench spread across instances and grasps\n\n";
  s += "The change of the wrench since first contact, sampled every " + Fixed(kContactProfilePeriod_s, 1) +
       " s for up to " + Fixed(kContactProfilePeriod_s * kContactProfileSamples, 1) +
       " s: its spread across the trials (square root of the covariance's trace), as a fraction of the RMS size of "
       "the raw wrist reading's change, median over the sample times (in brackets the median spread in N or N·m). "
       "Raw: the wrist sensor at S; keypoint: re-expressed at the oriented keypoint, as the agent reads it. The "
       "paper's claim holds where the keypoint's figure is the smaller (\"alike\": within " +
       Fixed(100 * kSpreadTolerance, 0) + " % of the raw figure).\n\n";
  s += "| Task | Method | Trials in contact | Force: raw | Force: keypoint | Torque: raw | Torque: keypoint | At the keypoint "
       "the spread is |\n|---|---|---|---|---|---|---|---|\n";
  for (const auto& w : spreads) {
    s += "| " + MarkdownEscape(TaskDisplayName(w.task)) + " | " + MarkdownEscape(MethodDisplayName(w.method)) + " | " +
         std::to_string(w.trials) + " |";
    if (w.samples == 0) {
      s += " — | — | — | — | — |\n";
      continue;
    }
    s += " " + Fixed(w.wrist_force, 2) + " (" + Fixed(w.wrist_force_N, 2) + " N) | " + Fixed(w.keypoint_force, 2) +
         " (" + Fixed(w.keypoint_force_N, 2) + " N) | " + Fixed(w.wrist_torque, 2) + " (" +
         Fixed(w.wrist_torque_Nm, 3) + " N·m) | " + Fixed(w.keypoint_torque, 2) + " (" +
         Fixed(w.keypoint_torque_Nm, 3) + " N·m) | ";
    s += std::string("torque ") + Compare(w.keypoint_torque, w.wrist_torque) + ", force " +
         Compare(w.keypoint_force, w.wrist_force) + " |\n";
  }
  return s;
}

std::string FormatWrenchSpreadCsv(const std::vector<TrialRecord>& records) {
  std::string s =
      "task,method,trials,samples,force_raw,force_keypoint,torque_raw,torque_keypoint,force_raw_N,force_keypoint_N,"
      "torque_raw_Nm,torque_keypoint_Nm\n";
  for (const auto& w : CalcWrenchSpreads(records)) {
    s += w.task + "," + w.method + "," + std::to_string(w.trials) + "," + std::to_string(w.samples);
    for (double v : {w.wrist_force, w.keypoint_force, w.wrist_torque, w.keypoint_torque, w.wrist_force_N,
                     w.keypoint_force_N, w.wrist_torque_Nm, w.keypoint_torque_Nm}) {
      s += "," + (w.samples > 0 ? Fixed(v, 4) : std::string());
    }
    s += "\n";
  }
  return s;
}

}  // namespace kpam2::experiment
