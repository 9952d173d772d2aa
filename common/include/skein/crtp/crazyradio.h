#pragma once
/// @file
/// Driver for the Crazyradio PA / 2.0 USB dongle (nRF24 PTX): vendor requests, one packet out
/// with its ACK back, and no-ACK broadcast (crazyradio-firmware usb_radio_protocol.md, cflib
/// cflib/drivers/crazyradio.py, crazyflie-link-cpp src/Crazyradio.cpp). Not thread-safe.

#include <array>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>

#include "skein/crtp/uri.h"
#include "skein/crtp/usb_transport.h"

namespace skein::crtp {

/// Radio output power; the values are what SET_RADIO_POWER takes.
enum class RadioPower : std::uint8_t {
  kMinus18dBm = 0,
  kMinus12dBm = 1,
  kMinus6dBm = 2,
  k0dBm = 3
};

/// What the radio reports after one transfer: the status byte and the ACK payload.
struct RadioAck {
  bool ack = false;              ///< status bit 0: the receiver ACKed
  bool power_detector = false;   ///< status bit 1
  std::uint8_t retry_count = 0;  ///< status bits 7..4: hardware retransmissions (ARC) used
  std::array<std::uint8_t, 32> payload{};  ///< the ACK payload (downlink data), up to 32 bytes
  std::size_t payload_size = 0;

  std::span<const std::uint8_t> data() const { return {payload.data(), payload_size}; }

  /// Decodes an EP 0x81 read: `[status][ACK payload]`. An empty read is "no ACK".
  static RadioAck Parse(std::span<const std::uint8_t> in);
};

class Crazyradio {
 public:
  static constexpr std::uint16_t kVendorId = 0x1915;
  static constexpr std::uint16_t kProductId = 0x7777;
  static constexpr std::uint16_t kBootloaderProductId = 0x0101;
  /// Vendor requests (bmRequestType 0x40, wIndex 0).
  enum Request : std::uint8_t {
    kSetRadioChannel = 0x01,
    kSetRadioAddress = 0x02,
    kSetDataRate = 0x03,
    kSetRadioPower = 0x04,
    kSetRadioArd = 0x05,
    kSetRadioArc = 0x06,
    kAckEnable = 0x10,
    kSetContCarrier = 0x20,
  };
  static constexpr std::uint8_t kEndpointOut = 0x01;
  static constexpr std::uint8_t kEndpointIn = 0x81;
  /// Radio packets are 1..32 bytes (nRF24 payload).
  static constexpr std::size_t kMaxRadioPayloadBytes = 32;
  /// ARD by ACK payload length: bit 7 set, 32 bytes (the firmware default 0xA0).
  static constexpr std::uint8_t kArdAckPayload32 = 0x80 | 32;
  static constexpr std::uint8_t kDefaultArc = 3;
  static constexpr int kDefaultChannel = 2;
  /// Each USB transfer gives up after this; a timed-out IN read counts as "no ACK".
  static constexpr std::chrono::milliseconds kUsbTimeout{100};

  /// Opens the `device_index`-th Crazyradio and applies cflib's defaults in its order: 2M,
  /// channel 2, and with firmware >= 0.4 continuous carrier off, address E7E7E7E7E7, 0 dBm,
  /// ARC 3, ARD 0xA0 (32-byte ACK payload), ACK on.
  /// @throws LinkError if none is attached ("no Crazyradio found (USB 1915:7777); ..."), if it is
  ///   in its bootloader (1915:0101), or if its firmware is older than 0.3.
  Crazyradio(std::unique_ptr<UsbTransport> usb, int device_index);
  ~Crazyradio();
  Crazyradio(const Crazyradio&) = delete;
  Crazyradio& operator=(const Crazyradio&) = delete;

  /// bcdDevice, 0xMMmm.
  std::uint16_t firmware_bcd() const { return bcd_; }
  /// As cflib prints it: the two bytes in hex, "0.53", "99.55", "3.2".
  std::string firmware_version() const;
  /// crazyflie-link-cpp's rule: Crazyradio PA firmware 99.55+ or Crazyradio 2.0 firmware 3.2+.
  bool supports_broadcast() const;
  int device_index() const { return device_index_; }

  // Each setter sends its vendor request only when the value differs from the last one sent
  // (cflib's current_channel/current_address), so switching between Crazyflies costs one
  // request per changed setting.
  void SetChannel(std::uint8_t channel);
  void SetDataRate(DataRate rate);
  /// 40-bit address, sent as 5 bytes most significant first.
  void SetAddress(std::uint64_t address);
  void SetPower(RadioPower power);
  void SetArc(std::uint8_t retries);
  void SetArdBytes(std::uint8_t ack_payload_bytes);
  void SetAckEnabled(bool enabled);
  void SetContinuousCarrier(bool enabled);

  /// Sends 1..32 bytes and reads the status + ACK payload (ACK must be enabled). A timed-out or
  /// empty read, or a zero status byte, is "no ACK" with retry_count = ARC (as cflib).
  /// @throws LinkError on a USB error; std::invalid_argument on a bad length or ACK disabled.
  RadioAck SendPacket(std::span<const std::uint8_t> data);
  /// Sends 1..32 bytes with no IN read (ACK must be disabled).
  void SendPacketNoAck(std::span<const std::uint8_t> data);

 private:
  void Control(Request request, std::uint16_t value, std::span<const std::uint8_t> data = {});
  void CheckLength(std::span<const std::uint8_t> data) const;

  // The transport outlives the device (members are destroyed in reverse order).
  std::unique_ptr<UsbTransport> usb_;
  std::unique_ptr<UsbDevice> device_;
  int device_index_;
  std::uint16_t bcd_ = 0;
  // Last values sent; nullopt until sent once.
  std::optional<std::uint8_t> channel_;
  std::optional<DataRate> rate_;
  std::optional<std::uint64_t> address_;
  std::optional<RadioPower> power_;
  std::optional<std::uint8_t> arc_;
  std::optional<std::uint8_t> ard_;
  std::optional<bool> ack_enabled_;
  std::optional<bool> cont_carrier_;
};

}  // namespace skein::crtp
