// docs/wiring.md's pin map against firmware/boards/mega2560/pins.h, the one definition of every
// pin: each `constexpr Pin` there has its row in the table (the Mega's header number and the AVR
// port bit), each such row of the table is a pin there, and no two pins share a port bit. Both
// files are read as text, so a pin added to pins.h is checked without touching this test.
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>

namespace {

std::string read_file(const char* path) {
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << "cannot read " << path;
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

struct PinText {
  std::string name;  // kValve
  std::string avr;   // PA4
};

// Mega header number -> the pin's name and AVR port bit, from pins.h.
std::map<int, PinText> pins_in_header() {
  const std::string text = read_file(AUTOSEAL_PINS_H);
  const std::regex pin(R"(constexpr\s+Pin\s+(\w+)\s*=\s*\{\s*'([A-L])'\s*,\s*(\d)\s*,\s*(\d+)\s*\})");
  std::map<int, PinText> out;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), pin); it != std::sregex_iterator();
       ++it) {
    const int arduino = std::stoi((*it)[4]);
    const PinText p{(*it)[1], "P" + (*it)[2].str() + (*it)[3].str()};
    EXPECT_TRUE(out.emplace(arduino, p).second) << "D" << arduino << " defined twice in pins.h";
  }
  return out;
}

// Mega header number -> AVR port bit, from the table rows "| D<n> | P<port><bit> ...".
std::map<int, std::string> pins_in_doc() {
  const std::string text = read_file(AUTOSEAL_WIRING_DOC);
  const std::regex row(R"(\n\|\s*D(\d+)\s*\|\s*(P[A-L]\d)\b)");
  std::map<int, std::string> out;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), row); it != std::sregex_iterator();
       ++it) {
    const int arduino = std::stoi((*it)[1]);
    EXPECT_TRUE(out.emplace(arduino, (*it)[2]).second) << "D" << arduino << " listed twice";
  }
  return out;
}

TEST(WiringDoc, PinTableMatchesPinsHeader) {
  const std::map<int, PinText> header = pins_in_header();
  const std::map<int, std::string> doc = pins_in_doc();
  ASSERT_GE(header.size(), 20u) << "pins.h parsed to too few pins: the pattern is stale";
  for (const auto& [arduino, pin] : header) {
    const auto row = doc.find(arduino);
    if (row == doc.end()) {
      ADD_FAILURE() << pin.name << " (D" << arduino << ", " << pin.avr
                    << ") has no row in docs/wiring.md's pin map";
      continue;
    }
    EXPECT_EQ(row->second, pin.avr) << pin.name << " on D" << arduino;
  }
  for (const auto& [arduino, avr] : doc) {
    EXPECT_TRUE(header.count(arduino) == 1)
        << "docs/wiring.md lists D" << arduino << " (" << avr << ") but pins.h has no such pin";
  }
  // And the header numbers are the Mega 2560's for those port bits (its schematic).
  const std::map<int, std::string> mega = {
      {0, "PE0"},  {1, "PE1"},  {2, "PE4"},  {3, "PE5"},  {5, "PE3"},  {6, "PH3"},
      {7, "PH4"},  {8, "PH5"},  {9, "PH6"},  {10, "PB4"}, {11, "PB5"}, {12, "PB6"},
      {13, "PB7"}, {18, "PD3"}, {19, "PD2"}, {20, "PD1"}, {21, "PD0"}, {22, "PA0"},
      {23, "PA1"}, {24, "PA2"}, {25, "PA3"}, {26, "PA4"}, {27, "PA5"}, {28, "PA6"},
      {29, "PA7"}, {50, "PB3"}, {51, "PB2"}, {52, "PB1"}, {53, "PB0"}};
  for (const auto& [arduino, pin] : header) {
    const auto known = mega.find(arduino);
    if (known == mega.end()) {
      ADD_FAILURE() << pin.name << ": D" << arduino << " is not in this test's Mega table; add it";
      continue;
    }
    EXPECT_EQ(pin.avr, known->second) << pin.name << ": the Mega's D" << arduino << " is "
                                      << known->second;
  }
  std::set<std::string> bits;
  for (const auto& [arduino, pin] : header) {
    EXPECT_TRUE(bits.insert(pin.avr).second) << pin.avr << " used twice in pins.h (D" << arduino << ")";
  }
}

}  // namespace
