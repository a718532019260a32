# The nominal X8's identified lateral model: p15035 fly --law pid --excite prbs --duration-s 300
# --out ident, then p15035 identify --log ident/trajectory.csv --out this file (issue 17:
# the model the battery_x8 sets are tuned on and both aircraft are flown with).
format: p15035-lateral-model/1
name: x8_identified
tau_s: 0.2
units:
  input: dD = dL - dR [deg]
  outputs: ['phi [deg]', 'psi [deg]']
realisation: 'shift register (paper eq. 5): A companion, b = e1, C numerators'
A:
- [2.809414747660608, -2.994160322523234, 1.5440230934852957, -0.3592854039466998]
- [1.0, 0.0, 0.0, 0.0]
- [0.0, 1.0, 0.0, 0.0]
- [0.0, 0.0, 1.0, 0.0]
b: [1.0, 0.0, 0.0, 0.0]
C:
- [0.20712548091212193, -0.20702191817166588, 0.0, 0.0]
- [-0.020517645773071788, 0.040995566891950254, 0.0, 0.0]
design:
  sliding_poles: [0.9995, 0.5, 0.5]
  surface: place
  q_per_s: 3.75
  eps: 0.3
  reference_poles: [0.9995, 0.6, 0.6, 0.6]
  phi_r: 0.25
  de_filter_pole: 0.9702915990970713
  pid_time_constant_s: 0.6
  pid_kp_s: 0.08239186810331661
  pid_ki: 0.24717560430994978
  pid_kd_s2: 0.0
  pid_ff_s: 0.32956747241326645
  pid_integrator_limit_deg: 5.0
  pid_max_rate_deg_s: 60.0
  lqr_q_roll: 3.1622776601683795
  lqr_q_int: 0.1
  lqr_q_state: 0.0
  lqr_r_input: 1.0
design_basis: {heading_pole: 0.9995, sliding_pole: 0.5, reaching_pole: 0.25, slowest_roll_pole: 0.9702915990970713,
  residual_std_deg: 1.4656337954466465, prediction_rms_deg_unfiltered: 2.7253871385718362,
  prediction_rms_deg: 1.486684414463409, roll_rate_gain_deg_s_per_deg: 2.1651249693287498,
  printed_roll_rate_gain_deg_s_per_deg: 1.7838869090013176, pid_gain_scale: 0.823918681033166,
  lqr_integral_pole: 0.9650489006772026, lqr_fastest_other_pole_abs: 0.5872397905171831}
report:
  source: 'p15035 fly --law pid --excite prbs --duration-s 300 (seed 0), trajectory.csv'
  samples: 1500
  estimation_samples: 1050
  validation_samples: 450
  rate_hz: 5.0
  order: 4
  structure: paper
  held_out:
    phi:
      vaf_percent: 99.292896757051
      fit_percent: 91.58998903391614
      arx_vaf_percent: 92.77945046709476
      zeros: [0.9995, 0.0, 0.0]
    psi:
      vaf_percent: 98.19954725083645
      fit_percent: 85.65305044534985
      arx_vaf_percent: 19.04978421266792
      zeros: [1.998064, 0.0, 0.0]
  poles:
  - 0.9995
  - 0.970292
  - [0.419812, -0.440715]
  - [0.419812, 0.440715]
  dc_gains: {phi: 13.133606185707322, psi: 2596.966344198302}
  denominator: [1.0, -2.809414747660608, 2.994160322523234, -1.5440230934852957, 0.3592854039466998]
  numerators:
    phi: [0.0, 0.20712548091212193, -0.20702191817166588, 0.0, 0.0]
    psi: [0.0, -0.020517645773071788, 0.040995566891950254, 0.0, 0.0]
  designable: true
  qualification:
    qualified: true
    failed: []
    figures:
      held_out_roll_vaf_percent: 99.292896757051
      excitation_std_deg: 3.198672469732042
      max_abs_input_deg: 5.551297026964784
      roll_gain: 13.133606185707322
      thresholds: {min_held_out_roll_vaf_percent: 80.0, min_excitation_std_deg: 0.1,
        max_input_deg: 90.0, max_roll_gain: 100.0}
