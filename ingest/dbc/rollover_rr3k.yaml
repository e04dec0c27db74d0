# Signal map for the project's RR3K high-range roll-rate sensor (rollover_rr3k.dbc).
# Each channel: message and signal in the DBC; sign (+1/-1) turns the signal into REP 103
# (x forward, roll positive right side down); optional rolling counter and status signals.
dbc: rollover_rr3k.dbc
roll_rate:
  message: RollRate
  signal: RollRate
  sign: 1
  counter: Counter
  status: Status
  status_ok: [0]
