"""The paper's reference scales: bell diameter d0, period T and the decision interval T/4."""

D0 = 0.1
PERIOD = 2.0
QUARTER = PERIOD / 4
