// USB discovery without a device: the id / serial syntax, kernel uevents as the kernel writes
// them, and the sysfs walk from a device to its /dev nodes on a sysfs-shaped tree. The real
// stack (dummy_hcd, libusb, cdc_acm detach, port reset) runs in the target test bed.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "strider/hal/linux/usb.hpp"

namespace {

namespace lb = strider::hal::linux_backend;
namespace fs = std::filesystem;

TEST(Usb, ParsesIdsAndSerials) {
  lb::UsbMatch m;
  ASSERT_TRUE(lb::parse_usb_match("15d1:0000", m));
  EXPECT_EQ(m.vendor, 0x15d1);
  EXPECT_EQ(m.product, 0);
  EXPECT_FALSE(m.any_product);
  EXPECT_TRUE(m.serial.empty());
  ASSERT_TRUE(lb::parse_usb_match("8086:0b07:H1234567", m));
  EXPECT_EQ(m.vendor, 0x8086);
  EXPECT_EQ(m.product, 0x0b07);
  EXPECT_EQ(m.serial, "H1234567");
  ASSERT_TRUE(lb::parse_usb_match("15D1", m));
  EXPECT_TRUE(m.any_product);
  for (const char* bad : {"", "xyz", "15d1:", "15d1:12345", "15d1:0000:", ":0000", "1_d1:0"}) {
    EXPECT_FALSE(lb::parse_usb_match(bad, m)) << bad;
  }
}

std::vector<std::uint8_t> uevent(const std::vector<std::string>& fields) {
  std::vector<std::uint8_t> b;
  for (const std::string& f : fields) {
    b.insert(b.end(), f.begin(), f.end());
    b.push_back(0);
  }
  return b;
}

TEST(Usb, ReadsKernelUevents) {
  const auto add =
      uevent({"add@/devices/platform/dummy_hcd.0/usb1/1-1", "ACTION=add",
              "DEVPATH=/devices/platform/dummy_hcd.0/usb1/1-1", "SUBSYSTEM=usb", "MAJOR=189",
              "MINOR=1", "DEVNAME=bus/usb/001/002", "DEVTYPE=usb_device", "PRODUCT=15d1/0/100",
              "TYPE=2/0/0", "BUSNUM=001", "DEVNUM=002", "SEQNUM=1234"});
  lb::Uevent e;
  ASSERT_TRUE(lb::parse_uevent(add, e));
  EXPECT_EQ(e.action, "add");
  EXPECT_EQ(e.subsystem, "usb");
  EXPECT_EQ(e.devtype, "usb_device");
  EXPECT_EQ(e.devname, "bus/usb/001/002");
  lb::UsbMatch m;
  ASSERT_TRUE(lb::parse_usb_match("15d1:0000", m));
  EXPECT_TRUE(lb::uevent_matches(e, m));
  ASSERT_TRUE(lb::parse_usb_match("15d1:0001", m));
  EXPECT_FALSE(lb::uevent_matches(e, m));
  ASSERT_TRUE(lb::parse_usb_match("15d1", m));
  EXPECT_TRUE(lb::uevent_matches(e, m));

  // The interface's event of the same device is not the device's.
  const auto intf = uevent({"add@/devices/platform/dummy_hcd.0/usb1/1-1/1-1:1.0", "ACTION=add",
                            "SUBSYSTEM=usb", "DEVTYPE=usb_interface", "PRODUCT=15d1/0/100"});
  ASSERT_TRUE(lb::parse_uevent(intf, e));
  EXPECT_FALSE(lb::uevent_matches(e, m));

  // Not kernel events: libudev's binary messages, empty or headerless data.
  const char udev[] = "libudev\0\xfe\xed\xca\xfe";
  EXPECT_FALSE(lb::parse_uevent({reinterpret_cast<const std::uint8_t*>(udev), sizeof udev - 1}, e));
  EXPECT_FALSE(lb::parse_uevent({}, e));
  EXPECT_FALSE(lb::parse_uevent(uevent({"ACTION=add"}), e));
  // A bad PRODUCT never matches.
  for (const char* p : {"PRODUCT=", "PRODUCT=15d1", "PRODUCT=zz/0/1", "PRODUCT=15d1//1"}) {
    // The event's fields view the message: it must outlive them.
    const auto msg = uevent({"add@/x", "ACTION=add", "SUBSYSTEM=usb", "DEVTYPE=usb_device", p});
    ASSERT_TRUE(lb::parse_uevent(msg, e));
    EXPECT_FALSE(lb::uevent_matches(e, m)) << p;
  }
}

void touch(const fs::path& p, const std::string& text = "") {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << text << "\n";
}

TEST(Usb, MapsADeviceToItsNodes) {
  const fs::path root = fs::temp_directory_path() / ("strider-usb-" + std::to_string(::getpid()));
  fs::remove_all(root);
  const fs::path dev = root / "bus/usb/devices/1-1.2";
  touch(dev / "serial", "H0000001");
  touch(dev / "manufacturer", "Hokuyo Data Flex for USB");
  // cdc_acm: the tty under the control interface; a UVC camera's video nodes; usb-serial.
  fs::create_directories(dev / "1-1.2:1.0/tty/ttyACM0");
  fs::create_directories(dev / "1-1.2:1.1");
  fs::create_directories(dev / "1-1.2:1.2/video4linux/video2");
  fs::create_directories(dev / "1-1.2:1.2/video4linux/video3");
  fs::create_directories(dev / "1-1.2:1.3/ttyUSB1");
  fs::create_directories(dev / "power");  // not an interface
  const std::vector<std::string> nodes = lb::usb_nodes(root.string(), "1-1.2");
  const std::vector<std::string> want = {"/dev/ttyACM0", "/dev/ttyUSB1", "/dev/video2",
                                         "/dev/video3"};
  EXPECT_EQ(nodes, want);
  EXPECT_EQ(lb::usb_attribute(root.string(), "1-1.2", "serial"), "H0000001");
  EXPECT_EQ(lb::usb_attribute(root.string(), "1-1.2", "product"), "");
  EXPECT_TRUE(lb::usb_nodes(root.string(), "2-1").empty());
  EXPECT_TRUE(lb::usb_nodes(root.string(), "").empty());
  fs::remove_all(root);
}

}  // namespace
