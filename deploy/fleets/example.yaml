# A fleet file for skein-fleet (docs/distributed.md): the ground station on `gs`, the five
# UAVs of paper_arrow on two machines, a discovery server beside the ground station. Paths are
# on the hosts. Check it with: build/bin/skein-fleet --fleet deploy/fleets/example.yaml --mode ssh --dry-run
scenario: /opt/skein/deploy/scenarios/paper_arrow.yaml
run_id: 42
domain: 7
transport: /opt/skein/deploy/dds/discovery-server.xml   # pointed at 10.0.0.1:11811 (its comments)
qos: /opt/skein/deploy/qos/ideal.xml
clock: lockstep
security: /etc/skein/keys          # make_keys.sh OUTDIR: DIR/ground, DIR/uav<id>; omit: unsecured
bin_dir: /opt/skein/bin
agent_args: [--ground-timeout-s, "30"]
ground:
  host: gs
  out: /var/lib/skein/run42
  args: [--no-plots]
discovery_server: {host: gs, address: 10.0.0.1, port: 11811}
hosts:
  - {name: gs, ssh: ops@10.0.0.1, address: 10.0.0.1}
  - {name: wing-a, ssh: pilot@10.0.0.2, address: 10.0.0.2, uavs: [1, 2]}
  - {name: wing-b, ssh: pilot@10.0.0.3, address: 10.0.0.3, uavs: [3, 4, 5]}
