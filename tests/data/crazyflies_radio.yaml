# One Crazyflie on a Crazyradio: on a machine without a radio the ground station must say so.
robots:
  cf1:
    enabled: true
    uri: radio://0/80/2M/E7E7E7E701
    initial_position: [0.0, 0.0, 0.0]
