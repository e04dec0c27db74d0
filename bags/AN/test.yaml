test_id: AN
vehicle:
  name: 2003 Ford Explorer Sport
  r_ft: 3.66
  k_ft: 2.25
surface: pavement/dirt
source: Anderson et al. 2008 real world
synthetic: true
provenance:
  note: 'SYNTHETIC: reconstructed from the inputs and fitted parameters of Table 3
    of J. Funk, J. Wirth, E. Bonugli, R. Watson, A. Asay, "An Integrated Model of
    Rolling and Sliding in Rollover Crashes", SAE Technical Paper 2012-01-0605, 2012,
    with made-up sensor noise, impacts and instrument faults. Not measured data; the
    original time histories are not public.'
  generator: rollover synth
  generator_version: '2'
  seed: '20120616'
  table3_source: J. Funk, J. Wirth, E. Bonugli, R. Watson, A. Asay, "An Integrated
    Model of Rolling and Sliding in Rollover Crashes", SAE Technical Paper 2012-01-0605,
    2012
clock_origin_s: 0.0
roll_initiation:
  t_s: 0.0
  speed_mph: 54.0
  roll_rate_deg_s: 100.0
  roll_angle_rolls: 0.13
first_contact_s: 0.28
rest_distance_ft: 248.9
total_roll_rolls: 6.051
errors:
  distance_ft: 0.9843
