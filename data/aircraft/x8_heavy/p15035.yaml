# x8_heavy (mass +25 %, Ixx +40 %, C_l,da -20 %): the X8's operating point and hold, unchanged,
# so that the variant is flown exactly as the nominal aircraft. Its prior below is
# rescaled (roll-rate gain x 0.8, roll time constant x 1.4), but the study flies it with the NOMINAL
# aircraft's identified model (--model of the x8 identification), as a model error.
# Operating point and longitudinal hold of the X8 for p15035 fly / jsbsim_sim.
# Cruise 18 m/s (the speed of the authors' own trim), 150 m above ground.
airspeed_m_s: 18.0
altitude_m: 150.0
elevon_limit_deg: 25.0       # the actuator clip of x8.xml (assumption stated there)
elevon_rate_deg_s: 200.0     # the actuator rate limit of x8.xml
hold:
  # Gains chosen on the flight (mrsmc, square 15 deg, 120 s): altitude band with
  # (kp_h, ki_h, kp_theta, kq) = (1, 0.1, 0.8, 0.05): 0.66 / 4.9 / 10.7 m with no / light /
  # moderate turbulence; with these: 0.29 / 2.3 / 5.2 m, roll tracking unchanged.
  # theta_cmd = theta_trim + kp_h (h_ref - h) + ki_h int(h_ref - h) dt       [deg, m]
  # dA = dA_trim - kp_theta (theta_cmd - theta) + kq q                        [deg]
  # throttle = thr_trim + kp_v (V_ref - V) + ki_v int(V_ref - V) dt           [m/s]
  kp_h_deg_per_m: 2.0
  ki_h_deg_per_m_s: 0.2
  max_pitch_cmd_deg: 15.0
  kp_theta: 1.5
  kq_deg_per_deg_s: 0.1
  kp_v_per_m_s: 0.1
  ki_v_per_m: 0.05
pid: {}
envelope:
  max_roll_deg: 75.0
  max_pitch_deg: 45.0
  min_altitude_m: 20.0
  max_altitude_band_m: 100.0
prior:
  # First-principles prior lateral model for the first (identification) flight, at
  # 18 m/s and rho = 1.207 kg/m^3 (150 m ISA): qbar S b = 307.9 N m with [G]'s S, b.
  # Roll damping L_p = qbar S b C_l,p b/(2V) = -7.26 N m s; aileron L_da = qbar S b C_l,da
  # = 37.0 N m/rad, da = dD/2 -> 18.5 N m per rad of dD.
  roll_rate_gain_deg_s_per_deg: 2.04   # L_dD / |L_p|: x8 2.55 x 0.8
  roll_time_constant_s: 0.237          # Jx / |L_p| with Jx = 1.7206 kg m^2 (x8 0.169 x 1.4)
  spiral_time_constant_s: 8.0          # bank decay measured open loop in JSBSim (x1/3 in 9 s)
  servo_time_constant_s: 0.1           # servo and attitude-estimate lag, a round 0.1 s (see prior.py)
  heading_leak_s: 200.0                # numerical leak (see prior.py)
