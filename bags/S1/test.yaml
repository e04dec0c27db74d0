test_id: S1
vehicle:
  name: 2001 Chevrolet Blazer
  r_ft: 3.55
  k_ft: 2.24
surface: pavement/dirt
source: Stevens et al. 2011 test 1
synthetic: true
provenance:
  note: 'SYNTHETIC: reconstructed from the inputs and fitted parameters of Table 3
    of J. Funk, J. Wirth, E. Bonugli, R. Watson, A. Asay, "An Integrated Model of
    Rolling and Sliding in Rollover Crashes", SAE Technical Paper 2012-01-0605, 2012,
    with made-up sensor noise, impacts and instrument faults. Not measured data; the
    original time histories are not public.'
  generator: rollover synth
  generator_version: '2'
  seed: '20120609'
  table3_source: J. Funk, J. Wirth, E. Bonugli, R. Watson, A. Asay, "An Integrated
    Model of Rolling and Sliding in Rollover Crashes", SAE Technical Paper 2012-01-0605,
    2012
clock_origin_s: 1306944000.0
roll_initiation:
  t_s: 0.0
first_contact_s: 0.26
rest_distance_ft: 265.0
total_roll_rolls: 8.941
errors:
  distance_ft: 0.9843
