// The task registry: the only list of task ids (registry.cc). The runner, the scenario format,
// the tables and the CLI find a task here by the scenario's "task"; none of them names one.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "scenario/task_format.h"
#include "tasks/task.h"

namespace kpam2::experiment {

// The task with this id; throws std::invalid_argument for an unknown one (a scenario's task was
// checked when it was loaded).
const Task& FindTask(const std::string& id);
// Null for an unknown id.
const Task* FindTaskOrNull(const std::string& id);
// Every task, in the order their ids are listed (the built-in ones first, then registered ones).
std::vector<const Task*> AllTasks();
// The same as the scenario format sees them (for LoadScenarioWith).
TaskFormats AllTaskFormats();

// Adds a task (e.g. one of a test or of a user's program, before any scenario is loaded). Throws
// std::invalid_argument when its id is taken. The registry keeps it for the process's lifetime.
void RegisterTask(std::unique_ptr<const Task> task);

// The catalog directory under objects/ a task's instances come from ("pegs" for peg_hole).
std::string CatalogDir(const std::string& task);

}  // namespace kpam2::experiment
