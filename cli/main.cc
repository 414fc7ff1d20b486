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
  } catch (const kpam2::InputError& e) {
    std::fprintf(stderr, "kpam2: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "kpam2: failed: %s\n", e.what());
    return 1;
  }
  return 0;
}
