#pragma once
/// @file
/// Links and broadcasters over Crazyradios: each radio is opened once and shared by every link
/// on it (several Crazyflies on one dongle, told apart by address), as cflib's RadioManager does.

#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <vector>

#include "skein/crtp/link.h"
#include "skein/crtp/uri.h"
#include "skein/crtp/usb_transport.h"

namespace skein::crtp {

/// Opens Crazyradios by device index on demand and closes each when its last link or broadcaster
/// is destroyed. OpenLink("radio://...") uses Default(); tests make their own with a fake
/// transport. Thread-safe. Links may outlive the registry.
class RadioRegistry {
 public:
  /// Makes a transport for each radio opened (each radio owns its transport).
  using TransportFactory = std::function<std::unique_ptr<UsbTransport>()>;

  explicit RadioRegistry(TransportFactory factory);
  ~RadioRegistry();
  RadioRegistry(const RadioRegistry&) = delete;
  RadioRegistry& operator=(const RadioRegistry&) = delete;

  /// The process-wide registry on libusb.
  static RadioRegistry& Default();

  /// A link to the Crazyflie at uri.address on uri.channel/rate through radio uri.device_index.
  /// Nothing is sent yet: safelink is negotiated on the first Send()/Receive() (10 tries, as
  /// cflib; if the Crazyflie answers without echoing, the link runs without safelink; if it does
  /// not answer at all, the next call tries again). Before every transfer the radio is switched
  /// to this link's address, channel and rate, and ACK on, one vendor request per changed value.
  /// @throws LinkError if the radio cannot be opened (see Crazyradio).
  std::unique_ptr<Link> OpenLink(const RadioUri& uri, const LinkOptions& options = {});

  /// One no-ACK transfer per distinct (device, channel, rate) among `uris`, to address
  /// FFE7E7E7E7. ACK is switched back on lazily by the next link transfer.
  /// @throws LinkError if a radio cannot be opened or its firmware cannot broadcast (see
  ///   Crazyradio::supports_broadcast).
  std::unique_ptr<Broadcaster> OpenBroadcast(const std::vector<RadioUri>& uris);

  /// Radios currently open.
  int num_open_radios() const;

  /// One radio and the mutex held around each transfer on it (defined in radio_link.cc).
  struct SharedRadio;

 private:
  // Shared by the links and broadcasters on a device: it closes with the last of them, and none
  // of them owns the others (cflib RadioManager / _SharedRadio).
  std::shared_ptr<SharedRadio> Acquire(int device_index);

  TransportFactory factory_;
  mutable std::mutex mutex_;
  std::map<int, std::weak_ptr<SharedRadio>> radios_;
};

}  // namespace skein::crtp
