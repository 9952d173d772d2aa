# Per-host overrides of this companion computer, read by skein-agent --host-config (the
# skein-agent@ unit passes this file). Every key is optional; an empty file overrides nothing.
#
# id: 3                            # this UAV's agent id; skein-agent@3 must then say the same
# interface: wlan0                 # DDS over UDP only on this interface (name or IPv4 address)
# discovery_server: 192.168.1.10   # a Fast DDS discovery server, a.b.c.d[:port] (default 11811)
