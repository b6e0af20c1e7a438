# A Marius-Hills-like skylight: Base 0 on the rim 40 m above the floor, Base 1 on the pit floor,
# and a winding lava tube with rubble running 420 m from the collapse chamber. 15 robots explore
# it as a connected bucket brigade and send a 1 MiB scan home after every hop.
name: lunar_pit
description: "Marius Hills-like pit: 40 m skylight into a 420 m winding lava tube, 15 robots, Case I"
seed: 7
body:
  name: moon
cave:
  generator: lava_tube
  length_m: 420.0
  width_m: 44.0
  resolution_m: 0.1
  ceiling_height_m: 12.0
  entrance_xy_m: [12.0, 22.0]
  skylight_depth_m: 40.0
  min_width_m: 5.0
  max_width_m: 11.0
  bend_amplitude_m: 9.0
  bend_wavelength_m: 110.0
  rubble_per_100m: 8.0
  rubble_min_radius_m: 0.3
  rubble_max_radius_m: 1.4
robots:
  count: 15
  hop_range_m: 7.0
  vision_radius_m: 6.0
  scan_duration_s: 30.0
  start_spacing_m: 0.8
comms:
  link_model: disk
  range_m: 20.0
  # Radio does not pass through rock -- the reason for the relay chain: a link whose straight line (plan
  # view) crosses a rock cell of the cave grid does not exist, for the mesh and for the planner alike.
  # --set comms.rock_model=none gives the paper's range-only test (§VI.C).
  rock_model: block
  rate_model: mcs        # the fastest IEEE 802.11 HT/VHT scheme each link's SNR closes (shannon: the upper bound)
  # Work-conserving OFDMA: only links whose sender has packets queued get resource units (a relay between
  # two packets leaves its units to the others). --set comms.scheduler=equal gives every link where a
  # message is present an equal share, used or not.
  scheduler: work_conserving
  # Whole messages hop by hop (store and forward of each 1 MiB scan, as a DTN bundle relay does; paper_case1
  # and lunar_pit_mirrors do the same). Case I never waits for a message, so exploration is the same under
  # any fidelity; --set comms.fidelity=burst pipelines the packets (the whole backlog of 15 relays re-planned
  # at every packet on the one band: about 14x the CPU here).
  fidelity: message
  data_product_bytes: 1048576
planner:
  mode: connected
  distance_step_m: 0.1
mission:
  duration_s: 172800.0
  max_iterations: 40
