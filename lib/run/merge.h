// Merging result directories (the shards of one scenario, see sweep.h) into one result directory
// equal to that of a single run: trials.jsonl in canonical trial order, the resolved scenario
// without the shard, timing.jsonl, the tables, renders and objects.
#pragma once

#include <string>
#include <vector>

#include "results/trial_record.h"

namespace kpam2::experiment {

struct MergeOptions {
  std::vector<std::string> dirs;  // result directories (shards), in any order
  std::string out_dir;            // created; must not be one of `dirs`
  bool allow_partial = false;     // accept missing trials (and drop torn last lines)
  bool overwrite = false;         // replace the results already in out_dir
  bool check_only = false;        // make every check (and throw as a merge would), write nothing
};

struct MergeResult {
  std::vector<TrialRecord> records;  // canonical order, as written to out_dir/trials.jsonl
  int expected = 0;                  // trials of the scenario
  std::vector<std::string> missing;  // ids found in no directory (only with allow_partial)
};

// Merges. Throws InputError (nothing written) for: a directory that is not a result directory,
// directories of different scenarios (their recorded ScenarioHash differs), a trial found in two
// directories, a trial not in the scenario, missing trials unless allow_partial, an output
// directory among the inputs, or one already holding trials.jsonl unless overwrite.
MergeResult MergeResultDirs(const MergeOptions& options);

}  // namespace kpam2::experiment
