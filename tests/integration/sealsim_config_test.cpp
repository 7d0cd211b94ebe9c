// sealsim's --config and --help as a user meets them, through the real binary: every controller
// parameter of the one list (controller_config.h) refused out of range with file:line, its name,
// the value and the range, exit 2; --help lists every controller key with its range.
#include <sys/wait.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "autoseal/sim/sim_config.h"

#ifndef SEALSIM_PATH
#error "SEALSIM_PATH must name the sealsim binary"
#endif

namespace {

struct SealsimRun {
  int exit_code;
  std::string output;  // stdout and stderr
};

SealsimRun run_sealsim(const std::string& args) {
  const std::string command = std::string(SEALSIM_PATH) + " " + args + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  SealsimRun run{-1, {}};
  if (pipe == nullptr) return run;
  char buffer[4096];
  size_t n = 0;
  while ((n = fread(buffer, 1, sizeof buffer, pipe)) > 0) run.output.append(buffer, n);
  const int status = pclose(pipe);
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return run;
}

std::string number(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

TEST(SealsimConfig, EveryControllerParameterOutOfRangeIsRefusedWithItsNameValueAndRange) {
  const std::string path = ::testing::TempDir() + "sealsim_config_test.conf";
  for (const autoseal::sim::ControllerParam& p : autoseal::sim::controller_params()) {
    const std::string key = std::string("controller.") + p.name;
    for (double bad : {p.min - 1, p.max + 1}) {
      {
        std::ofstream out(path);
        out << "motor.supply_v = 12\n" << key << " = " << number(bad) << "\n";
      }
      const SealsimRun run = run_sealsim("--config " + path);
      EXPECT_EQ(run.exit_code, 2) << key << " = " << bad << "\n" << run.output;
      EXPECT_NE(run.output.find(path + ":2: `" + key + "` = " + number(bad) +
                                " is out of range: whole number " + number(p.min) + " .. " +
                                number(p.max)),
                std::string::npos)
          << run.output;
    }
  }
}

TEST(SealsimConfig, ZeroLeadIsRefusedBeforeAnythingRuns) {
  const std::string path = ::testing::TempDir() + "sealsim_lead.conf";
  {
    std::ofstream out(path);
    out << "controller.lead_um = 0\n";
  }
  const SealsimRun run = run_sealsim("--config " + path);
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.output.find("`controller.lead_um` = 0 is out of range: whole number 100 .. 65535"),
            std::string::npos)
      << run.output;
  EXPECT_EQ(run.output.find("sealsim stats"), std::string::npos) << "it must not have run";
}

TEST(SealsimConfig, HelpListsEveryControllerKeyWithItsRange) {
  const SealsimRun run = run_sealsim("--help");
  EXPECT_EQ(run.exit_code, 0);
  for (const autoseal::sim::ControllerParam& p : autoseal::sim::controller_params()) {
    EXPECT_NE(run.output.find(std::string("controller.") + p.name + "  " + number(p.min) + " .. " +
                              number(p.max)),
              std::string::npos)
        << p.name << "\n" << run.output;
  }
}

}  // namespace
