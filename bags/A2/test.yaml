test_id: A2
vehicle:
  name: 1991 Isuzu Rodeo
  r_ft: 3.61
  k_ft: 2.28
surface: dirt
source: Asay and Woolley 2010 test 2
synthetic: true
provenance:
  note: 'SYNTHETIC: reconstructed from the inputs and fitted parameters of Table 3
    of J. Funk, J. Wirth, E. Bonugli, R. Watson, A. Asay, "An Integrated Model of
    Rolling and Sliding in Rollover Crashes", SAE Technical Paper 2012-01-0605, 2012,
    with made-up sensor noise, impacts and instrument faults. Not measured data; the
    original time histories are not public.'
  generator: rollover synth
  generator_version: '2'
  seed: '20120614'
  table3_source: J. Funk, J. Wirth, E. Bonugli, R. Watson, A. Asay, "An Integrated
    Model of Rolling and Sliding in Rollover Crashes", SAE Technical Paper 2012-01-0605,
    2012
clock_origin_s: 1306962000.0
roll_initiation:
  t_s: 0.0
  speed_mph: 46.0
first_contact_s: 0.42
rest_distance_ft: 185.8
total_roll_rolls: 7.043
errors:
  distance_ft: 0.9843
