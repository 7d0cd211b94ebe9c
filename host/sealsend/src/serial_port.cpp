#include "serial_port.h"

#include <fcntl.h>
#include <libserialport.h>
#include <sys/file.h>
#include <sys/ioctl.h>
#include <sys/stat.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>

namespace autoseal::sealsend {

namespace {

std::string sys_error() { return std::strerror(errno); }

}  // namespace

bool likely_controller_usb(int vid, int pid) {
  switch (vid) {
    case 0x2341:  // Arduino
    case 0x2A03:  // Arduino.org
      return true;
    case 0x1A86:  // QinHeng CH340/CH341 (most Mega clones)
      return pid == 0x7523 || pid == 0x5523;
    case 0x0403:  // FTDI FT232
      return pid == 0x6001 || pid == 0x6015;
    case 0x10C4:  // Silicon Labs CP210x
      return pid == 0xEA60;
    default:
      return false;
  }
}

namespace {

speed_t termios_speed(uint32_t baud) {
  switch (baud) {
    case 9600: return B9600;
    case 19200: return B19200;
    case 38400: return B38400;
    case 57600: return B57600;
    case 115200: return B115200;
    case 230400: return B230400;
    case 460800: return B460800;
    case 500000: return B500000;
    case 921600: return B921600;
    case 1000000: return B1000000;
    case 2000000: return B2000000;
    default: return B0;
  }
}

std::string str_or_empty(const char* s) { return s ? s : ""; }

}  // namespace

std::vector<PortInfo> list_ports() {
  std::vector<PortInfo> ports;
  sp_port** list = nullptr;
  if (sp_list_ports(&list) != SP_OK) {
    throw PortError(std::string("cannot list serial ports: ") + sp_last_error_message());
  }
  for (int i = 0; list[i] != nullptr; ++i) {
    sp_port* p = list[i];
    PortInfo info;
    info.name = str_or_empty(sp_get_port_name(p));
    info.description = str_or_empty(sp_get_port_description(p));
    switch (sp_get_port_transport(p)) {
      case SP_TRANSPORT_USB: {
        info.transport = "usb";
        int vid = -1, pid = -1;
        if (sp_get_port_usb_vid_pid(p, &vid, &pid) == SP_OK) {
          info.usb_vid = vid;
          info.usb_pid = pid;
        }
        info.serial = str_or_empty(sp_get_port_usb_serial(p));
        info.manufacturer = str_or_empty(sp_get_port_usb_manufacturer(p));
        info.product = str_or_empty(sp_get_port_usb_product(p));
        info.likely_controller = likely_controller_usb(vid, pid);
        break;
      }
      case SP_TRANSPORT_BLUETOOTH: info.transport = "bluetooth"; break;
      default: info.transport = "native"; break;
    }
    ports.push_back(std::move(info));
  }
  sp_free_port_list(list);
  return ports;
}

std::string find_controller_port() { return choose_controller_port(list_ports()); }

std::string choose_controller_port(const std::vector<PortInfo>& ports) {
  std::vector<const PortInfo*> candidates;
  for (const PortInfo& p : ports) {
    if (p.likely_controller) candidates.push_back(&p);
  }
  if (candidates.size() == 1) return candidates.front()->name;
  auto describe = [](const PortInfo& p) {
    std::string line = "  " + p.name + "  " + p.description;
    if (p.usb_vid >= 0) {
      char ids[32];
      std::snprintf(ids, sizeof ids, "  USB %04x:%04x", p.usb_vid, p.usb_pid);
      line += ids;
    }
    return line + "\n";
  };
  std::string text;
  if (candidates.empty()) {
    text = "--port auto: no port looks like the controller (no Arduino, CH340, FTDI or CP210x USB "
           "device).";
    if (ports.empty()) {
      text += " No serial ports at all: is the board plugged in?";
    } else {
      text += " Ports found:\n";
      for (const PortInfo& p : ports) text += describe(p);
      text += "Name one with --port.";
    }
  } else {
    text = "--port auto: more than one port could be the controller:\n";
    for (const PortInfo* p : candidates) text += describe(*p);
    text += "Name one with --port.";
  }
  throw PortError(text);
}

SerialPort::SerialPort(const std::string& path, uint32_t baud) : path_(path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    throw PortError("cannot open port " + path + ": " + sys_error() +
                    " (sealsend --list shows the serial ports)");
  }
  if (!S_ISCHR(st.st_mode)) {
    throw PortError("cannot use " + path + " as a port: it is not a character device");
  }
  // libserialport configures real serial devices; it does not know pseudo-ttys (no sysfs entry).
  sp_port* port = nullptr;
  if (sp_get_port_by_name(path.c_str(), &port) == SP_OK) {
    if (sp_open(port, SP_MODE_READ_WRITE) != SP_OK) {
      const std::string why = sp_last_error_message();
      sp_free_port(port);
      throw PortError("cannot open port " + path + ": " + why);
    }
    sp_port_config* config = nullptr;
    const bool ok = sp_new_config(&config) == SP_OK &&
                    sp_set_config_baudrate(config, static_cast<int>(baud)) == SP_OK &&
                    sp_set_config_bits(config, 8) == SP_OK &&
                    sp_set_config_parity(config, SP_PARITY_NONE) == SP_OK &&
                    sp_set_config_stopbits(config, 1) == SP_OK &&
                    sp_set_config_flowcontrol(config, SP_FLOWCONTROL_NONE) == SP_OK &&
                    sp_set_config(port, config) == SP_OK;
    const std::string why = ok ? "" : sp_last_error_message();
    if (config) sp_free_config(config);
    if (!ok) {
      sp_close(port);
      sp_free_port(port);
      throw PortError("cannot configure port " + path + " for " + std::to_string(baud) +
                      " baud 8N1: " + why);
    }
    port_ = port;
    sp_get_port_handle(port, &fd_);
    configured_by_ = "libserialport";
  } else {
    fd_ = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
    if (fd_ < 0) throw PortError("cannot open port " + path + ": " + sys_error());
    termios t{};
    if (!::isatty(fd_) || ::tcgetattr(fd_, &t) != 0) {
      ::close(fd_);
      throw PortError("cannot use " + path + " as a port: it is not a terminal device");
    }
    const speed_t speed = termios_speed(baud);
    if (speed == B0) {
      ::close(fd_);
      throw PortError("baud rate " + std::to_string(baud) + " is not supported on " + path);
    }
    ::cfmakeraw(&t);
    t.c_cflag &= ~static_cast<tcflag_t>(CSIZE | PARENB | CSTOPB | CRTSCTS);
    t.c_cflag |= CS8 | CLOCAL | CREAD;
    t.c_iflag &= ~static_cast<tcflag_t>(IXON | IXOFF | IXANY);
    ::cfsetispeed(&t, speed);
    ::cfsetospeed(&t, speed);
    if (::tcsetattr(fd_, TCSANOW, &t) != 0) {
      const std::string why = sys_error();
      ::close(fd_);
      throw PortError("cannot configure port " + path + ": " + why);
    }
  }
  // VMIN 1, VTIME 0: a non-blocking read with nothing to read fails with EAGAIN. (VMIN 0 would
  // make it return 0, which Asio rightly takes for the end of the stream.)
  // HUPCL cleared: DTR stays asserted when the port closes, so the next open gives the Mega's
  // auto-reset (DTR through a capacitor onto RESET) no edge and the controller keeps its homing
  // between two commands. Cleared at open, not at close, so it holds however sealsend ends (after
  // a SIGKILL the kernel's close finds it cleared). libserialport's sp_open clears it as well and
  // its sp_close restores nothing; this covers the pseudo-ttys and says it in one place.
  termios t{};
  if (::tcgetattr(fd_, &t) == 0) {
    t.c_cc[VMIN] = 1;
    t.c_cc[VTIME] = 0;
    t.c_cflag &= ~static_cast<tcflag_t>(HUPCL);
    ::tcsetattr(fd_, TCSANOW, &t);
  }
  // One sender per port: a second one would interleave frames with ours.
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const std::string why = errno == EWOULDBLOCK ? "another program has it open (locked)" : sys_error();
    release();
    throw PortError("cannot use port " + path + ": " + why);
  }
  ::ioctl(fd_, TIOCEXCL);
  ::tcflush(fd_, TCIOFLUSH);  // whatever the line held before we came is not for this job
}

SerialPort::~SerialPort() { release(); }

std::string SerialPort::usb_serial() const {
  if (port_ == nullptr || sp_get_port_transport(port_) != SP_TRANSPORT_USB) return "";
  return str_or_empty(sp_get_port_usb_serial(port_));
}

void SerialPort::release() {
  if (fd_ >= 0) ::ioctl(fd_, TIOCNXCL);
  if (port_ != nullptr) {
    sp_close(port_);
    sp_free_port(port_);
    port_ = nullptr;
  } else if (fd_ >= 0) {
    ::close(fd_);
  }
  fd_ = -1;
}

}  // namespace autoseal::sealsend
