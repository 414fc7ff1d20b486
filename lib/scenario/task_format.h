// What the scenario format needs of a task: its id, where its instances come from, the blocks it
// owns and the checks that only it can make. A task (tasks/task.h) implements this; the format
// library (kpam2_scenario) never names a task, it asks the TaskFormats it is given.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "scenario/json_fields.h"
#include "scenario/scenario.h"

namespace kpam2::experiment {

class TaskFormat {
 public:
  virtual ~TaskFormat() = default;

  // The id in the scenario's "task" and in the records, e.g. the insertion task's.
  virtual std::string id() const = 0;
  // The catalog directory under objects/ that the instances' "catalog" names come from.
  virtual std::string catalog_dir() const = 0;
  // Reads (and so checks) the catalog entry `name` of catalog_dir(); throws on an invalid entry.
  virtual void LoadCatalogEntry(const std::string& objects_dir, const std::string& name) const = 0;
  // Non-empty: the task takes catalog instances only, and this says so (the message of an inline
  // or mesh instance, reported at its "params" or "mesh").
  virtual std::string catalog_only_rule() const { return ""; }
  // The task's objects may rest on their side (start.faces "lying").
  virtual bool objects_can_lie() const { return false; }

  // The top-level keys the task owns (its blocks), accepted in any scenario; the task reads them.
  virtual std::vector<std::string> block_keys() const { return {}; }
  // Reads the task's blocks from `root` (defaults for absent keys); null when it has none.
  virtual std::shared_ptr<const TaskBlock> ReadBlocks(internal::FieldReader& r, const internal::Json& root) const {
    return nullptr;
  }
  // The parameters of `method`'s built-in agent in this task, name → value (SI), its defaults, in
  // a fixed order; a scenario's method "params" may set any of them. Empty: none.
  virtual std::vector<std::pair<std::string, double>> AgentParams(const std::string& method) const { return {}; }
  // One of block_keys() is in a scenario of another task (`task`): records why that is an error.
  virtual void RejectBlocks(internal::FieldReader& r, const internal::Json& root, const std::string& task) const {}
  // Checks across blocks, once the methods are read (e.g. a template from the task's catalog).
  virtual void CheckScenario(internal::FieldReader& r, const internal::Json& root, const Scenario& s) const {}
  // Builds, in memory, instance `spec` (read without errors, at `ptr`) and its fixture, as the run
  // will, so that what the parser alone cannot judge is reported before anything is written.
  // `hole_clean`, `block_clean`: the scenario's hole block, its task's blocks were read without
  // errors (a fixture from a block with errors is not built).
  virtual void CheckInstance(internal::FieldReader& r, const InstanceSpec& spec, const std::string& ptr,
                             const Scenario& s, const std::string& objects_dir, bool hole_clean,
                             bool block_clean) const = 0;
};

// The tasks a scenario may name, in the order their ids are listed in messages; the first is the
// default of a scenario without "task".
struct TaskFormats {
  std::vector<const TaskFormat*> all;
  const TaskFormat* Find(const std::string& id) const {
    for (const TaskFormat* t : all) {
      if (t->id() == id) return t;
    }
    return nullptr;
  }
};

// LoadScenario (scenario.h) with the tasks given explicitly.
Scenario LoadScenarioWith(const std::string& path, const std::string& objects_dir, const TaskFormats& tasks);
// The same for a scenario already parsed (LoadScenarioJson in scenario.h).
Scenario LoadScenarioJsonWith(const internal::Json& root, const std::string& path, const std::string& objects_dir,
                              const TaskFormats& tasks);

}  // namespace kpam2::experiment
