// The machine frame and the settings table alone: units, the start on the lattice (and saying
// when rounding moved it), the first code leaving the travel, typed coordinates, the settings'
// names and ranges from the one parameter list, and the settings file's checks line by line.
#include "autoseal/sender/machine_frame.h"

#include <gtest/gtest.h>

#include <vector>

#include "autoseal/controller_params.h"
#include "autoseal/sender/settings_table.h"

namespace autoseal::sender {
namespace {

bool contains(const std::string& text, const std::string& what) {
  return text.find(what) != std::string::npos;
}

std::vector<DirectionCode> codes_of(std::initializer_list<int> values) {
  std::vector<DirectionCode> codes;
  for (int v : values) codes.push_back(direction_code_from_value(static_cast<uint8_t>(v)));
  return codes;
}

TEST(MachineFrame, ConvertsCountsStepsAndMillimetresWithHellosGeometry) {
  const MachineGeometry g = MachineGeometry::defaults();
  EXPECT_EQ(g.counts_per_step, 480);
  EXPECT_EQ(g.step_um, 1250);
  EXPECT_EQ(g.travel_x_mm, 500);
  EXPECT_DOUBLE_EQ(g.mm_of_counts(480), 1.25);
  EXPECT_EQ(g.counts_of_mm(10.0), 3840);
  EXPECT_EQ(g.counts_of_mm(-1.25), -480);
  EXPECT_FALSE(g.counts_of_mm(1e12)) << "beyond int32";
  EXPECT_EQ(g.max_x_steps(), 400);
  EXPECT_EQ(g.max_y_steps(), 320);
  EXPECT_EQ(g.travel_text(), "0..500 x 0..400 mm");
}

TEST(MachineFrame, AStartOnTheLatticeStaysAndOneOffItIsRoundedAndSaysSo) {
  const MachineGeometry g = MachineGeometry::defaults();
  const LatticeStart on = round_to_lattice(g, {12.5, 100.0});
  EXPECT_FALSE(on.moved);
  EXPECT_EQ(on.steps, (LatticePoint{10, 80}));
  const LatticeStart off = round_to_lattice(g, {10.6, 3.2});
  EXPECT_TRUE(off.moved);
  EXPECT_EQ(off.steps, (LatticePoint{8, 3}));
  EXPECT_DOUBLE_EQ(off.mm.x, 10.0);
  EXPECT_DOUBLE_EQ(off.mm.y, 3.75);
}

TEST(MachineFrame, TheFirstCodeLeavingTheTravelIsNamedWithWhereItGoes) {
  const MachineGeometry g = MachineGeometry::defaults();
  // E, E, S: from (399, 5) the second E reaches 401 > 400 steps.
  const auto codes = codes_of({4, 4, 6});
  const auto exit = first_exit_from_travel(g, codes, 0, {399, 5});
  ASSERT_TRUE(exit);
  EXPECT_FALSE(exit->at_start);
  EXPECT_EQ(exit->index, 1u);
  EXPECT_EQ(exit->target, (LatticePoint{401, 5}));
  EXPECT_DOUBLE_EQ(exit->target_mm.x, 501.25);
  EXPECT_FALSE(first_exit_from_travel(g, codes, 0, {398, 5})) << "ends on the last point inside";
  const auto below = first_exit_from_travel(g, codes_of({2, 6, 6}), 0, {3, 0});
  ASSERT_TRUE(below);
  EXPECT_EQ(below->index, 2u);
  EXPECT_EQ(below->target.y, -1);
}

TEST(MachineFrame, AStartOutsideTheTravelIsNamedAsTheStart) {
  const MachineGeometry g = MachineGeometry::defaults();
  const auto exit = first_exit_from_travel(g, codes_of({4}), 0, {-1, 0});
  ASSERT_TRUE(exit);
  EXPECT_TRUE(exit->at_start);
}

TEST(MachineFrame, WhereCodeNStartsIsTheStartPlusTheCodesBeforeIt) {
  const auto codes = codes_of({4, 4, 2, 3, 0});
  EXPECT_EQ(position_before(codes, 0, 0, {10, 10}), (LatticePoint{10, 10}));
  EXPECT_EQ(position_before(codes, 0, 3, {10, 10}), (LatticePoint{12, 11}));
  EXPECT_EQ(position_before(codes, 0, 5, {10, 10}), (LatticePoint{13, 12}));
}

TEST(MachineFrame, TypedCoordinatesAreNumbersAndNothingElse) {
  EXPECT_EQ(parse_mm("12.5"), 12.5);
  EXPECT_EQ(parse_mm("-3"), -3.0);
  EXPECT_EQ(parse_mm("+4"), 4.0);
  EXPECT_EQ(parse_mm(" 7 "), 7.0);
  for (const char* bad : {"", "x", "1.2.3", "12mm", "nan", "inf", "1,5"}) {
    EXPECT_FALSE(parse_mm(bad)) << bad;
  }
  std::string error;
  const auto p = parse_point_option("120,80.5", &error);
  ASSERT_TRUE(p);
  EXPECT_EQ(p->x, 120.0);
  EXPECT_EQ(p->y, 80.5);
  for (const char* bad : {"120", "120 80", "1,2,3", "a,b", ",5", "5,"}) {
    EXPECT_FALSE(parse_point_option(bad, &error)) << bad;
    EXPECT_TRUE(contains(error, "X,Y")) << error;
    EXPECT_TRUE(contains(error, bad)) << error;
  }
}

TEST(SettingsTable, HasEveryParameterInListOrderWithItsRange) {
#define AUTOSEAL_COUNT_PARAM(type, name, value, lo, hi, meaning) +1
  constexpr size_t kCount = 0 AUTOSEAL_CONTROLLER_PARAMS(AUTOSEAL_COUNT_PARAM);
#undef AUTOSEAL_COUNT_PARAM
  const auto table = settings_table();
  ASSERT_EQ(table.size(), kCount);
  EXPECT_STREQ(table[0].name, "counts_per_rev") << "id 0 is the list's first";
  for (size_t i = 0; i < table.size(); ++i) {
    EXPECT_EQ(table[i].id, i);
    EXPECT_LE(table[i].min, table[i].default_value) << table[i].name;
    EXPECT_LE(table[i].default_value, table[i].max) << table[i].name;
    EXPECT_EQ(find_setting(table[i].name), &table[i]);
  }
  const SettingInfo* travel = find_setting("travel_x_mm");
  ASSERT_NE(travel, nullptr);
  EXPECT_EQ(travel->min, 10);
  EXPECT_EQ(travel->max, 2000);
  EXPECT_EQ(find_setting("nope"), nullptr);
}

TEST(SettingsTable, AValueOutOfRangeOrMalformedNamesTheSettingAndItsRange) {
  const SettingInfo& travel = *find_setting("travel_x_mm");
  std::string error;
  EXPECT_EQ(parse_setting_value(travel, "480", &error), 480);
  EXPECT_FALSE(parse_setting_value(travel, "5000", &error));
  EXPECT_TRUE(contains(error, "travel_x_mm = 5000")) << error;
  EXPECT_TRUE(contains(error, "10..2000")) << error;
  EXPECT_FALSE(parse_setting_value(travel, "4.5", &error));
  EXPECT_TRUE(contains(error, "whole number")) << error;
  EXPECT_FALSE(parse_setting_value(*find_setting("blend"), "2", &error));
  EXPECT_TRUE(contains(error, "0..1")) << error;
}

TEST(SettingsFile, EveryBadLineIsNamedWithItsFileAndLine) {
  const std::string text =
      "# a comment\n"
      "travel_x_mm 480\n"
      "\n"
      "bogus 3\n"
      "kp_q8 abc\n"
      "travel_y_mm 99999\n"
      "travel_x_mm 470\n"
      "link_timeout_ms\n"
      "accel_q8 30 extra\n"
      "homing_feed_mm_s 3  # slower\n";
  const SettingsFile f = parse_settings_file(text, "m.cfg");
  ASSERT_EQ(f.errors.size(), 6u);
  EXPECT_TRUE(contains(f.errors[0], "m.cfg:4:")) << f.errors[0];
  EXPECT_TRUE(contains(f.errors[0], "unknown setting 'bogus'"));
  EXPECT_TRUE(contains(f.errors[1], "m.cfg:5:")) << f.errors[1];
  EXPECT_TRUE(contains(f.errors[2], "m.cfg:6:")) << f.errors[2];
  EXPECT_TRUE(contains(f.errors[2], "10..2000"));
  EXPECT_TRUE(contains(f.errors[3], "m.cfg:7:")) << f.errors[3];
  EXPECT_TRUE(contains(f.errors[3], "twice (first on line 2)"));
  EXPECT_TRUE(contains(f.errors[4], "m.cfg:8:")) << f.errors[4];
  EXPECT_TRUE(contains(f.errors[5], "m.cfg:9:")) << f.errors[5];
  ASSERT_EQ(f.assignments.size(), 2u);
  EXPECT_EQ(f.assignments[1].id, find_setting("homing_feed_mm_s")->id);
  EXPECT_EQ(f.assignments[1].value, 3);
  EXPECT_EQ(f.assignments[1].line, 10u);
}

TEST(SettingsFile, WhatSaveWritesLoadReadsBack) {
  std::vector<int32_t> values;
  for (const SettingInfo& s : settings_table()) values.push_back(s.default_value);
  values[find_setting("travel_x_mm")->id] = 480;
  const SettingsFile f = parse_settings_file(format_settings_file(values, "test"), "saved.cfg");
  EXPECT_TRUE(f.errors.empty()) << f.errors.front();
  ASSERT_EQ(f.assignments.size(), values.size());
  for (const SettingAssignment& a : f.assignments) EXPECT_EQ(a.value, values[a.id]);
}

}  // namespace
}  // namespace autoseal::sender
