// The controller parameters' one list (AUTOSEAL_CONTROLLER_PARAMS in controller_config.h): every
// parameter goes through sealsim's --config parser (load_sim_config, from a real file), is
// accepted at both ends of its range and refused outside it with file:line, its name, the value
// and the range; the plant keys likewise; docs/architecture.md's table is the list's.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "autoseal/core/controller_config.h"
#include "autoseal/sim/sim_config.h"

#ifndef AUTOSEAL_ARCHITECTURE_DOC
#error "AUTOSEAL_ARCHITECTURE_DOC must name docs/architecture.md"
#endif

namespace autoseal {
namespace {

// A parameter's value in the struct, by name, through the same list (so a field the list lacks
// could not be read here either: the struct is generated from it).
double field_value(const core::ControllerConfig& c, const std::string& name) {
#define AUTOSEAL_FIELD_VALUE(type, field, value, lo, hi, meaning) \
  if (name == #field) return static_cast<double>(c.field);
  AUTOSEAL_CONTROLLER_PARAMS(AUTOSEAL_FIELD_VALUE)
#undef AUTOSEAL_FIELD_VALUE
  ADD_FAILURE() << "no field " << name;
  return -1;
}

std::string number(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

// Writes `text` to a file and loads it with sealsim's parser; the error text, or "" when taken.
std::string load(const std::string& text, sim::SimConfig* config) {
  const std::string path = ::testing::TempDir() + "config_params_test.conf";
  {
    std::ofstream out(path);
    out << "# a comment line first, so the key is on line 2\n" << text << "\n";
  }
  try {
    sim::load_sim_config(path, *config);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(ControllerParams, TheListNamesEveryFieldOnceAndItsDefaultIsInRange) {
  const core::ControllerConfig defaults{};
  size_t n = 0;
  for (const sim::ControllerParam& p : sim::controller_params()) {
    ++n;
    EXPECT_LE(p.min, p.max) << p.name;
    EXPECT_GE(p.default_value, p.min) << p.name;
    EXPECT_LE(p.default_value, p.max) << p.name;
    EXPECT_EQ(field_value(defaults, p.name), p.default_value) << p.name;
  }
  EXPECT_EQ(n, sim::controller_param_names().size());
  EXPECT_TRUE(core::in_range(defaults));
}

TEST(ControllerParams, EachIsAcceptedAtBothEndsAndRefusedOutsideWithNameValueAndRange) {
  for (const sim::ControllerParam& p : sim::controller_params()) {
    const std::string key = std::string("controller.") + p.name;
    for (double ok : {p.min, p.max}) {
      // With one geometry key at an end of its range, the others must keep counts_per_step in
      // 1..65535 and every mm/s speed inside 1..16384 Q8 counts per tick (core::consistent):
      // the first of these geometries that does is the one the value is tried with.
      const bool geometry = key == "controller.lead_um" || key == "controller.counts_per_rev" ||
                            key == "controller.step_um";
      const std::vector<std::string> preambles =
          geometry ? std::vector<std::string>{"controller.counts_per_rev = 1000\ncontroller.step_um = 1000\ncontroller.lead_um = 1000\n",
                                              "controller.step_um = 65535\ncontroller.lead_um = 65535\n",
                                              "controller.counts_per_rev = 4\n"}
                   : std::vector<std::string>{""};
      std::string error = "no geometry tried";
      sim::SimConfig config;
      for (const std::string& preamble : preambles) {
        config = sim::SimConfig{};
        error = load(preamble + key + " = " + number(ok), &config);
        if (error.empty()) break;
      }
      EXPECT_EQ(error, "") << key << " = " << ok;
      EXPECT_EQ(field_value(config.controller, p.name), ok) << key;
      EXPECT_TRUE(core::in_range(config.controller)) << key << " = " << ok;
    }
    for (double bad : {p.min - 1, p.max + 1, p.min + 0.5}) {
      if (bad == p.min + 0.5 && p.min == p.max) continue;
      sim::SimConfig config;
      const core::ControllerConfig before = config.controller;
      const std::string error = load(key + " = " + number(bad), &config);
      EXPECT_NE(error.find(":2: `" + key + "` = " + number(bad) + " is out of range"),
                std::string::npos)
          << key << " = " << bad << ": " << error;
      EXPECT_NE(error.find(number(p.min) + " .. " + number(p.max)), std::string::npos) << error;
      EXPECT_EQ(field_value(config.controller, p.name), field_value(before, p.name)) << key;
    }
  }
}

TEST(ControllerParams, ValuesAboveTheFieldsTypeAndAZeroLeadAreRefused) {
  sim::SimConfig config;
  EXPECT_NE(load("controller.lead_um = 0", &config).find("`controller.lead_um` = 0 is out of range"),
            std::string::npos);
  EXPECT_NE(load("controller.link_timeout_ms = 70000", &config).find("is out of range"),
            std::string::npos);
  EXPECT_EQ(config.controller.link_timeout_ms, core::ControllerConfig{}.link_timeout_ms);
  EXPECT_NE(load("controller.max_codes_ahead = 256", &config).find("is out of range"),
            std::string::npos);
  EXPECT_NE(load("controller.blend = 2", &config).find("0 .. 1"), std::string::npos);
}

TEST(ControllerParams, CountsPerStepOutsideSixteenBitsIsRefusedAtTheLineThatMadeIt) {
  sim::SimConfig config;
  const std::string error =
      load("controller.counts_per_rev = 4\ncontroller.step_um = 1\nmotor.supply_v = 12", &config);
  EXPECT_NE(error.find(":3: counts per step"), std::string::npos) << error;
  EXPECT_NE(error.find("= 0 is out of range: 1 .. 65535"), std::string::npos) << error;
  sim::SimConfig wide;
  EXPECT_NE(load("controller.counts_per_rev = 65535\ncontroller.step_um = 65535\ncontroller.lead_um = 100",
                 &wide)
                .find("is out of range: 1 .. 65535"),
            std::string::npos);
}

TEST(ControllerParams, ASpeedOutsideTheServosClampForTheGeometryIsRefusedNamingIt) {
  sim::SimConfig config;
  // 20 mm/s at 65535 counts per 1 mm: 335 539 Q8 counts per tick, the clamp is 16384.
  std::string error = load(
      "controller.counts_per_rev = 65535\ncontroller.lead_um = 1000\ncontroller.step_um = 1000", &config);
  EXPECT_NE(error.find("controller.travel_speed_mm_s = 20 mm/s is 335539 Q8 counts per tick"),
            std::string::npos)
      << error;
  EXPECT_NE(error.find("out of range 1 .. 16384"), std::string::npos) << error;
  // 2 mm/s at 4 counts per 65.535 mm rounds to 0: the homing feed would never move.
  sim::SimConfig slow;
  error = load("controller.counts_per_rev = 4\ncontroller.lead_um = 65535\ncontroller.step_um = 65535",
               &slow);
  EXPECT_NE(error.find("mm/s is 0 Q8 counts per tick"), std::string::npos) << error;
  EXPECT_FALSE(core::consistent(slow.controller));
}

TEST(PlantParams, ZeroWhereTheModelDividesIsRefusedWithTheRange) {
  for (const char* key : {"motor.stall_current_a", "motor.no_load_rpm", "motor.inductance_h",
                          "motor.gear_ratio", "x.lead_mm", "y.lead_mm", "substep_s",
                          "x.counts_per_rev", "motor.pwm_max"}) {
    sim::SimConfig config;
    const std::string error = load(std::string(key) + " = 0", &config);
    EXPECT_NE(error.find(":2: `" + std::string(key) + "` = 0 is out of range: "), std::string::npos)
        << key << ": " << error;
  }
  sim::SimConfig config;
  EXPECT_NE(load("x.counts_per_rev = 19.5", &config).find("whole number"), std::string::npos);
  EXPECT_EQ(load("motor.no_load_rpm = 200\nx.start_mm = -20", &config), "");
  EXPECT_EQ(config.plant.motor.no_load_rpm, 200);
  EXPECT_EQ(config.plant.x.start_mm, -20);
  EXPECT_NE(load("motor.nonsense = 1", &config).find("unknown key `motor.nonsense`"),
            std::string::npos);
  for (const std::string& name : sim::plant_param_names()) {
    EXPECT_TRUE(sim::plant_param_range(name).has_value()) << name;
  }
}

TEST(ControllerParams, TheArchitectureDocsTableIsTheList) {
  std::ifstream in(AUTOSEAL_ARCHITECTURE_DOC);
  std::stringstream text;
  text << in.rdbuf();
  const std::string doc = text.str();
  ASSERT_FALSE(doc.empty()) << "cannot read " << AUTOSEAL_ARCHITECTURE_DOC;
  const std::string table = sim::controller_params_markdown();
  EXPECT_NE(doc.find(table), std::string::npos)
      << "docs/architecture.md should hold the controller parameter table exactly:\n" << table;
}

TEST(ControllerParams, HelpTextNamesEveryKeyWithItsRange) {
  const std::string help = sim::controller_params_help();
  for (const sim::ControllerParam& p : sim::controller_params()) {
    EXPECT_NE(help.find(std::string("controller.") + p.name + "  " + number(p.min) + " .. " +
                        number(p.max)),
              std::string::npos)
        << p.name;
  }
}

}  // namespace
}  // namespace autoseal
