# Signal map for the OxTS RT-series default CAN layout (oxts_rt.dbc).
# AngRateX clips at +-327.67 deg/s. VelForward is the INS speed: CG speed before trip only.
# AngleRoll is not mapped: in a rollover it is integrated from the same clipping gyro.
dbc: oxts_rt.dbc
roll_rate:
  message: RateVehicle
  signal: AngRateX
  sign: 1
gps_speed:
  message: VelocityLevel
  signal: VelForward
  sign: 1
