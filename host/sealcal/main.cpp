// sealcal: the set-up a user does once (docs/vision.md): `sealcal mat`, `sealcal board`,
// `sealcal camera`, `sealcal check`, `sealcal teach`.
#include <cstdio>
#include <exception>

#include <CLI/CLI.hpp>

#include "commands.h"

int main(int argc, char** argv) {
  using namespace autoseal::sealcal;
  CLI::App app{"sealcal: print the field mat, calibrate the camera, tie the mat to the machine"};
  app.require_subcommand(1);
  Command run;
  const AddCommand commands[] = {
      // Each subcommand's add function, one per file.
      add_mat_command, add_board_command,
      add_camera_command, add_check_command,
      add_teach_command,
  };
  for (const AddCommand add : commands) {
    if (add != nullptr) add(app, run);
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? kOk : kUsage;
  }
  try {
    return run ? run() : kUsage;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sealcal: internal error: %s\n", e.what());
    return kInternal;
  }
}
