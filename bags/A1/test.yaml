test_id: A1
vehicle:
  name: 1996 Oldsmobile Bravada
  r_ft: 3.47
  k_ft: 2.3
surface: dirt/pavement
source: Asay and Woolley 2010 test 1
synthetic: true
provenance:
  note: 'SYNTHETIC: reconstructed from the inputs and fitted parameters of Table 3
    of J. Funk, J. Wirth, E. Bonugli, R. Watson, A. Asay, "An Integrated Model of
    Rolling and Sliding in Rollover Crashes", SAE Technical Paper 2012-01-0605, 2012,
    with made-up sensor noise, impacts and instrument faults. Not measured data; the
    original time histories are not public.'
  generator: rollover synth
  generator_version: '2'
  seed: '20120613'
  table3_source: J. Funk, J. Wirth, E. Bonugli, R. Watson, A. Asay, "An Integrated
    Model of Rolling and Sliding in Rollover Crashes", SAE Technical Paper 2012-01-0605,
    2012
clock_origin_s: 1306958400.0
roll_initiation:
  t_s: 0.0
  speed_mph: 55.0
  roll_rate_deg_s: 360.0
  roll_angle_rolls: 0.17
first_contact_s: 0.44
rest_distance_ft: 267.6
total_roll_rolls: 10.573
errors:
  distance_ft: 0.9843
