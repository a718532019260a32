# The nominal X8's identified lateral model at 50 Hz (issue 21): p15035 fly --law pid --excite prbs
# --duration-s 300 --rate-hz 50 --out ident, then p15035 identify --log ident/trajectory.csv
# --rate-hz 50 --out this file (bench/rate_table.py's 50 Hz model, reproduced bit for bit at
# rate3; the model config/scenarios/battery_flight_x8_50hz.yaml and config/tuned/battery/x8_50hz
# are tuned on).
format: p15035-lateral-model/1
name: x8_identified_50hz
tau_s: 0.02
units:
  input: dD = dL - dR [deg]
  outputs: ['phi [deg]', 'psi [deg]']
realisation: 'shift register (paper eq. 5): A companion, b = e1, C numerators'
A:
- [3.790693820379254, -5.3982021895970425, 3.4242249458104848, -0.8167165814271056]
- [1.0, 0.0, 0.0, 0.0]
- [0.0, 1.0, 0.0, 0.0]
- [0.0, 0.0, 1.0, 0.0]
b: [1.0, 0.0, 0.0, 0.0]
C:
- [0.0010510940923491464, -0.0010510415258159745, 0.0, 0.0]
- [-0.00014424763261282634, 0.00015562419657784204, 0.0, 0.0]
design:
  sliding_poles: [0.9999499887464361, 0.6722144083983836, 0.6722144083983836]
  surface: place
  q_per_s: 6.472471835193794
  eps: 0.3
  reference_poles: [0.9999499887464361, 0.7462411537584845, 0.7462411537584845, 0.7462411537584845]
  phi_r: 0.8705505632961241
  de_filter_pole: 0.9961831340766145
  pid_time_constant_s: 0.6
  pid_kp_s: 0.08221125896240361
  pid_ki: 0.24663377688721083
  pid_kd_s2: 0.0
  pid_ff_s: 0.32884503584961444
  pid_integrator_limit_deg: 5.0
  pid_max_rate_deg_s: 60.0
  lqr_q_roll: 1000.0
  lqr_q_int: 56.23413251903491
  lqr_q_state: 0.0
  lqr_r_input: 1.0
design_basis: {heading_pole: 0.9999499887464361, sliding_pole: 0.6722144083983836,
  reaching_pole: 0.8705505632961241, slowest_roll_pole: 0.9961831340766145, design_period_s: 0.034903610172984184,
  fastest_roll_time_constant_s: 0.20142106122274345, residual_std_deg: 4.154256929612513,
  prediction_rms_deg_unfiltered: 5.376298534864975, prediction_rms_deg: 4.162247790141084,
  roll_rate_gain_deg_s_per_deg: 2.169881511992311, printed_roll_rate_gain_deg_s_per_deg: 1.7838869090013176,
  pid_gain_scale: 0.8221125896240361, lqr_integral_pole: 0.9952684753330534, lqr_fastest_other_pole_abs: 0.846205981238499}
report:
  source: 'p15035 fly --law pid --excite prbs --duration-s 300 --rate-hz 50 (seed 0), trajectory.csv'
  samples: 15000
  estimation_samples: 10500
  validation_samples: 4500
  rate_hz: 50.0
  order: 4
  structure: paper
  held_out:
    phi:
      vaf_percent: 98.14491312354458
      fit_percent: 86.37683279216301
      arx_vaf_percent: 20.977334200722375
      zeros: [0.99995, 0.0, 0.0]
    psi:
      vaf_percent: 96.48877485226896
      fit_percent: 80.93640747282602
      arx_vaf_percent: 1.245201419513442
      zeros: [1.078868, 0.0, 0.0]
  poles:
  - 0.99995
  - 0.996183
  - [0.89728, -0.121552]
  - [0.89728, 0.121552]
  dc_gains: {phi: 10.873412850458408, psi: 2353.247767115976}
  denominator: [1.0, -3.790693820379254, 5.3982021895970425, -3.4242249458104848,
    0.8167165814271056]
  numerators:
    phi: [0.0, 0.0010510940923491464, -0.0010510415258159745, 0.0, 0.0]
    psi: [0.0, -0.00014424763261282634, 0.00015562419657784204, 0.0, 0.0]
  designable: true
  qualification:
    qualified: true
    failed: []
    figures:
      held_out_roll_vaf_percent: 98.14491312354458
      excitation_std_deg: 3.1849577494314576
      max_abs_input_deg: 5.9975511480595385
      roll_gain: 10.873412850458408
      thresholds: {min_held_out_roll_vaf_percent: 80.0, min_excitation_std_deg: 0.1,
        max_input_deg: 90.0, max_roll_gain: 100.0}
