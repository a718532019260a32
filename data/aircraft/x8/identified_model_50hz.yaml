# The nominal X8's identified lateral model at 50 Hz (issue 21): p15035 fly --law pid --excite prbs
# --duration-s 300 --rate-hz 50 --out ident, then p15035 identify --log ident/trajectory.csv
# --rate-hz 50 --out this file (bench/rate_table.py's 50 Hz model, equal to it at
# 6abf720 with the stored trims; the model battery_flight_x8_50hz.yaml and config/tuned/battery/x8_50hz
# are tuned on).
format: p15035-lateral-model/1
name: x8_identified_50hz
tau_s: 0.02
units:
  input: dD = dL - dR [deg]
  outputs: ['phi [deg]', 'psi [deg]']
realisation: 'shift register (paper eq. 5): A companion, b = e1, C numerators'
A:
- [3.7902062851791207, -5.396794620474411, 3.422872195606518, -0.8162838651563807]
- [1.0, 0.0, 0.0, 0.0]
- [0.0, 1.0, 0.0, 0.0]
- [0.0, 0.0, 1.0, 0.0]
b: [1.0, 0.0, 0.0, 0.0]
C:
- [0.0010535904878156248, -0.0010535377964345863, 0.0, 0.0]
- [-0.00014457719402185965, 0.00015597826239688623, 0.0, 0.0]
design:
  sliding_poles: [0.9999499887464363, 0.6715029400360096, 0.6715029400360096]
  surface: place
  q_per_s: 6.472471835193794
  eps: 0.3
  reference_poles: [0.9999499887464363, 0.7456590040829776, 0.7456590040829776, 0.7456590040829776]
  phi_r: 0.8705505632961241
  de_filter_pole: 0.9961826489967076
  pid_time_constant_s: 0.6
  pid_kp_s: 0.08222893172091472
  pid_ki: 0.24668679516274417
  pid_kd_s2: 0.0
  pid_ff_s: 0.3289157268836589
  pid_integrator_limit_deg: 5.0
  pid_max_rate_deg_s: 60.0
  lqr_q_roll: 1000.0
  lqr_q_int: 56.23413251903491
  lqr_q_state: 0.0
  lqr_r_input: 1.0
design_basis: {heading_pole: 0.9999499887464363, sliding_pole: 0.6715029400360096,
  reaching_pole: 0.8705505632961241, slowest_roll_pole: 0.9961826489967076, design_period_s: 0.034810797651363676,
  fastest_roll_time_constant_s: 0.2008854605640462, residual_std_deg: 4.141985749670075,
  prediction_rms_deg_unfiltered: 5.363246049957941, prediction_rms_deg: 4.14995405772831,
  roll_rate_gain_deg_s_per_deg: 2.1694151579833676, printed_roll_rate_gain_deg_s_per_deg: 1.7838869090013176,
  pid_gain_scale: 0.8222893172091472, lqr_integral_pole: 0.995268475344075, lqr_fastest_other_pole_abs: 0.8460500433120663}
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
      vaf_percent: 98.1508731899277
      fit_percent: 86.39874200854395
      arx_vaf_percent: 20.97733419954895
      zeros: [0.99995, 0.0, 0.0]
    psi:
      vaf_percent: 96.48808201249842
      fit_percent: 80.93360451722619
      arx_vaf_percent: 1.2452014177485093
      zeros: [1.078858, 0.0, 0.0]
  poles:
  - 0.99995
  - 0.996183
  - [0.897037, -0.121564]
  - [0.897037, 0.121564]
  dc_gains: {phi: 10.875069707777584, psi: 2353.0871819689564}
  denominator: [1.0, -3.7902062851791207, 5.396794620474411, -3.422872195606518, 0.8162838651563807]
  numerators:
    phi: [0.0, 0.0010535904878156248, -0.0010535377964345863, 0.0, 0.0]
    psi: [0.0, -0.00014457719402185965, 0.00015597826239688623, 0.0, 0.0]
  designable: true
  qualification:
    qualified: true
    failed: []
    figures:
      held_out_roll_vaf_percent: 98.1508731899277
      excitation_std_deg: 3.1849577494314643
      max_abs_input_deg: 5.997551148057493
      roll_gain: 10.875069707777584
      thresholds: {min_held_out_roll_vaf_percent: 80.0, min_excitation_std_deg: 0.1,
        max_input_deg: 90.0, max_roll_gain: 100.0}
