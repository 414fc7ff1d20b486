// A parameter sweep's records on disk (param_sweep.h runs it): its manifest DIR/sweep.json — the
// base scenario, the varied keys, the points and each point's scenario hash — and the summary
// over the points' trials, DIR/sweep.csv and DIR/sweep.md. Both are pure functions of the
// manifest and the points' trials.jsonl, so they are byte-identical for a sweep run at once,
// interrupted and resumed, or sharded and merged.
#pragma once

#include <string>
#include <vector>

#include "run/sweep.h"

namespace kpam2::experiment {

// One varied key: a JSON pointer (RFC 6901) into the resolved scenario and its values, as given
// on the command line. A value is JSON ("0.1", "[-1, 1]", "{…}", "\"oracle\""), a bare word taken
// as a string ("oracle"), or a scale factor "xF" (F ≥ 0) of the scenario's own value there.
struct SweepAxis {
  std::string pointer;
  std::vector<std::string> values;
};

// kGrid: every combination of the axes' values; kZip: the i-th value of every axis (equal counts).
enum class SweepMode { kGrid, kZip };
std::string ToString(SweepMode mode);  // "grid", "zip"

// What DIR/sweep.json records.
struct SweepManifest {
  std::string scenario;       // the base scenario file, relative to the sweep directory
  std::string scenario_name;  // the base scenario's name
  std::string scenario_hash;  // ScenarioHash of the base
  SweepMode mode = SweepMode::kGrid;
  std::vector<SweepAxis> axes;
  Shard shard;  // the slice each point ran (whole: none)
  struct Point {
    std::string name;                 // DIR/points/<name>
    std::vector<std::string> values;  // one per axis, as given
    std::string scenario_hash;        // ScenarioHash of the point's scenario
  };
  std::vector<Point> points;
};

// sweep.json's text (with the kpam2 version and git revision). Reading it back gives `manifest`.
std::string SweepManifestText(const SweepManifest& manifest);
// Reads DIR/sweep.json. Throws InputError naming the file (and the key) when it is missing or bad.
SweepManifest ReadSweepManifest(const std::string& dir);
// The same sweep: base hash, mode, axes and points (names, values, hashes); the shard may differ.
bool SameSweep(const SweepManifest& a, const SweepManifest& b);

// From DIR/sweep.json and every DIR/points/<point>/trials.jsonl: one row per point and method (in
// the point's scenario order), failures, trials, the failure rate and its 95 % Wilson interval.
// CSV: point, method, failures, trials, rate, wilson_lo, wilson_hi, then one column per axis
// headed by its pointer with the value as given. Markdown: the same with the failure reasons.
// Throws InputError for a missing or malformed trials.jsonl (naming the file and line).
struct SweepSummary {
  std::string csv;
  std::string markdown;
};
SweepSummary CalcSweepSummary(const std::string& dir);

// Writes DIR/sweep.csv and DIR/sweep.md (atomically) and returns them.
SweepSummary WriteSweepSummary(const std::string& dir);

// Deletes DIR/sweep.csv and DIR/sweep.md (a sweep that is not finished has no summary).
void RemoveSweepSummary(const std::string& dir);

}  // namespace kpam2::experiment
