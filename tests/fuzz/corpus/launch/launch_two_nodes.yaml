# Two nodes (processes) on loopback: a ticker publishing IMU samples, a relay republishing them.
vehicle: testcar
domain: 0            # tests set FUSION_DOMAIN_ID
components:
  ticker:
    type: example_ticker
    parameters:
      rate_hz: 50
  relay:
    type: example_relay
    parameters:
      frame_id: relayed
    topics:
      in: imu
      out: imu_relayed
nodes:
  source:
    components: [ticker]
  sink:
    components: [relay]
