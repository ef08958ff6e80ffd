# The two-node vehicle spread over two hosts: `source` on 10.200.0.1, `sink` on 10.200.0.2.
# The addresses exist only inside the network namespaces that tests/system/two_hosts.sh makes.
# Shared memory is off: these stand for separate machines.
vehicle: testcar
components:
  ticker:
    type: example_ticker
    parameters: {rate_hz: 50}
  relay:
    type: example_relay
    parameters: {frame_id: relayed}
nodes:
  source:
    components: [ticker]
    transport:
      shared_memory: false
      interfaces: [10.200.0.1]
      initial_peers: [10.200.0.2]
  sink:
    components: [relay]
    transport:                       # also on loopback, so a local `fusion echo` can listen
      shared_memory: false
      interfaces: [10.200.0.2, 127.0.0.1]
      initial_peers: [10.200.0.1, 127.0.0.1]
