# deep_tube with relay bases instead of the mirror trail: a base every 300 m of depth, wired back to Base 1.
# A front team of 17 robots (a chain across one spacing, an explorer and a spare) explores; the other robots
# wait parked in reserve, the robots behind each new base hand their data on and join it, and parked robots
# roll forward over the mapped floor when the front needs them (relays.bases.strategy: reserve; the earlier
# strategy, every robot exploring and the released ones hopping forward, is strategy: fly_forward).
# The cable is powered (relays.bases.power: cable): a copper pair beside the fibre feeds every relay base's
# charger from the surface at Base 1, the reserve follows the bases (reserve_follow: the robots a base frees and
# up to 20 more park next to the newest base and charge there) and front robots at 15 Wh or less go back to it
# to charge. The robots carry rechargeable lithium-ion cells (0.2 kg at 250 Wh/kg: 50 Wh) instead of the
# primary 100 Wh: a robot that ends at the far end rolls most of 5 km (83 Wh at 16.7 Wh/km), more than a
# primary cell can spare. The pair is fed at 1 kV: at 5 km of AWG 30 (3,386 ohm of loop) 400 V delivers at most
# 11.8 W (V^2 / 4R), less than the survival draw of the front team alone (17 x 0.5 W); 1 kV delivers 73.8 W
# (`spherex-des budget power --scenario benchmarks/scenarios/deep_tube_bases.yaml --length-m 5000`).
# Where the chain cannot stretch (a bend where rock blocks the radio) and the front stands 100 m or more beyond
# the last base, the next base is laid there (lay_when_stalled), and a robot low on energy goes back to charge
# only where the chain can do without it (retire_keeps_chain).
# No iteration limit that matters: the run ends when the tube is mapped, when no robot can move any more or at
# the time limit.
name: deep_tube_bases
description: "Scale: 5 km lunar lava tube at 0.5 m, 200 robots, a relay base every 300 m, robot losses"
seed: 11
body:
  name: moon
cave:
  generator: lava_tube
  length_m: 5000.0
  width_m: 44.0
  resolution_m: 0.5   # 10 000 x 88 cells: the 5 km map stays at a few MB
  ceiling_height_m: 12.0
  entrance_xy_m: [12.0, 22.0]
  skylight_depth_m: 40.0
  min_width_m: 5.0
  max_width_m: 11.0
  bend_amplitude_m: 9.0
  bend_wavelength_m: 110.0
  rubble_per_100m: 4.0
  rubble_min_radius_m: 0.3
  rubble_max_radius_m: 1.4
robots:
  count: 200
  hop_range_m: 7.0
  vision_radius_m: 6.0
  scan_duration_s: 30.0
  start_spacing_m: 0.8
  battery_kind: rechargeable   # lithium-ion, 250 Wh/kg x 0.2 kg = 50 Wh (docs/design-relays.md, "Which cell")
comms:
  link_model: disk
  range_m: 20.0
  rate_model: shannon    # Table II: B log2(1 + SNR), capped so that Eb/N0 >= 10 dB
  data_product_bytes: 1048576
  # a 5 km tube is many collision domains: links whose radios are farther apart than 1.78 x 20 m (or behind
  # rock) reuse the band (docs/design-comms.md, "Spatial reuse")
  collision_domain: interference
  # rock between two radios removes the link (and its interference), as in every bundled scenario
  rock_model: block
  # whole messages: the 1 MiB scans of 200 robots keep thousands of messages in flight on the one shared band,
  # and the burst engine re-plans packet trains over all of them (62 ms of CPU a hop here, against 26 ms)
  fidelity: message
planner:
  mode: connected
  distance_step_m: 0.5
mission:
  duration_s: 2592000.0   # 30 days: the robots' propellant and batteries end the run first
  max_iterations: 5000
relays:
  bases:
    enabled: true
    trigger: distance
    spacing_m: 300.0
    delivery: carried
    strategy: reserve
    power: cable
    power_feed_v: 1000.0   # assumed: 1 kV DC (in vacuum the enamel, not the air, insulates the pair)
    reserve_follow: true
    retire_energy_wh: 15.0
    # a low robot retires only where the chain can do without it (no relay the chain needs, not the chain's end):
    # retiring relays cut the front off and the brigade walked it back behind a bend (design-relays.md)
    retire_keeps_chain: true
    # a front that cannot advance 100 m or more beyond the last base lays the next base where it stands
    lay_when_stalled: true
    min_spacing_m: 100.0
    max_bases: 40   # bases laid at stalls come closer than spacing_m: 28 in the 5 km run
faults:
  - {kind: robot_loss, robot: 17, t_s: 3600.0}
  - {kind: robot_loss, robot: 90, t_s: 7200.0}
  - {kind: robot_loss, robot: 150, t_s: 14400.0}
