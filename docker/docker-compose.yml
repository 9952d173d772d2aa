# skein swarm of 4 agents for docker-compose (1.29+), written by docker/compose-swarm.py;
# regenerate, do not edit: docker/compose-swarm.py --config config/paper_switching_tau2.yaml -o FILE
# DDS Security on: the pki service makes the PKI once into the volume pki;
# one bridge network: UDP (shared memory does not cross containers).
# Run: SKEIN_IMAGE=skein:latest docker-compose -f THIS up; the summary JSON is the last line of
# `docker logs $(docker-compose -f THIS ps -q ground) 2>/dev/null`; recordings: volume recordings.
services:
  pki:
    image: ${SKEIN_IMAGE:-skein:latest}
    command: [skein-pki, --dir, /var/lib/skein/pki, --agents, '4', --quiet]
    volumes:
    - ../config:/opt/skein/config:ro
    - pki:/var/lib/skein/pki
    network_mode: none
    stop_grace_period: 20s
  netem:
    image: ${SKEIN_IMAGE:-skein:latest}
    command: [skein-netem, --config, /opt/skein/config/paper_switching_tau2.yaml, --qos, /opt/skein/config/qos_udp.yaml,
      --mode, realtime, --stats-json, /var/lib/skein/recordings/netem.json]
    volumes:
    - ../config:/opt/skein/config:ro
    - pki:/var/lib/skein/pki:ro
    - recordings:/var/lib/skein/recordings
    networks:
    - swarm
    depends_on:
      pki:
        condition: service_completed_successfully
    stop_grace_period: 20s
  agent_1:
    image: ${SKEIN_IMAGE:-skein:latest}
    command: [skein-agent, --config, /opt/skein/config/paper_switching_tau2.yaml, --qos, /opt/skein/config/qos_udp.yaml,
      --mode, realtime, --id, '1', --stats-json, /var/lib/skein/recordings/agent_1.json]
    volumes:
    - ../config:/opt/skein/config:ro
    - pki:/var/lib/skein/pki:ro
    - recordings:/var/lib/skein/recordings
    networks:
    - swarm
    depends_on:
      pki:
        condition: service_completed_successfully
    stop_grace_period: 20s
  agent_2:
    image: ${SKEIN_IMAGE:-skein:latest}
    command: [skein-agent, --config, /opt/skein/config/paper_switching_tau2.yaml, --qos, /opt/skein/config/qos_udp.yaml,
      --mode, realtime, --id, '2', --stats-json, /var/lib/skein/recordings/agent_2.json]
    volumes:
    - ../config:/opt/skein/config:ro
    - pki:/var/lib/skein/pki:ro
    - recordings:/var/lib/skein/recordings
    networks:
    - swarm
    depends_on:
      pki:
        condition: service_completed_successfully
    stop_grace_period: 20s
  agent_3:
    image: ${SKEIN_IMAGE:-skein:latest}
    command: [skein-agent, --config, /opt/skein/config/paper_switching_tau2.yaml, --qos, /opt/skein/config/qos_udp.yaml,
      --mode, realtime, --id, '3', --stats-json, /var/lib/skein/recordings/agent_3.json]
    volumes:
    - ../config:/opt/skein/config:ro
    - pki:/var/lib/skein/pki:ro
    - recordings:/var/lib/skein/recordings
    networks:
    - swarm
    depends_on:
      pki:
        condition: service_completed_successfully
    stop_grace_period: 20s
  agent_4:
    image: ${SKEIN_IMAGE:-skein:latest}
    command: [skein-agent, --config, /opt/skein/config/paper_switching_tau2.yaml, --qos, /opt/skein/config/qos_udp.yaml,
      --mode, realtime, --id, '4', --stats-json, /var/lib/skein/recordings/agent_4.json]
    volumes:
    - ../config:/opt/skein/config:ro
    - pki:/var/lib/skein/pki:ro
    - recordings:/var/lib/skein/recordings
    networks:
    - swarm
    depends_on:
      pki:
        condition: service_completed_successfully
    stop_grace_period: 20s
  ground:
    image: ${SKEIN_IMAGE:-skein:latest}
    command: [skein-ground, --config, /opt/skein/config/paper_switching_tau2.yaml, --qos, /opt/skein/config/qos_udp.yaml,
      --mode, realtime, --json, --stats-json, /var/lib/skein/recordings/ground.json, --expect-readers, '5']
    volumes:
    - ../config:/opt/skein/config:ro
    - pki:/var/lib/skein/pki:ro
    - recordings:/var/lib/skein/recordings
    networks:
    - swarm
    depends_on:
      pki:
        condition: service_completed_successfully
    stop_grace_period: 20s
volumes:
  recordings: {}
  pki: {}
networks:
  swarm: {}
