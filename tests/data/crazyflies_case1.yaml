# Four simulated Crazyflies (skein-cfsim) for tests/data/uplink_case1.yaml at 1/20.
fileversion: 3
robots:
  cf1:
    enabled: true
    uri: udp://127.0.0.1:19950
    initial_position: [-0.4, 0.3, 0.0]
    type: cf21
  cf2:
    enabled: true
    uri: udp://127.0.0.1:19951
    initial_position: [-0.5, -0.3, 0.0]
    type: cf21
  cf3:
    enabled: true
    uri: udp://127.0.0.1:19952
    initial_position: [-0.8, 0.1, 0.0]
    type: cf21
  cf4:
    enabled: true
    uri: udp://127.0.0.1:19953
    initial_position: [-0.2, 0, 0.0]
    type: cf21
skein:
  scale: 0.05
  offset: [-0.6, 0, 1]
  rate_hz: 20
  geofence: {min: [-1, -1, 0], max: [1, 1, 2]}
  min_separation: 0.2
  tracking_bound: 0.1
