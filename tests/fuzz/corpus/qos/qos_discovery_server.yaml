# As qos.yaml, over UDP with a Fast DDS discovery server instead of multicast discovery (for
# networks without multicast). Start the server first:
#   fast-discovery-server -i 0 -l 127.0.0.1 -p 11811
# Keys left out take the defaults of config/qos.yaml (schema: config/README.md, "QoS file").
domain_id: 42                 # DDS domain, 0..230
transport: udp                # discovery servers are reached over UDPv4
discovery:
  mode: server                # every process is a client of the server below
  server: 127.0.0.1           # IPv4 address of the discovery server
  port: 11811                 # its UDP port, 1..65535
  server_id: 0                # its id, as in `fast-discovery-server -i 0`, 0..255
