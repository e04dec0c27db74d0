test_id: S4
vehicle:
  name: 1995 Nissan Pathfinder
  r_ft: 3.53
  k_ft: 2.26
surface: dirt
source: Stevens et al. 2011 test 4
synthetic: true
provenance:
  note: 'SYNTHETIC: reconstructed from the inputs and fitted parameters of Table 3
    of J. Funk, J. Wirth, E. Bonugli, R. Watson, A. Asay, "An Integrated Model of
    Rolling and Sliding in Rollover Crashes", SAE Technical Paper 2012-01-0605, 2012,
    with made-up sensor noise, impacts and instrument faults. Not measured data; the
    original time histories are not public.'
  generator: rollover synth
  generator_version: '2'
  seed: '20120612'
  table3_source: J. Funk, J. Wirth, E. Bonugli, R. Watson, A. Asay, "An Integrated
    Model of Rolling and Sliding in Rollover Crashes", SAE Technical Paper 2012-01-0605,
    2012
clock_origin_s: 1306954800.0
roll_initiation:
  t_s: 0.0
first_contact_s: 0.22
rest_distance_ft: 103.9
total_roll_rolls: 2.955
errors:
  distance_ft: 0.9843
