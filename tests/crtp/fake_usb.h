#pragma once
// A scripted USB transport for the Crazyradio tests: records every request and answers bulk IN
// reads from a script, or from a responder when the script is empty.

#include <algorithm>
#include <deque>
#include <functional>
#include <memory>
#include <optional>
#include <ostream>
#include <vector>

#include "skein/crtp/usb_transport.h"

namespace skein::crtp::testing {

struct UsbEvent {
  enum class Kind { kControl, kBulkOut, kBulkIn };
  Kind kind = Kind::kControl;
  std::uint8_t request = 0;        // control
  std::uint16_t value = 0;         // control
  std::uint16_t index = 0;         // control
  std::uint8_t endpoint = 0;       // bulk
  std::vector<std::uint8_t> data;  // control data, bulk OUT bytes

  friend bool operator==(const UsbEvent&, const UsbEvent&) = default;
  friend std::ostream& operator<<(std::ostream& out, const UsbEvent& e) {
    static constexpr const char* kNames[] = {"control", "bulk_out", "bulk_in"};
    out << kNames[static_cast<int>(e.kind)] << "(req=0x" << std::hex << int{e.request}
        << " value=0x" << e.value << " index=" << e.index << " ep=0x" << int{e.endpoint}
        << " data=";
    for (const auto b : e.data) out << int{b} << ' ';
    return out << std::dec << ")";
  }
};

inline UsbEvent Control(std::uint8_t request, std::uint16_t value,
                        std::vector<std::uint8_t> data = {}) {
  return {UsbEvent::Kind::kControl, request, value, 0, 0, std::move(data)};
}
inline UsbEvent BulkOut(std::vector<std::uint8_t> data) {
  return {UsbEvent::Kind::kBulkOut, 0, 0, 0, 0x01, std::move(data)};
}
inline UsbEvent BulkIn() { return {UsbEvent::Kind::kBulkIn, 0, 0, 0, 0x81, {}}; }

// What the fake radio is and does; owned by the test, shared with the transports it makes.
struct FakeUsb {
  std::uint16_t bcd_device = 0x9955;  // Crazyradio PA, broadcast-capable firmware
  int num_radios = 1;
  int num_bootloaders = 0;
  bool refuse_open = false;  // Open throws, as libusb does without permission
  std::vector<UsbEvent> events;
  // One reply per bulk IN read: the bytes (status + ACK payload), or nullopt for a timeout.
  std::deque<std::optional<std::vector<std::uint8_t>>> replies;
  // Used when `replies` is empty; given the last bulk OUT. Default: ACK with no payload.
  std::function<std::optional<std::vector<std::uint8_t>>(const std::vector<std::uint8_t>&)>
      responder;
  int opened = 0;
  int closed = 0;

  std::vector<UsbEvent> TakeEvents() {
    auto taken = std::move(events);
    events.clear();
    return taken;
  }
};

class FakeUsbDevice final : public UsbDevice {
 public:
  explicit FakeUsbDevice(FakeUsb& fake) : fake_(fake) { ++fake_.opened; }
  ~FakeUsbDevice() override { ++fake_.closed; }
  std::uint16_t bcd_device() const override { return fake_.bcd_device; }
  void ControlOut(std::uint8_t request, std::uint16_t value, std::uint16_t index,
                  std::span<const std::uint8_t> data) override {
    fake_.events.push_back({UsbEvent::Kind::kControl, request, value, index, 0,
                            std::vector<std::uint8_t>(data.begin(), data.end())});
  }
  void BulkOut(std::uint8_t endpoint, std::span<const std::uint8_t> data,
               std::chrono::milliseconds) override {
    last_out_.assign(data.begin(), data.end());
    fake_.events.push_back({UsbEvent::Kind::kBulkOut, 0, 0, 0, endpoint, last_out_});
  }
  std::optional<std::size_t> BulkIn(std::uint8_t endpoint, std::span<std::uint8_t> buffer,
                                    std::chrono::milliseconds) override {
    fake_.events.push_back({UsbEvent::Kind::kBulkIn, 0, 0, 0, endpoint, {}});
    std::optional<std::vector<std::uint8_t>> reply;
    if (!fake_.replies.empty()) {
      reply = fake_.replies.front();
      fake_.replies.pop_front();
    } else if (fake_.responder) {
      reply = fake_.responder(last_out_);
    } else {
      reply = std::vector<std::uint8_t>{0x01};
    }
    if (!reply) return std::nullopt;
    const std::size_t n = std::min(reply->size(), buffer.size());
    std::copy_n(reply->begin(), n, buffer.begin());
    return n;
  }

 private:
  FakeUsb& fake_;
  std::vector<std::uint8_t> last_out_;
};

class FakeUsbTransport final : public UsbTransport {
 public:
  explicit FakeUsbTransport(FakeUsb& fake) : fake_(fake) {}
  int Count(std::uint16_t vendor_id, std::uint16_t product_id) override {
    if (vendor_id != 0x1915) return 0;
    if (product_id == 0x7777) return fake_.num_radios;
    if (product_id == 0x0101) return fake_.num_bootloaders;
    return 0;
  }
  std::unique_ptr<UsbDevice> Open(std::uint16_t vendor_id, std::uint16_t product_id,
                                  int index) override {
    if (index >= Count(vendor_id, product_id)) return nullptr;
    if (fake_.refuse_open) throw LinkError("USB 1915:7777 #0: permission denied");
    return std::make_unique<FakeUsbDevice>(fake_);
  }

 private:
  FakeUsb& fake_;
};

inline std::unique_ptr<UsbTransport> MakeFakeTransport(FakeUsb& fake) {
  return std::make_unique<FakeUsbTransport>(fake);
}

}  // namespace skein::crtp::testing
