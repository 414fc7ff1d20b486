// ReadTrials (declared in tables.h): DIR/trials.jsonl files → records.
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "common/error.h"
#include "report/tables.h"

namespace kpam2::experiment {
namespace {

bool IsBlank(const std::string& s) { return s.find_first_not_of(" \t\r") == std::string::npos; }

void ReadTrialsFile(const std::string& path, std::vector<TrialRecord>* out) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "", "cannot open the trial records (expected DIR/trials.jsonl)");
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  std::map<std::string, int> first_line_of_id;
  size_t begin = 0;
  int line_number = 0;
  while (begin < text.size()) {
    ++line_number;
    const size_t newline = text.find('\n', begin);
    const bool terminated = newline != std::string::npos;
    const std::string line = text.substr(begin, terminated ? newline - begin : std::string::npos);
    begin = terminated ? newline + 1 : text.size();
    if (IsBlank(line)) continue;
    // A last line without its newline that does not parse was cut short by an interrupted write.
    if (!terminated && !nlohmann::json::accept(line)) {
      throw InputError(path, "line " + std::to_string(line_number),
                       "partial last line (no newline at the end and not valid JSON): the run that wrote it was "
                       "probably interrupted; delete the line or re-run the trial");
    }
    TrialRecord r = FromJsonLine(line, path, line_number);
    const auto [it, inserted] = first_line_of_id.emplace(r.id, line_number);
    if (!inserted) {
      throw InputError(path, "line " + std::to_string(line_number),
                       "duplicate trial id \"" + r.id + "\" (first at line " + std::to_string(it->second) + ")");
    }
    out->push_back(std::move(r));
  }
}

}  // namespace

std::vector<TrialRecord> ReadTrials(const std::vector<std::string>& dirs) {
  std::vector<TrialRecord> records;
  for (const auto& dir : dirs) ReadTrialsFile((std::filesystem::path(dir) / "trials.jsonl").string(), &records);
  return records;
}

}  // namespace kpam2::experiment
