#pragma once
/// @file
/// The DDS settings of a deployment (config/qos.yaml): domain, transports, discovery, and the
/// QoS per topic. Plain data plus its YAML loader; the Fast DDS objects are built in skein/dds.

#include <cstdint>
#include <string>

namespace skein::config {

/// QoS of one topic.
struct TopicQos {
  enum class Reliability { kBestEffort, kReliable };
  enum class Durability { kVolatile, kTransientLocal };
  Reliability reliability = Reliability::kReliable;
  Durability durability = Durability::kVolatile;
  bool keep_all = false;   ///< KEEP_ALL history instead of KEEP_LAST(depth)
  int history_depth = 16;  ///< KEEP_LAST depth, >= 1
};

/// The largest DDS domain id skein accepts: 230, which every vendor's DDS Security documents take
/// (Cyclone DDS 0.10 refuses a governance or permissions file naming 231 or 232), below the 232 of
/// the default RTPS port mapping (PB 7400 + DG 250 * id + offsets must stay below 65536).
inline constexpr int kMaxDomainId = 230;

/// DDS Security (Fast DDS builtin plugins PKI-DH, Access-Permissions, AES-GCM-GMAC) and where the
/// credentials are. The PKI (made by skein-pki) holds ca.pem, governance.p7s and, per identity,
/// <identity>/cert.pem, key.pem and permissions.p7s.
struct SecuritySettings {
  bool enabled = true;  ///< false only for debugging: every process then warns at start-up
  /// The PKI directory; "" means DefaultPkiDir() at the time the participant is created. The
  /// loader resolves a relative path against the QoS file's directory.
  std::string pki_dir;
  /// The identity whose certificate the participant presents; "" means its participant name.
  /// Not a YAML key: only a test tool (skein-inject) presents another process's identity.
  std::string identity;
};

/// $SKEIN_PKI_DIR if set and not empty, else $XDG_DATA_HOME/skein/pki, else
/// $HOME/.local/share/skein/pki (outside any repository: the CA's key must not be committed).
std::string DefaultPkiDir();

/// Everything DDS-related that a process needs, the same file for all processes on a host.
struct DdsSettings {
  enum class Transport { kShm, kUdp, kBoth, kXml };
  enum class Discovery { kSimple, kServer };

  int domain_id = 0;                      ///< 0..kMaxDomainId
  Transport transport = Transport::kShm;  ///< kXml: take transports from the XML profile
  Discovery discovery = Discovery::kSimple;
  std::string server_address = "127.0.0.1";  ///< discovery server (kServer)
  int server_port = 11811;
  int server_id = 0;              ///< fast-discovery-server -i N
  double lease_duration_s = 3.0;  ///< how soon a dead peer is unmatched
  double deadline_factor = 3.0;   ///< DEADLINE = factor * sigma on state and link samples
  /// LIFESPAN of state and link samples [s]; negative means "equal to the swarm's t_m".
  double lifespan_s = -1.0;
  std::string
      profiles_file;  ///< optional Fast DDS XML; env FASTRTPS_DEFAULT_PROFILES_FILE also works
  SecuritySettings security;
  /// UDPv4 only on this interface (a name such as wlan0, or its IPv4 address); "" = all. Not a
  /// QoS file key: it is per host (HostConfig, skein/config/host.h).
  std::string udp_interface;

  TopicQos state{TopicQos::Reliability::kReliable, TopicQos::Durability::kVolatile, false, 64};
  TopicQos link_sample{TopicQos::Reliability::kReliable, TopicQos::Durability::kVolatile, false,
                       256};
  TopicQos link_status{TopicQos::Reliability::kReliable, TopicQos::Durability::kVolatile, false,
                       64};
  TopicQos mission{TopicQos::Reliability::kReliable, TopicQos::Durability::kTransientLocal, false,
                   1};
  TopicQos clock{TopicQos::Reliability::kReliable, TopicQos::Durability::kVolatile, false, 16};
  TopicQos netem_config{TopicQos::Reliability::kReliable, TopicQos::Durability::kTransientLocal,
                        false, 1};
};

/// Reads config/qos.yaml-style files. Errors are ConfigError (skein/config/load.h) naming the file,
/// line, column and key path. The mission topic must stay reliable and transient-local.
DdsSettings LoadDdsSettings(const std::string& path);
DdsSettings ParseDdsSettings(const std::string& yaml_text, const std::string& source_name);

}  // namespace skein::config
