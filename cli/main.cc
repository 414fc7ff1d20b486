// kpam2 command-line entry point: subcommands are thin wrappers over lib/.
#include <cstdio>
#include <iostream>

#include <CLI/CLI.hpp>

#include "cli/commands.h"
#include "common/error.h"
#include "common/version.h"

int main(int argc, char** argv) {
  CLI::App app{"kpam2 — kPAM 2.0 keypoint feedback-control experiments in Bullet"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("kpam2 ") + kpam2::Version() + " (git " + kpam2::GitRevision() + ")");

  kpam2::cli::DemoOptions demo;
  CLI::App* demo_cmd = app.add_subcommand("demo", "Platform demo: arm, grasped peg, F/T at the keypoint, control, a render");
  demo_cmd->add_option("--urdf", demo.urdf, "Robot URDF")->capture_default_str();
  demo_cmd->add_option("--out", demo.out_dir, "Directory for the demo render (created)")->capture_default_str();

  kpam2::cli::RunOptions run;
  CLI::App* run_cmd = app.add_subcommand("run", "Run a scenario: every method on the same draws; trials, tables, renders");
  run_cmd->add_option("scenario", run.scenario, "Scenario JSON")->required();
  run_cmd->add_option("--out", run.out_dir, "Output directory (default results/<scenario name>)");
  run_cmd->add_flag("--quiet", run.quiet, "No progress lines");
  run_cmd->add_option("-j,--jobs", run.threads, "Trials in parallel (results identical to -j 1)")->check(CLI::Range(1, 256));

  std::string validate_path;
  CLI::App* validate_cmd = app.add_subcommand("validate", "Check a scenario without running it");
  validate_cmd->add_option("scenario", validate_path, "Scenario JSON")->required();

  std::vector<std::string> table_dirs;
  CLI::App* table_cmd = app.add_subcommand("table", "Rebuild the tables from one or more result directories");
  table_cmd->add_option("dirs", table_dirs, "Directories holding trials.jsonl")->required();

  std::string urdf;
  CLI::App* robot_cmd = app.add_subcommand("robot", "Load a robot URDF, check it and print its joints");
  robot_cmd->add_option("urdf", urdf, "URDF file")->required();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  try {
    if (*demo_cmd) return kpam2::cli::RunDemo(demo);
    if (*robot_cmd) return kpam2::cli::RunRobotInfo(urdf);
    if (*run_cmd) return kpam2::cli::RunRun(run);
    if (*validate_cmd) return kpam2::cli::RunValidate(validate_path);
    if (*table_cmd) return kpam2::cli::RunTable(table_dirs);
  } catch (const kpam2::InputError& e) {
    std::fprintf(stderr, "kpam2: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "kpam2: failed: %s\n", e.what());
    return 1;
  }
  return 0;
}
