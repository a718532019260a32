format: p15035-lateral-model/1
name: model
tau_s: 0.2
units:
  input: dD = dL - dR [deg]
  outputs: ['phi [deg]', 'psi [deg]']
realisation: 'shift register (paper eq. 5): A companion, b = e1, C numerators'
A:
- [2.8189269985670546, -3.0271714678294934, 1.5819704001773975, -0.3737335842348021]
- [1.0, 0.0, 0.0, 0.0]
- [0.0, 1.0, 0.0, 0.0]
- [0.0, 0.0, 1.0, 0.0]
b: [1.0, 0.0, 0.0, 0.0]
C:
- [0.20520950609074354, -0.20510690133769816, 0.0, 0.0]
- [-0.023070513173524442, 0.04241533768567115, 0.0, 0.0]
design:
  sliding_poles: [0.9994999999999999, 0.5, 0.5]
  reference_poles: [0.9994999999999999, 0.6, 0.6, 0.6]
report:
  source: out2/ident-flight/trajectory.csv
  samples: 1500
  estimation_samples: 1050
  validation_samples: 450
  rate_hz: 5.0
  order: 4
  structure: paper
  held_out:
    phi:
      vaf_percent: 99.20388975052568
      fit_percent: 91.07621425488766
      arx_vaf_percent: 91.88144055851075
      zeros: [0.9995, 0.0, 0.0]
    psi:
      vaf_percent: 96.51863348236883
      fit_percent: 77.63126772113804
      arx_vaf_percent: 16.65656259102677
      zeros: [1.838509, 0.0, 0.0]
  poles:
  - 0.9995
  - 0.971494
  - [0.423967, -0.452929]
  - [0.423967, 0.452929]
  dc_gains: {phi: 13.406568018424878, psi: 2527.6383201456274}
  denominator: [1.0, -2.8189269985670546, 3.0271714678294934, -1.5819704001773975,
    0.3737335842348021]
  numerators:
    phi: [0.0, 0.20520950609074354, -0.20510690133769816, 0.0, 0.0]
    psi: [0.0, -0.023070513173524442, 0.04241533768567115, 0.0, 0.0]
  designable: true
