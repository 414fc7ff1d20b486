// `kpam2 compare A B`, `kpam2 replay DIR TRIAL_ID`: looking at runs after the fact.
#include <cstdio>
#include <filesystem>

#include "cli/commands.h"
#include "report/compare.h"
#include "report/tables.h"
#include "run/replay.h"
#include "run/sweep.h"

namespace kpam2::cli {

int RunCompare(const CompareOptions& o) {
  const std::string file_a = o.dir_a + "/trials.jsonl", file_b = o.dir_b + "/trials.jsonl";
  const auto a = experiment::ReadTrials({o.dir_a});  // both read and checked before anything is written
  const auto b = experiment::ReadTrials({o.dir_b});
  const auto comparison = experiment::ComparePairedRuns(a, b, file_a, file_b);
  const std::string text = experiment::FormatComparisonMarkdown(comparison, o.dir_a, o.dir_b);
  if (!o.out_file.empty()) {
    const std::filesystem::path parent = std::filesystem::path(o.out_file).parent_path();
    if (!parent.empty()) std::filesystem::create_directories(parent);
    experiment::WriteFileAtomically(o.out_file, text);
  }
  std::printf("%s", text.c_str());
  return 0;
}

int RunReplay(const ReplayOptions& o) {
  experiment::ReplayOptions ro;
  ro.dir = o.dir;
  ro.trial_id = o.trial_id;
  ro.objects_dir = std::string(KPAM2_SOURCE_DIR) + "/objects";
  ro.render = o.render == "none"       ? experiment::RenderMode::kNone
              : o.render == "keyframes" ? experiment::RenderMode::kKeyframes
                                        : experiment::RenderMode::kVideo;
  ro.video_fps = o.fps;
  ro.log = o.log;
  ro.log_every = o.log_every;
  const experiment::ReplayResult r = experiment::ReplayTrial(ro);
  for (const std::string& note : r.notes) std::fprintf(stderr, "kpam2: note: %s\n", note.c_str());
  const experiment::TrialRecord& t = r.record;
  std::printf("replayed %s of %s: instance %s, %s, %.3f s simulated\n", t.id.c_str(), o.dir.c_str(),
              t.instance.c_str(), t.success ? "success" : ("failure: " + experiment::ToString(t.failure)).c_str(),
              t.sim_time_s);
  if (r.identical) {
    std::printf("record: identical to the stored one in %s/trials.jsonl (byte for byte)\n", o.dir.c_str());
  } else {
    std::printf("record: NOT identical to the stored one in %s/trials.jsonl; first difference: %s\n", o.dir.c_str(),
                r.first_difference.c_str());
  }
  std::printf("wrote %s/: trial.jsonl (the new record)", r.out_dir.c_str());
  for (const std::string& f : r.files) {
    std::printf(", %s (%ju bytes)", std::filesystem::path(f).filename().c_str(),
                static_cast<uintmax_t>(std::filesystem::file_size(f)));
  }
  std::printf("\n");
  return r.identical ? 0 : 1;
}

}  // namespace kpam2::cli
