// UsbTransport on libusb-1.0 (synchronous API), as crazyflie-link-cpp's USBDevice uses it.
#include <libusb.h>

#include <algorithm>
#include <cstdio>
#include <string>

#include "skein/crtp/usb_transport.h"

namespace skein::crtp {
namespace {

constexpr unsigned kControlTimeoutMs = 1000;  // cflib and crazyflie-link-cpp
// Vendor, to the device, host-to-device.
constexpr std::uint8_t kVendorOut = 0x40;
static_assert(kVendorOut ==
              (static_cast<int>(LIBUSB_REQUEST_TYPE_VENDOR) |
               static_cast<int>(LIBUSB_RECIPIENT_DEVICE) | static_cast<int>(LIBUSB_ENDPOINT_OUT)));
constexpr int kInterface = 0;

std::string Id(std::uint16_t vendor_id, std::uint16_t product_id) {
  char text[16];
  std::snprintf(text, sizeof text, "%04x:%04x", vendor_id, product_id);
  return text;
}

[[noreturn]] void ThrowUsb(const std::string& what, int error) {
  throw LinkError(what + ": " + libusb_error_name(error));
}

unsigned TimeoutMs(std::chrono::milliseconds timeout) {
  // libusb treats 0 as "forever"; never wait forever.
  return static_cast<unsigned>(std::max<std::chrono::milliseconds::rep>(1, timeout.count()));
}

class LibusbDevice final : public UsbDevice {
 public:
  LibusbDevice(libusb_device_handle* handle, std::uint16_t bcd) : handle_(handle), bcd_(bcd) {}
  ~LibusbDevice() override {
    libusb_release_interface(handle_, kInterface);
    libusb_close(handle_);
  }

  std::uint16_t bcd_device() const override { return bcd_; }

  void ControlOut(std::uint8_t request, std::uint16_t value, std::uint16_t index,
                  std::span<const std::uint8_t> data) override {
    const int r = libusb_control_transfer(
        handle_, kVendorOut, request, value, index, const_cast<unsigned char*>(data.data()),
        static_cast<std::uint16_t>(data.size()), kControlTimeoutMs);
    if (r < 0) ThrowUsb("Crazyradio control request " + std::to_string(request), r);
  }

  void BulkOut(std::uint8_t endpoint, std::span<const std::uint8_t> data,
               std::chrono::milliseconds timeout) override {
    int transferred = 0;
    const int r =
        libusb_bulk_transfer(handle_, endpoint, const_cast<unsigned char*>(data.data()),
                             static_cast<int>(data.size()), &transferred, TimeoutMs(timeout));
    if (r != LIBUSB_SUCCESS) ThrowUsb("Crazyradio bulk OUT", r);
    if (static_cast<std::size_t>(transferred) != data.size()) {
      throw LinkError("Crazyradio bulk OUT: sent " + std::to_string(transferred) + " of " +
                      std::to_string(data.size()) + " bytes");
    }
  }

  std::optional<std::size_t> BulkIn(std::uint8_t endpoint, std::span<std::uint8_t> buffer,
                                    std::chrono::milliseconds timeout) override {
    int transferred = 0;
    const int r =
        libusb_bulk_transfer(handle_, endpoint, buffer.data(), static_cast<int>(buffer.size()),
                             &transferred, TimeoutMs(timeout));
    if (r == LIBUSB_ERROR_TIMEOUT) return std::nullopt;
    if (r != LIBUSB_SUCCESS) ThrowUsb("Crazyradio bulk IN", r);
    return static_cast<std::size_t>(transferred);
  }

 private:
  libusb_device_handle* handle_;
  std::uint16_t bcd_;
};

// The device list, freed (and its devices unreferenced) on scope exit.
class DeviceList {
 public:
  explicit DeviceList(libusb_context* context) {
    const ssize_t n = libusb_get_device_list(context, &list_);
    if (n < 0) ThrowUsb("libusb_get_device_list", static_cast<int>(n));
    size_ = static_cast<std::size_t>(n);
  }
  ~DeviceList() { libusb_free_device_list(list_, 1); }
  DeviceList(const DeviceList&) = delete;
  DeviceList& operator=(const DeviceList&) = delete;

  // The index-th device with this VID/PID and its descriptor, or nullptr.
  libusb_device* Find(std::uint16_t vendor_id, std::uint16_t product_id, int index,
                      libusb_device_descriptor* descriptor, int* count) const {
    *count = 0;
    libusb_device* found = nullptr;
    for (std::size_t i = 0; i < size_; ++i) {
      libusb_device_descriptor d{};
      if (libusb_get_device_descriptor(list_[i], &d) != LIBUSB_SUCCESS) continue;
      if (d.idVendor != vendor_id || d.idProduct != product_id) continue;
      if (*count == index) {
        found = list_[i];
        *descriptor = d;
      }
      ++*count;
    }
    return found;
  }

 private:
  libusb_device** list_ = nullptr;
  std::size_t size_ = 0;
};

class LibusbTransport final : public UsbTransport {
 public:
  LibusbTransport() {
    const int r = libusb_init(&context_);
    if (r != LIBUSB_SUCCESS) {
      throw LinkError(std::string("no Crazyradio found (USB 1915:7777): libusb cannot start (") +
                      libusb_error_name(r) +
                      "); is there a USB subsystem, and do you have permission?");
    }
  }
  ~LibusbTransport() override { libusb_exit(context_); }

  int Count(std::uint16_t vendor_id, std::uint16_t product_id) override {
    DeviceList list(context_);
    libusb_device_descriptor descriptor{};
    int count = 0;
    list.Find(vendor_id, product_id, -1, &descriptor, &count);
    return count;
  }

  std::unique_ptr<UsbDevice> Open(std::uint16_t vendor_id, std::uint16_t product_id,
                                  int index) override {
    DeviceList list(context_);
    libusb_device_descriptor descriptor{};
    int count = 0;
    libusb_device* device = list.Find(vendor_id, product_id, index, &descriptor, &count);
    if (device == nullptr) return nullptr;
    const std::string what = "USB " + Id(vendor_id, product_id) + " #" + std::to_string(index);
    libusb_device_handle* handle = nullptr;
    int r = libusb_open(device, &handle);
    if (r == LIBUSB_ERROR_ACCESS) {
      throw LinkError(what +
                      ": permission denied; install the Bitcraze udev rule (99-bitcraze.rules)");
    }
    if (r != LIBUSB_SUCCESS) ThrowUsb("cannot open " + what, r);
    r = libusb_claim_interface(handle, kInterface);
    if (r != LIBUSB_SUCCESS) {
      libusb_close(handle);
      ThrowUsb("cannot claim " + what + " (in use by another program?)", r);
    }
    return std::make_unique<LibusbDevice>(handle, descriptor.bcdDevice);
  }

 private:
  libusb_context* context_ = nullptr;
};

}  // namespace

std::unique_ptr<UsbTransport> OpenLibusbTransport() { return std::make_unique<LibusbTransport>(); }

}  // namespace skein::crtp
