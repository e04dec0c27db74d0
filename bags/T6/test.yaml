test_id: T6
vehicle:
  name: 1981 Dodge Challenger
  r_ft: 3.1
  k_ft: 2.01
surface: dirt
source: Thomas et al. 1989 test 6
synthetic: true
provenance:
  note: 'SYNTHETIC: reconstructed from the inputs and fitted parameters of Table 3
    of J. Funk, J. Wirth, E. Bonugli, R. Watson, A. Asay, "An Integrated Model of
    Rolling and Sliding in Rollover Crashes", SAE Technical Paper 2012-01-0605, 2012,
    with made-up sensor noise, impacts and instrument faults. Not measured data; the
    original time histories are not public.'
  generator: rollover synth
  generator_version: '2'
  seed: '20120607'
  table3_source: J. Funk, J. Wirth, E. Bonugli, R. Watson, A. Asay, "An Integrated
    Model of Rolling and Sliding in Rollover Crashes", SAE Technical Paper 2012-01-0605,
    2012
clock_origin_s: 0.0
roll_initiation:
  t_s: 0.0
  speed_mph: 29.0
  roll_rate_deg_s: 115.0
  roll_angle_rolls: 0.13
first_contact_s: 0.07
rest_distance_ft: 69.9
total_roll_rolls: 3.033
errors:
  distance_ft: 0.3281
  roll_angle_deg: 2.0
