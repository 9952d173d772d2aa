# DDS settings shared by every skein process on a host (agents, ground station, netem, tools):
# the domain, the transports, discovery and the QoS of each topic. Schema: config/README.md
# ("QoS file"). Every key is optional; the values below are the defaults of
# skein::config::DdsSettings (common/include/skein/config/qos.h), except domain_id.
domain_id: 42                 # DDS domain, 0..230; all processes of one swarm must agree
transport: shm                # shm | udp | both | xml (xml: transports from the XML profile)
discovery:
  mode: simple                # simple (multicast SPDP) | server (Fast DDS discovery server)
  server: 127.0.0.1           # IPv4 address of the discovery server (mode: server)
  port: 11811                 # UDP port of the discovery server, 1..65535
  server_id: 0                # the server's id, as in `fast-discovery-server -i 0`, 0..255
lease_duration: 3.0           # s > 0; a peer silent this long is unmatched (dead agent)
deadline_factor: 3.0          # DEADLINE of state and link samples = factor * sigma, > 0
lifespan: t_m                 # LIFESPAN of state and link samples: t_m (the swarm's delay
                              # bound) or seconds > 0; older samples are dropped
profiles_file: ""             # optional Fast DDS XML profiles file; relative to this file
security:                     # DDS Security (authentication, access control, encryption)
  enabled: true               # false (or `security: off`) only to debug: every process warns
  pki_dir: ""                 # "": $SKEIN_PKI_DIR, else $XDG_DATA_HOME/skein/pki, else
                              # ~/.local/share/skein/pki; made by skein-pki (the launcher runs it)
topics:                       # reliability: best_effort | reliable; durability: volatile |
                              # transient_local; history: keep_all | KEEP_LAST depth >= 1
  state: {reliability: reliable, durability: volatile, history: 64}         # agent states
  link_sample: {reliability: reliable, durability: volatile, history: 256}  # link draws
  link_status: {reliability: reliable, durability: volatile, history: 64}   # link up/down
  mission: {reliability: reliable, durability: transient_local, history: 1} # must stay so
  clock: {reliability: reliable, durability: volatile, history: 16}         # step clock
  netem_config: {reliability: reliable, durability: transient_local, history: 1}  # netem
