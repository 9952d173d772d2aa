#include "skein/crtp/crazyradio.h"

#include <algorithm>
#include <cstdio>
#include <stdexcept>

namespace skein::crtp {
namespace {

// cflib turns bcdDevice into a float by printing both bytes in hex: 0x0053 -> 0.53.
double CflibVersion(std::uint16_t bcd) {
  char text[16];
  std::snprintf(text, sizeof text, "%x.%x", bcd >> 8, bcd & 0xFF);
  return std::stod(text);
}

std::string Hex4(std::uint16_t value) {
  char text[8];
  std::snprintf(text, sizeof text, "%04x", value);
  return text;
}

constexpr double kMinFirmware = 0.3;   // cflib refuses older
constexpr double kFullFirmware = 0.4;  // cflib configures address/power/ARC/ARD/ACK from here

}  // namespace

RadioAck RadioAck::Parse(std::span<const std::uint8_t> in) {
  RadioAck result;
  if (in.empty()) return result;
  const std::uint8_t status = in[0];
  result.ack = (status & 0x01) != 0;
  result.power_detector = (status & 0x02) != 0;
  result.retry_count = static_cast<std::uint8_t>(status >> 4);
  result.payload_size = std::min(in.size() - 1, result.payload.size());
  std::copy_n(in.begin() + 1, result.payload_size, result.payload.begin());
  return result;
}

Crazyradio::Crazyradio(std::unique_ptr<UsbTransport> usb, int device_index)
    : usb_(std::move(usb)), device_index_(device_index) {
  device_ = usb_->Open(kVendorId, kProductId, device_index);
  if (!device_) {
    const int radios = usb_->Count(kVendorId, kProductId);
    if (usb_->Count(kVendorId, kBootloaderProductId) > 0 && radios <= device_index) {
      throw LinkError(
          "Crazyradio is in its bootloader (USB 1915:0101), not the radio firmware (1915:7777); "
          "replug it or finish flashing it");
    }
    if (radios > 0) {
      throw LinkError("no Crazyradio with index " + std::to_string(device_index) + ": only " +
                      std::to_string(radios) + " found (USB 1915:7777)");
    }
    throw LinkError(
        "no Crazyradio found (USB 1915:7777); is it plugged in and do you have permission (udev "
        "rule)?");
  }
  bcd_ = device_->bcd_device();
  const double version = CflibVersion(bcd_);
  if (version < kMinFirmware) {
    throw LinkError("Crazyradio firmware " + firmware_version() + " (bcdDevice 0x" + Hex4(bcd_) +
                    ") is too old: 0.3 or newer is required");
  }
  SetDataRate(DataRate::k2M);
  SetChannel(kDefaultChannel);
  if (version >= kFullFirmware) {
    SetContinuousCarrier(false);
    SetAddress(kDefaultRadioAddress);
    SetPower(RadioPower::k0dBm);
    SetArc(kDefaultArc);
    SetArdBytes(32);
    SetAckEnabled(true);
  }
}

Crazyradio::~Crazyradio() = default;

std::string Crazyradio::firmware_version() const {
  char text[16];
  std::snprintf(text, sizeof text, "%x.%x", bcd_ >> 8, bcd_ & 0xFF);
  return text;
}

bool Crazyradio::supports_broadcast() const {
  const int major = bcd_ >> 8;
  const int minor = bcd_ & 0xFF;
  return (major == 0x99 && minor >= 0x55) || (major == 3 && minor >= 2);
}

void Crazyradio::Control(Request request, std::uint16_t value, std::span<const std::uint8_t> data) {
  device_->ControlOut(request, value, 0, data);
}

void Crazyradio::SetChannel(std::uint8_t channel) {
  if (channel > kMaxRadioChannel) {
    throw std::invalid_argument("radio channel " + std::to_string(channel) +
                                " out of range 0..125");
  }
  if (channel_ == channel) return;
  Control(kSetRadioChannel, channel);
  channel_ = channel;
}

void Crazyradio::SetDataRate(DataRate rate) {
  if (rate_ == rate) return;
  Control(kSetDataRate, static_cast<std::uint8_t>(rate));
  rate_ = rate;
}

void Crazyradio::SetAddress(std::uint64_t address) {
  if (address_ == address) return;
  std::array<std::uint8_t, 5> bytes{};
  for (std::size_t i = 0; i < bytes.size(); ++i) {
    bytes[i] = static_cast<std::uint8_t>(address >> (8 * (bytes.size() - 1 - i)));
  }
  Control(kSetRadioAddress, 0, bytes);
  address_ = address;
}

void Crazyradio::SetPower(RadioPower power) {
  if (power_ == power) return;
  Control(kSetRadioPower, static_cast<std::uint8_t>(power));
  power_ = power;
}

void Crazyradio::SetArc(std::uint8_t retries) {
  if (retries > 15) throw std::invalid_argument("ARC " + std::to_string(retries) + " > 15");
  if (arc_ == retries) return;
  Control(kSetRadioArc, retries);
  arc_ = retries;
}

void Crazyradio::SetArdBytes(std::uint8_t ack_payload_bytes) {
  if (ack_payload_bytes > kMaxRadioPayloadBytes) {
    throw std::invalid_argument("ACK payload length " + std::to_string(ack_payload_bytes) +
                                " > 32");
  }
  const auto ard = static_cast<std::uint8_t>(0x80 | ack_payload_bytes);
  if (ard_ == ard) return;
  Control(kSetRadioArd, ard);
  ard_ = ard;
}

void Crazyradio::SetAckEnabled(bool enabled) {
  if (ack_enabled_ == enabled) return;
  Control(kAckEnable, enabled ? 1 : 0);
  ack_enabled_ = enabled;
}

void Crazyradio::SetContinuousCarrier(bool enabled) {
  if (cont_carrier_ == enabled) return;
  Control(kSetContCarrier, enabled ? 1 : 0);
  cont_carrier_ = enabled;
}

void Crazyradio::CheckLength(std::span<const std::uint8_t> data) const {
  if (data.empty() || data.size() > kMaxRadioPayloadBytes) {
    throw std::invalid_argument("radio packet of " + std::to_string(data.size()) +
                                " bytes (must be 1..32)");
  }
}

RadioAck Crazyradio::SendPacket(std::span<const std::uint8_t> data) {
  CheckLength(data);
  // Firmware before 0.4 never had ACK configured and runs with its default, on.
  if (!ack_enabled_.value_or(true)) {
    throw std::invalid_argument("Crazyradio::SendPacket with ACK disabled");
  }
  device_->BulkOut(kEndpointOut, data, kUsbTimeout);
  std::array<std::uint8_t, 64> in{};
  const auto read = device_->BulkIn(kEndpointIn, in, kUsbTimeout);
  RadioAck ack = RadioAck::Parse(std::span<const std::uint8_t>(in.data(), read.value_or(0)));
  // A zero status means every retry was spent (cflib reports retry = arc then).
  if (!read || *read == 0 || in[0] == 0) {
    ack = RadioAck{};
    ack.retry_count = arc_.value_or(kDefaultArc);
  }
  return ack;
}

void Crazyradio::SendPacketNoAck(std::span<const std::uint8_t> data) {
  CheckLength(data);
  if (ack_enabled_.value_or(true)) {
    throw std::invalid_argument("Crazyradio::SendPacketNoAck with ACK enabled");
  }
  device_->BulkOut(kEndpointOut, data, kUsbTimeout);
}

}  // namespace skein::crtp
