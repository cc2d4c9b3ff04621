how: grid search (tune_expert.py), 64 starts seeded 100000+i
scales:
  k_scale: 50.0
  l_omega_scale: 4.0
  a_scale: 16.0
  pg_scale: 4.0
mean_return: 987.04
success: 1.0
gains:
  k: 45.5
  gamma: 9.899494936611665
  l_omega:
  - - 7.84
    - 0.0
    - 0.0
  - - 0.0
    - 11.76
    - 0.0
  - - 0.0
    - 0.0
    - 15.68
  a:
  - 19.2
  - 24.0
  - 28.8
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
