parameterization: principal
parameters: example
rider: True
description: |
  Another parameterization, which bikecore does not read.
values:
  alphaD: 1.17
  c: 0.07
  g: 9.81
  lam: 0.35
  mD: 9.9
