test_id: O5
vehicle:
  name: 1983 Chevrolet Malibu
  r_ft: 3.34
  k_ft: 2.08
surface: pavement
source: Orlowski et al. 1985 test 5
synthetic: true
provenance:
  note: 'SYNTHETIC: reconstructed from the inputs and fitted parameters of Table 3
    of J. Funk, J. Wirth, E. Bonugli, R. Watson, A. Asay, "An Integrated Model of
    Rolling and Sliding in Rollover Crashes", SAE Technical Paper 2012-01-0605, 2012,
    with made-up sensor noise, impacts and instrument faults. Not measured data; the
    original time histories are not public.'
  generator: rollover synth
  generator_version: '2'
  seed: '20120605'
  table3_source: J. Funk, J. Wirth, E. Bonugli, R. Watson, A. Asay, "An Integrated
    Model of Rolling and Sliding in Rollover Crashes", SAE Technical Paper 2012-01-0605,
    2012
clock_origin_s: 0.0
roll_initiation:
  t_s: 0.0
  speed_mph: 32.0
  roll_rate_deg_s: 85.0
  roll_angle_rolls: 0.25
first_contact_s: 0.06
rest_distance_ft: 91.9
total_roll_rolls: 3.575
errors:
  distance_ft: 0.3281
  roll_angle_deg: 2.0
