// The task registry: the built-in tasks, one line each (their factories are declared in their
// folders' task headers), and those registered at run time.
#include "tasks/registry.h"

#include <mutex>
#include <stdexcept>

#include "tasks/insertion/task_def.h"
#include "tasks/lego/task_def.h"
#include "tasks/wiping/task_def.h"

namespace kpam2::experiment {
namespace {

struct Registry {
  std::mutex mutex;
  std::vector<std::unique_ptr<const Task>> tasks;
};

Registry& TheRegistry() {
  static Registry* r = [] {
    auto* reg = new Registry;  // never destroyed: tasks may be used by threads until exit
    reg->tasks.push_back(MakePegHoleTask());
    reg->tasks.push_back(MakeUsbPortTask());
    reg->tasks.push_back(MakeLegoBlockTask());
    reg->tasks.push_back(MakeWipingTask());
    return reg;
  }();
  return *r;
}

}  // namespace

const Task* FindTaskOrNull(const std::string& id) {
  Registry& r = TheRegistry();
  std::lock_guard<std::mutex> lock(r.mutex);
  for (const auto& t : r.tasks) {
    if (t->id() == id) return t.get();
  }
  return nullptr;
}

const Task& FindTask(const std::string& id) {
  const Task* t = FindTaskOrNull(id);
  if (!t) throw std::invalid_argument("unknown task \"" + id + "\"");
  return *t;
}

std::vector<const Task*> AllTasks() {
  Registry& r = TheRegistry();
  std::lock_guard<std::mutex> lock(r.mutex);
  std::vector<const Task*> all;
  for (const auto& t : r.tasks) all.push_back(t.get());
  return all;
}

TaskFormats AllTaskFormats() {
  TaskFormats f;
  for (const Task* t : AllTasks()) f.all.push_back(t);
  return f;
}

void RegisterTask(std::unique_ptr<const Task> task) {
  if (!task) throw std::invalid_argument("RegisterTask: no task");
  if (FindTaskOrNull(task->id())) throw std::invalid_argument("a task \"" + task->id() + "\" is registered already");
  Registry& r = TheRegistry();
  std::lock_guard<std::mutex> lock(r.mutex);
  r.tasks.push_back(std::move(task));
}

std::string CatalogDir(const std::string& task) { return FindTask(task).catalog_dir(); }

// Declared in scenario/scenario.h: the scenario format with the registry's tasks.
Scenario LoadScenario(const std::string& path, const std::string& objects_dir) {
  return LoadScenarioWith(path, objects_dir, AllTaskFormats());
}

Scenario LoadScenarioJson(const nlohmann::json& root, const std::string& path, const std::string& objects_dir) {
  return LoadScenarioJsonWith(root, path, objects_dir, AllTaskFormats());
}

}  // namespace kpam2::experiment
