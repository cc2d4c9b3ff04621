how: grid search (tune_expert.py), 64 starts seeded 100000+i in each of nominal, saturation,
  pushes, mismatch, noise
scales:
  k_scale: 50.0
  l_omega_scale: 6.0
  a_scale: 6.0
  pg_scale: 4.0
mean_success: 0.825
mean_return: 963.42
success:
  nominal: 1.0
  saturation: 1.0
  pushes: 0.921875
  mismatch: 0.21875
  noise: 0.984375
gains:
  k: 45.5
  gamma: 9.899494936611665
  l_omega:
  - - 11.76
    - 0.0
    - 0.0
  - - 0.0
    - 17.64
    - 0.0
  - - 0.0
    - 0.0
    - 23.52
  a:
  - 7.199999999999999
  - 9.0
  - 10.8
  p:
  - - 4.4
    - -0.8
    - 0.4
  - - -0.8
    - 4.8
    - 1.2
  - - 0.4
    - 1.2
    - 5.2
  g:
  - - 0.84
    - 0.0
    - 0.0
  - - 0.0
    - 0.84
    - 0.0
  - - 0.0
    - 0.0
    - 0.84
  phi: linear
