// How `sealsend --port auto` chooses among the ports libserialport lists (host/sealsend's
// serial_port.h): the one likely controller, or an error that names what it found.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "serial_port.h"

namespace autoseal::sealsend {
namespace {

PortInfo usb(const std::string& name, int vid, int pid) {
  PortInfo p;
  p.name = name;
  p.description = "USB serial";
  p.transport = "usb";
  p.usb_vid = vid;
  p.usb_pid = pid;
  p.likely_controller = likely_controller_usb(vid, pid);
  return p;
}

PortInfo native(const std::string& name) {
  PortInfo p;
  p.name = name;
  p.description = name.substr(name.rfind('/') + 1);
  p.transport = "native";
  return p;
}

std::string error_of(const std::vector<PortInfo>& ports) {
  try {
    return "chose " + choose_controller_port(ports);
  } catch (const PortError& e) {
    return e.what();
  }
}

TEST(PortChoice, ArduinoBoardsAndTheirUsualUsbSerialChipsAreLikely) {
  EXPECT_TRUE(likely_controller_usb(0x2341, 0x0042));  // Arduino Mega 2560 R3
  EXPECT_TRUE(likely_controller_usb(0x2341, 0x0010));  // Arduino Mega 2560
  EXPECT_TRUE(likely_controller_usb(0x2A03, 0x0042));  // Arduino.org
  EXPECT_TRUE(likely_controller_usb(0x1A86, 0x7523));  // CH340 (most Mega clones)
  EXPECT_TRUE(likely_controller_usb(0x0403, 0x6001));  // FTDI FT232R
  EXPECT_TRUE(likely_controller_usb(0x10C4, 0xEA60));  // CP2102
  EXPECT_FALSE(likely_controller_usb(0x0403, 0x6010));  // FTDI FT2232 (JTAG adapters)
  EXPECT_FALSE(likely_controller_usb(0x1A86, 0x55D4));  // QinHeng, not the CH340
  EXPECT_FALSE(likely_controller_usb(0x046D, 0xC52B));  // a Logitech receiver
  EXPECT_FALSE(likely_controller_usb(-1, -1));          // no USB ids at all
}

TEST(PortChoice, TheOneLikelyControllerIsChosenAmongOtherPorts) {
  EXPECT_EQ(choose_controller_port({native("/dev/ttyS0"), usb("/dev/ttyUSB0", 0x0403, 0x6010),
                                    usb("/dev/ttyACM0", 0x2341, 0x0042)}),
            "/dev/ttyACM0");
}

TEST(PortChoice, TwoLikelyControllersAreAnErrorNamingBoth) {
  const std::string e = error_of({usb("/dev/ttyACM0", 0x2341, 0x0042), native("/dev/ttyS0"),
                                  usb("/dev/ttyUSB0", 0x1A86, 0x7523)});
  EXPECT_NE(e.find("more than one port"), std::string::npos) << e;
  EXPECT_NE(e.find("/dev/ttyACM0"), std::string::npos) << e;
  EXPECT_NE(e.find("/dev/ttyUSB0"), std::string::npos) << e;
  EXPECT_NE(e.find("USB 1a86:7523"), std::string::npos) << e;
  EXPECT_EQ(e.find("/dev/ttyS0"), std::string::npos) << "not a candidate: " << e;
  EXPECT_NE(e.find("--port"), std::string::npos) << e;
}

TEST(PortChoice, NoLikelyControllerListsEveryPortFound) {
  const std::string e = error_of({native("/dev/ttyS0"), usb("/dev/ttyUSB3", 0x0403, 0x6010)});
  EXPECT_NE(e.find("no port looks like the controller"), std::string::npos) << e;
  EXPECT_NE(e.find("/dev/ttyS0"), std::string::npos) << e;
  EXPECT_NE(e.find("/dev/ttyUSB3"), std::string::npos) << e;
  EXPECT_NE(e.find("USB 0403:6010"), std::string::npos) << e;
}

TEST(PortChoice, NoPortsAtAllAsksWhetherTheBoardIsPluggedIn) {
  const std::string e = error_of({});
  EXPECT_NE(e.find("No serial ports at all"), std::string::npos) << e;
  EXPECT_NE(e.find("plugged in"), std::string::npos) << e;
}

}  // namespace
}  // namespace autoseal::sealsend
