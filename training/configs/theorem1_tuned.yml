how: grid search (tune_expert.py), 64 starts seeded 100000+i
scales:
  k_scale: 20.0
  l_omega_scale: 2.0
  a_scale: 8.0
  pg_scale: 4.0
mean_return: 984.01
success: 1.0
gains:
  k: 18.2
  gamma: 6.260990336999411
  l_omega:
  - - 3.92
    - 0.0
    - 0.0
  - - 0.0
    - 5.88
    - 0.0
  - - 0.0
    - 0.0
    - 7.84
  a:
  - 9.6
  - 12.0
  - 14.4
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
