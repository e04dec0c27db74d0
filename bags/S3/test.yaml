test_id: S3
vehicle:
  name: 1997 Ford Explorer Sport
  r_ft: 3.66
  k_ft: 2.27
surface: dirt
source: Stevens et al. 2011 test 3
synthetic: true
provenance:
  note: 'SYNTHETIC: reconstructed from the inputs and fitted parameters of Table 3
    of J. Funk, J. Wirth, E. Bonugli, R. Watson, A. Asay, "An Integrated Model of
    Rolling and Sliding in Rollover Crashes", SAE Technical Paper 2012-01-0605, 2012,
    with made-up sensor noise, impacts and instrument faults. Not measured data; the
    original time histories are not public.'
  generator: rollover synth
  generator_version: '2'
  seed: '20120611'
  table3_source: J. Funk, J. Wirth, E. Bonugli, R. Watson, A. Asay, "An Integrated
    Model of Rolling and Sliding in Rollover Crashes", SAE Technical Paper 2012-01-0605,
    2012
clock_origin_s: 1306951200.0
roll_initiation:
  t_s: 0.0
first_contact_s: 0.25
rest_distance_ft: 91.7
total_roll_rolls: 3.579
errors:
  distance_ft: 0.9843
