# Scale case: 5 km of lunar lava tube mapped at 0.5 m, 200 robots as one bucket brigade, a mirror trail
# and robot losses on the way. The coarse grid keeps the map and the ray casts affordable; the cost
# that grows is the transport backlog (every robot sends a 1 MiB scan after each hop).
name: deep_tube
description: "Scale: 5 km lunar lava tube at 0.5 m, 200 robots, mirror trail, scheduled robot losses"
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
comms:
  link_model: disk
  range_m: 20.0
  rate_model: shannon    # Table II: B log2(1 + SNR), capped so that Eb/N0 >= 10 dB
  data_product_bytes: 1048576
  # a 5 km tube is many collision domains: links whose radios are farther apart than 1.78 x 20 m (or behind
  # rock) reuse the band (docs/design-comms.md, "Spatial reuse")
  collision_domain: interference
planner:
  mode: connected
  distance_step_m: 0.5
mission:
  duration_s: 172800.0
  max_iterations: 10
relays:
  enabled: true
  mirrors_per_robot: 4
  policy: chain
  site: periscope
  mirror_shape: flat
  mirror_mass_kg: 0.1
  mirror_area_m2: 0.0225
  reflectivity: 0.9
  dust_loss_fraction: 0.02
  pointing_error_mrad: 0.5
  mount_height_m: 0.3
  entrance_mirror_area_m2: 1.0
  source: laser
  laser_power_w: 50.0
  laser_divergence_mrad: 0.1
  laser_aperture_radius_m: 0.01
  # Marius Hills (14 N) two lunar days after sunrise: the Sun climbs about 12 degrees a day
  sun_schedule:
    - {t_s: 0.0, elevation_deg: 48.0}
    - {t_s: 172800.0, elevation_deg: 72.0}
  sun_azimuth_deg: 90.0
  skylight_radius_m: 30.0
  placement_duration_s: 60.0
  placement_power_w: 5.0
  cell_area_m2: 0.02
  cell_efficiency: 0.28
  optical_rate_bps: 1000000.0
faults:
  - {kind: robot_loss, robot: 17, t_s: 3600.0}
  - {kind: robot_loss, robot: 90, t_s: 7200.0}
  - {kind: robot_loss, robot: 150, t_s: 14400.0}
