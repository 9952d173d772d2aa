# As qos.yaml, over UDP instead of shared memory: for agents on different hosts or containers.
# Keys left out take the defaults of config/qos.yaml (schema: config/README.md, "QoS file").
domain_id: 42                 # DDS domain, 0..230
transport: udp                # UDPv4 only
discovery:
  mode: simple                # multicast SPDP discovery
security:
  enabled: true               # authenticated, access-controlled, encrypted (see qos.yaml)
