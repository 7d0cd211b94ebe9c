// The serial port sealsend talks through: open and configure it raw 8N1 at a baud rate with no
// flow control (libserialport for real serial devices, termios for pseudo-ttys it does not
// know), take it exclusively, list the ports, and pick the likely controller for `--port auto`.
#ifndef AUTOSEAL_SEALSEND_SERIAL_PORT_H
#define AUTOSEAL_SEALSEND_SERIAL_PORT_H

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

struct sp_port;

namespace autoseal::sealsend {

// A port that cannot be found, opened or configured; what() says which and why.
class PortError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct PortInfo {
  std::string name;         // e.g. /dev/ttyACM0
  std::string description;
  std::string transport;    // "usb", "native", "bluetooth"
  int usb_vid = -1;
  int usb_pid = -1;
  std::string serial;
  std::string manufacturer;
  std::string product;
  bool likely_controller = false;  // a USB VID:PID of Arduino boards or their usual USB-serial chips
};

std::vector<PortInfo> list_ports();

// A USB VID:PID of Arduino boards or of the USB-serial chips their clones use.
bool likely_controller_usb(int vid, int pid);

// The one likely controller, or PortError naming the candidates (or every port when none fits).
std::string choose_controller_port(const std::vector<PortInfo>& ports);
// choose_controller_port(list_ports()): `--port auto`.
std::string find_controller_port();

// An open, configured port (8N1 at the baud rate, raw, HUPCL cleared so that closing it does not
// drop DTR and the next open does not reset the board). The file descriptor stays owned by this
// object.
class SerialPort {
 public:
  SerialPort(const std::string& path, uint32_t baud);
  ~SerialPort();
  SerialPort(const SerialPort&) = delete;
  SerialPort& operator=(const SerialPort&) = delete;

  int fd() const { return fd_; }
  const std::string& path() const { return path_; }
  // "libserialport" or "termios": which way it was configured.
  const char* configured_by() const { return configured_by_; }
  // The USB device's serial number (libserialport), "" for a port that is not USB or has none.
  std::string usb_serial() const;

 private:
  void release();

  std::string path_;
  sp_port* port_ = nullptr;
  int fd_ = -1;
  const char* configured_by_ = "termios";
};

}  // namespace autoseal::sealsend

#endif  // AUTOSEAL_SEALSEND_SERIAL_PORT_H
