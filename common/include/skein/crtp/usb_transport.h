#pragma once
/// @file
/// The few USB operations the Crazyradio driver needs, behind an interface so tests can script a
/// fake radio; OpenLibusbTransport() is the real one (libusb-1.0).

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>

#include "skein/crtp/link.h"

namespace skein::crtp {

/// One opened USB device (interface 0 claimed). Failures throw LinkError.
class UsbDevice {
 public:
  virtual ~UsbDevice() = default;
  UsbDevice(const UsbDevice&) = delete;
  UsbDevice& operator=(const UsbDevice&) = delete;

  /// bcdDevice from the device descriptor (Crazyradio: firmware version, 0xMMmm).
  virtual std::uint16_t bcd_device() const = 0;
  /// Vendor control transfer host-to-device: bmRequestType 0x40.
  virtual void ControlOut(std::uint8_t request, std::uint16_t value, std::uint16_t index,
                          std::span<const std::uint8_t> data) = 0;
  /// Bulk OUT transfer of all of `data` to `endpoint` (e.g. 0x01).
  virtual void BulkOut(std::uint8_t endpoint, std::span<const std::uint8_t> data,
                       std::chrono::milliseconds timeout) = 0;
  /// Bulk IN transfer from `endpoint` (e.g. 0x81) into `buffer`: the bytes read, or nullopt on
  /// timeout.
  virtual std::optional<std::size_t> BulkIn(std::uint8_t endpoint, std::span<std::uint8_t> buffer,
                                            std::chrono::milliseconds timeout) = 0;

 protected:
  UsbDevice() = default;
};

/// Finds and opens USB devices by VID/PID.
class UsbTransport {
 public:
  virtual ~UsbTransport() = default;
  UsbTransport(const UsbTransport&) = delete;
  UsbTransport& operator=(const UsbTransport&) = delete;

  /// How many devices with this VID/PID are attached.
  virtual int Count(std::uint16_t vendor_id, std::uint16_t product_id) = 0;
  /// Opens the `index`-th (0-based, bus order) device with this VID/PID; nullptr if there are
  /// not that many. The device must not outlive the transport.
  /// @throws LinkError if it exists but cannot be opened (e.g. no permission).
  virtual std::unique_ptr<UsbDevice> Open(std::uint16_t vendor_id, std::uint16_t product_id,
                                          int index) = 0;

 protected:
  UsbTransport() = default;
};

/// libusb-1.0 with its own context.
/// @throws LinkError if libusb cannot start (no USB subsystem); the message then says that no
///   Crazyradio can be found.
std::unique_ptr<UsbTransport> OpenLibusbTransport();

}  // namespace skein::crtp
