format: p15035-lateral-model/1
name: x8-prior
tau_s: 0.2
units:
  input: dD = dL - dR [deg]
  outputs: ['phi [deg]', 'psi [deg]']
realisation: 'shift register (paper eq. 5): A companion, b = e1, C numerators'
A:
- [2.4158716751563634, -1.8875572689517615, 0.5120503343122753, -0.04037954425106621]
- [1.0, 0.0, 0.0, 0.0]
- [0.0, 1.0, 0.0, 0.0]
- [0.0, 0.0, 1.0, 0.0]
b: [1.0, 0.0, 0.0, 0.0]
C:
- [0.09656332533358114, 0.08961968977171897, -0.16640313122523698, -0.01947788770260656]
- [0.0030400167421746893, 0.019212570322687972, 0.010207935245458932, 0.0004458200636143564]
design:
  sliding_poles: [0.9990004998333749, 0.5, 0.5]
  reference_poles: [0.9990004998333749, 0.6, 0.6, 0.6]
report:
  source: first-principles prior of x8.xml
  prior: {roll_rate_gain_deg_s_per_deg: 2.55, roll_time_constant_s: 0.169, spiral_time_constant_s: 8.0,
    servo_time_constant_s: 0.1, heading_leak_s: 200.0}
