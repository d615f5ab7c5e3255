# An example deployment manifest for `shoal up` and `shoal compose`, made of shell commands so
# it runs anywhere. Try:
#   shoal up -f deploy/manifests/example.yaml --var MESSAGE=hi     (Ctrl-C to tear down)
#   shoal up -f deploy/manifests/example.yaml -d; shoal ps; shoal logs -f; shoal down
#   shoal compose -f deploy/manifests/example.yaml -o /tmp/docker-compose.yml --var MESSAGE=hi
#
# Keys of a service (see deploy/include/shoal/deploy/manifest.hpp):
#   name           letters, digits, '_', '.', '-'; with replicas > 1 instances are <name>-<replica>
#   binary         absolute, or relative to the bin dir (bin_dir below, --bin-dir, or the
#                  directory of `shoal`); a bare name not found there is looked up on PATH
#   args, env      may use ${REPLICA} ${INSTANCE} ${DOMAIN_ID} ${RUN_DIR} ${SEED} ${SOURCE_DIR}
#                  and any --var KEY=VALUE; $$ is a literal $
#   replicas       >= 1 (default 1)
#   restart        no (default) | on-failure | always, with max_restarts (default 3)
#   order          start order (default 0): lower first, equal orders start together
#   start_delay_s  wait after the previous order has started (default 0)
# Every instance also gets SHOAL_DOMAIN_ID, SHOAL_RUN_DIR, SHOAL_INSTANCE and, unless its env
# sets one, CYCLONEDDS_URI (the loopback config in deploy/).
services:
  - name: leader
    binary: /bin/sh
    args: [-c, 'echo "leader on domain ${DOMAIN_ID}, seed ${SEED}"; exec sleep 3600']
    order: 0

  - name: follower
    binary: /bin/sh
    replicas: 6
    args: [-c, 'echo "${INSTANCE} (replica ${REPLICA}) says ${MESSAGE}"; exec sleep 3600']
    env:
      FOLLOWER_ID: "${REPLICA}"
    restart: on-failure
    max_restarts: 3
    order: 1
    start_delay_s: 0.2

  - name: heartbeat
    binary: sh
    args: [-c, 'while :; do echo "tick $$(date +%T)"; sleep 5; done']
    restart: always
    max_restarts: 10
    order: 2
