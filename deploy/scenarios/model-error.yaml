# Model error (issue 9): the robot is 30 % heavier and 20 % softer than the controller's model,
# the corner of the paper's "parametric uncertainty" that the nominal feed-forward misses most.
# Repeated steps between two postures, so a learner that maps posture to the missing force has
# something to learn. No sensor or actuator fault: the only error is the model. The DNN takes the
# posture (dnn_input: posture) and learns from the observer's actuator-channel estimate f_a_hat
# (docs/control-design.md section 2.5); `ptsurg compare` runs it beside ptftc-nolearn (gamma 0).
#
# Every key is written out; each comment gives the value's provenance:
#   "paper ..."  printed in the paper (table / equation / section),
#   "derived"    computed from a printed value,
#   "chosen"     not given by the paper; the reason is in docs/parameters.md.
#
# Run:  ptsurg sim deploy/scenarios/model-error.yaml --out out/model-error
#       ptsurg compare deploy/scenarios/model-error.yaml --out out/model-error-compare

name: model-error
description: "Model error: mass x1.3, stiffness x0.8; 30 steps pi/8 <-> 3pi/8 every 2 s; posture DNN"

sim:
  duration_s: 60.0        # chosen: 30 steps
  dt_s: 0.001             # chosen: 1 kHz control period
  plant_substeps: 4       # chosen: RK4 substeps (ω·h = 0.14 for the 548 rad/s bending mode)

robot:                    # two-segment PCC robot, paper Table 1
  segment_length_m: [0.15, 0.15]    # derived: Table 1 l = 0.3 m split equally over l1, l2
  disks_per_segment: 5              # chosen (paper gives no disk count)
  disk_mass_kg: 0.01                # paper Table 1 (m)
  disk_inertia_kgm2: 3.06e-7        # paper Table 1 (I_xixi, read as kg·m², docs/model.md)
  youngs_modulus_pa: 2.1e11         # paper Table 1 (E)
  area_moment_m4: 3.97e-12          # paper Table 1 (I_b)
  gravity_mps2: 9.81                # paper Table 1 (g)
  gravity_direction: [-1.0, 0.0]    # chosen: base horizontal, gravity across it in the bending plane
  damping_nms_per_rad: [0.01, 0.01] # chosen: sheath friction / material damping (ζ ≈ 0.25 slow mode)

uncertainty:              # true plant = nominal model scaled (paper: "parametric uncertainties")
  mass_scale: 1.3         # chosen: the corner of the issue-9 box (mass x[0.7, 1.3])
  stiffness_scale: 0.8    # chosen: the corner of the box (stiffness x[0.8, 1.2])
  damping_scale: 1.5      # chosen: the plant is 50 % more damped than the model

initial_theta_rad: [0.0, 0.0]        # chosen: straight robot
initial_theta_dot_rad_s: [0.0, 0.0]  # chosen: at rest

reference:
  kind: steps
  steps:                                  # chosen: pi/8 and 3pi/8 alternately every 2 s
    - {t_s: 0.0, value_rad: [0.39269908169872414, 0.39269908169872414]}
    - {t_s: 2.0, value_rad: [1.1780972450961724, 1.1780972450961724]}
    - {t_s: 4.0, value_rad: [0.39269908169872414, 0.39269908169872414]}
    - {t_s: 6.0, value_rad: [1.1780972450961724, 1.1780972450961724]}
    - {t_s: 8.0, value_rad: [0.39269908169872414, 0.39269908169872414]}
    - {t_s: 10.0, value_rad: [1.1780972450961724, 1.1780972450961724]}
    - {t_s: 12.0, value_rad: [0.39269908169872414, 0.39269908169872414]}
    - {t_s: 14.0, value_rad: [1.1780972450961724, 1.1780972450961724]}
    - {t_s: 16.0, value_rad: [0.39269908169872414, 0.39269908169872414]}
    - {t_s: 18.0, value_rad: [1.1780972450961724, 1.1780972450961724]}
    - {t_s: 20.0, value_rad: [0.39269908169872414, 0.39269908169872414]}
    - {t_s: 22.0, value_rad: [1.1780972450961724, 1.1780972450961724]}
    - {t_s: 24.0, value_rad: [0.39269908169872414, 0.39269908169872414]}
    - {t_s: 26.0, value_rad: [1.1780972450961724, 1.1780972450961724]}
    - {t_s: 28.0, value_rad: [0.39269908169872414, 0.39269908169872414]}
    - {t_s: 30.0, value_rad: [1.1780972450961724, 1.1780972450961724]}
    - {t_s: 32.0, value_rad: [0.39269908169872414, 0.39269908169872414]}
    - {t_s: 34.0, value_rad: [1.1780972450961724, 1.1780972450961724]}
    - {t_s: 36.0, value_rad: [0.39269908169872414, 0.39269908169872414]}
    - {t_s: 38.0, value_rad: [1.1780972450961724, 1.1780972450961724]}
    - {t_s: 40.0, value_rad: [0.39269908169872414, 0.39269908169872414]}
    - {t_s: 42.0, value_rad: [1.1780972450961724, 1.1780972450961724]}
    - {t_s: 44.0, value_rad: [0.39269908169872414, 0.39269908169872414]}
    - {t_s: 46.0, value_rad: [1.1780972450961724, 1.1780972450961724]}
    - {t_s: 48.0, value_rad: [0.39269908169872414, 0.39269908169872414]}
    - {t_s: 50.0, value_rad: [1.1780972450961724, 1.1780972450961724]}
    - {t_s: 52.0, value_rad: [0.39269908169872414, 0.39269908169872414]}
    - {t_s: 54.0, value_rad: [1.1780972450961724, 1.1780972450961724]}
    - {t_s: 56.0, value_rad: [0.39269908169872414, 0.39269908169872414]}
    - {t_s: 58.0, value_rad: [1.1780972450961724, 1.1780972450961724]}
  sinusoid:                               # unused with kind: steps
    - {onset_s: 0.0, until_s: .inf, offset: 0.0, amplitude: 0.0, freq_rad_s: 0.0, phase_rad: 0.0}
    - {onset_s: 0.0, until_s: .inf, offset: 0.0, amplitude: 0.0, freq_rad_s: 0.0, phase_rad: 0.0}

# Channels of eq. (9): p(t) = offset + amplitude*sin(freq*t + phase) for onset <= t < until.
channels:
  u_max_nm: [12.0, 12.0]  # chosen: saturation; holding pi/2 needs 8.7 N·m (docs/parameters.md)
  actuator_fault_nm:      # f_a, generalised force (docs/parameters.md)
    - {onset_s: 0.0, until_s: .inf, offset: 0.0, amplitude: 0.0, freq_rad_s: 0.0, phase_rad: 0.0}  # chosen: none, the model is the only error
    - {onset_s: 0.0, until_s: .inf, offset: 0.0, amplitude: 0.0, freq_rad_s: 0.0, phase_rad: 0.0}
  sensor_fault_rad:       # f_s
    - {onset_s: 0.0, until_s: .inf, offset: 0.0, amplitude: 0.0, freq_rad_s: 0.0, phase_rad: 0.0}  # chosen: none
    - {onset_s: 0.0, until_s: .inf, offset: 0.0, amplitude: 0.0, freq_rad_s: 0.0, phase_rad: 0.0}
  input_delay_s:          # tau(t)
    - {onset_s: 0.0, until_s: .inf, offset: 0.002, amplitude: 0.001, freq_rad_s: 0.5, phase_rad: 0.0}  # chosen: 1-3 ms actuation delay (bus + drive)
    - {onset_s: 0.0, until_s: .inf, offset: 0.002, amplitude: 0.001, freq_rad_s: 0.5, phase_rad: 0.0}
  output_delay_s:         # h(t)
    - {onset_s: 0.0, until_s: .inf, offset: 0.001, amplitude: 0.0, freq_rad_s: 0.0, phase_rad: 0.0}  # chosen: 1 ms sensor delay
    - {onset_s: 0.0, until_s: .inf, offset: 0.001, amplitude: 0.0, freq_rad_s: 0.0, phase_rad: 0.0}
  disturbance_nm:         # omega(t)
    - {onset_s: 0.0, until_s: .inf, offset: 0.0, amplitude: 0.02, freq_rad_s: 2.0, phase_rad: 0.0}  # chosen: tissue contact, 0.02 N·m at 2 rad/s
    - {onset_s: 0.0, until_s: .inf, offset: 0.0, amplitude: 0.02, freq_rad_s: 2.0, phase_rad: 0.0}

observer:                 # prescribed-time descriptor observer, eqs. (31)-(47)
  timebase:               # rho_o of (29)
    tp_s: 0.2             # paper 4.5 (retuned T_p = 0.2 s; Table 2 has 1 s, docs/control-design.md section 0)
    k_rho: 1.5            # paper 4.5 (retuned k_o = 1.5): nu = rho_o/T_p starts at 1.5/T_p
    exponent: 3.0         # paper Table 2 (g_o)
    rho_max: 1.0e6        # chosen: the clip is nu*dt <= pt_max_rate_dt, not rho_max
    after_window: release # chosen: the prescribed-time law is off after T_p
  y_gain: 0.05            # chosen: Y of J = [0; Y]
  l_theta: 2000.0         # chosen: base L of A_L = H^-1(A - L S) after the window, (54) checked at start
  l_omega: 100000.0       # chosen
  l_fs: 20.0              # chosen
  l_fa: 3000.0            # chosen: actuator-fault channel after the window (docs/control-design.md)
  pt_form: time_scaled    # chosen: prescribed-time ESO in the window (docs/control-design.md section 0)
  pi_theta: 6.0           # chosen: (s + 2 nu)^3 = s^3 + 6 nu s^2 + 12 nu^2 s + 8 nu^3
  pi_omega: 12.0          # chosen
  pi_fa: 8.0              # chosen
  pi_fs: 0.0              # chosen (unused with time_scaled: xi_fs is held in the window)
  pt_max_rate_dt: 0.1     # derived: nu*dt <= 0.1 keeps 2 nu dt = 0.2 well inside RK4's region
  initial_estimate:
    from: measurement     # chosen: theta_hat(0) = y(0), theta_dot_hat(0) = 0
    theta_rad: [0.0, 0.0]
    theta_dot_rad_s: [0.0, 0.0]
  restart_at_reference_steps: false # chosen: one window, at the start (a window at every step measured worse, docs/control-design.md section 0)
  gamma_l: 0.001          # paper Table 2 (Gamma_L)
  rbf_centres: 10         # paper Table 2 (l)
  rbf_width: 1.0          # chosen
  rbf_span_rad: 1.6       # chosen
  gamma_w: 0.001          # paper Table 2 (Gamma_w)
  gamma_u: 0.001          # paper Table 2 (gamma_u)
  gamma_omega: 1.0e-6     # paper Table 2 (gamma_omega)
  gamma_f: 0.001          # paper Table 2 (gamma_f)
  gamma_eps: 0.001        # paper Table 2 (gamma_epsilon)
  gamma_fs: 0.001         # paper Table 2 (gamma_fs)
  q_u: 1.0                # chosen (Q_i = q I; Appendix F's Q_i are LMI solutions)
  q_omega: 1.0            # chosen
  q_f: 1.0                # chosen
  q_eps: 1.0              # chosen
  q_fs: 1.0               # chosen
  boundary_layer_rad: 0.001  # chosen: sign(s) -> sat(s/eps)
  nominal_model: true     # chosen: drift uses the nominal model
  input: commanded        # paper (33): u_s, the delay being unknown
  healthy_sensor_in_window: true  # chosen: hold f_s = 0, freeze f_a during [t0, t0 + T_p) (docs/control-design.md)

controller:
  kind: ptftc             # the proposed controller; `ptsurg compare` also runs smc and pid
  ptftc:                  # composite-DNN prescribed-time controller, eqs. (56)-(79)
    timebase:             # rho of (29) for the controller
      tp_s: 0.3           # chosen: T_p,c (docs/control-design.md section 0: 0.1 infeasible, >= 0.3 meets the bound)
      k_rho: 1.5          # chosen: nu = rho/T_p starts at 1.5/T_p
      exponent: 3.0       # paper Table 2 (g)
      rho_max: 1.0e6      # chosen: the clip is nu*dt <= pt_max_rate_dt
      after_window: release  # chosen: the prescribed-time term is off after T_p
    a_m:                  # paper Appendix F, A_m
      - [0, 0, 1, 0, 0, 0]
      - [0, 0, 0, 1, 0, 0]
      - [-12435, -1133, -197.6337, -8.7240, -245777, -36092]
      - [-1018, -12117, -8.2486, -192.3662, -28622, -250279]
      - [1.0, 0, 0, 0, 0, 0]
      - [0, 1.0, 0, 0, 0, 0]
    a_r:                  # paper Appendix F, A_r (K_r = [6.3333, 4.76094, 3.1622] per joint)
      - [0, 0, 1, 0, 0, 0]
      - [0, 0, 0, 1, 0, 0]
      - [-6.3333, 0, -4.76094, 0, -3.1622, 0]
      - [0, -6.3333, 0, -4.76094, 0, -3.1622]
      - [1.0, 0, 0, 0, 0, 0]
      - [0, 1.0, 0, 0, 0, 0]
    k_i: 1.0              # paper Table 2 (K_I)
    pt_form: time_scaled  # chosen: A_r's poles scaled by nu in the window (docs/control-design.md section 0)
    pt_max_rate_dt: 0.1   # derived: nu*dt <= 0.1
    reference_model: setpoint  # chosen (docs/control-design.md)
    dnn:                  # posture DNN (docs/control-design.md section 2.5)
      layers: [3, 10, 10, 2]   # chosen: theta (2) + bias, two hidden layers, 2 outputs (N m)
      activations: [tanh, tanh, linear]  # chosen
      init_weight_scale: 0.5   # chosen
      seed: 1234               # chosen (fixed)
      zero_initial_output: true  # chosen: phi = 0 until learnt, so gamma 0 is the controller without it
      gamma: 30.0              # chosen: Gamma_theta
      sigma: 0.001             # chosen: sigma_theta (small: the map is static)
      rho_leak: 0.0            # chosen: no rho leak (it would erase the map at every window)
    dnn_input: posture         # chosen: phi(theta) learns the force the nominal model misses
    dnn_output_scale: 1.0      # chosen: N m per unit output
    dnn_prediction_gain: 1.0   # chosen: weight of f_a_hat - phi(theta_hat)
    dnn_tracking_gain: 1.0     # chosen: weight of (79)'s B'Pz + M e_y
    dnn_quasi_static_rad_s: 0.5  # chosen: learn the map only near rest
    m_gain:               # paper Appendix F (script M)
      - [-0.3373, -0.3444]
      - [-0.3444, -0.3381]
    k_delta: 1.0          # paper Table 2 (K_Delta)
    gamma_delta: 1.0      # paper Table 2 (Gamma_Delta)
    sigma_delta: 1.0      # paper Table 2 (sigma_Delta)
    alpha6: 1.0           # paper Table 2 (alpha_6)
    delta_min: 1.0e-6     # chosen: guard of (78) at |Delta| -> 0
    nominal_feedforward: true  # chosen: M(θ̂)(v + r̈) + C θ̂̇ + K(r) + D θ̂̇
    compensate_actuator_fault: false # chosen: the DNN, not f_a_hat, carries the model error here (docs/control-design.md section 2.5)
    fa_predictor:         # f_a_hat predicted over the input delay (docs/control-design.md §2, choice 7)
      enabled: false      # chosen: tau <= 3 ms here, nothing to predict over
      horizon_s: 0.0      # chosen (unused while disabled)
      omega0_rad_s: 2.0   # chosen
      omega_min_rad_s: 0.5    # chosen
      omega_max_rad_s: 20.0   # chosen
      sogi_gain: 1.4          # chosen
      fll_gain: 2.0           # chosen
      derivative_cutoff_rad_s: 10.0  # chosen
      amplitude_floor_nm_s: 0.05     # chosen
  smc:                    # baseline: boundary-layer sliding mode (stands in for [38])
    lambda: 40.0          # chosen: best fault-free step (docs/control-design.md)
    eta: 200.0            # chosen: idem
    phi: 2.0              # chosen: idem
    velocity_cutoff_hz: 20.0  # chosen
    nominal_feedforward: true # chosen: same nominal load as ptftc
  pid:                    # baseline: PID, inertia-scaled, filtered derivative, anti-windup
    kp: 900.0             # chosen: best fault-free step (docs/control-design.md)
    ki: 1000.0            # chosen: idem
    kd: 80.0              # chosen: idem
    velocity_cutoff_hz: 20.0  # chosen
    nominal_feedforward: true # chosen: same nominal load as ptftc

metrics:
  settling_fraction: 0.02     # chosen: 2 % band
  settling_floor_rad: 0.005   # chosen
  recovery_band_rad: 0.02     # chosen: ≈ 3 mm at the tip (docs/parameters.md)
  transient_s: 1.0            # chosen
  pt_error_bound_rad: 0.02    # chosen

# Safety supervisor (core/safety, docs/safety.md): every detector's threshold, persistence
# and clearing hysteresis. Priorities and kinds are fixed in code, not here.
safety:
  enabled: true                  # chosen: run the supervisor in `ptsurg sim` (ptftc only)
  alarms:                        # alarm model after IEC 60601-1-8
    escalate_after_s: 10.0       # chosen: a medium alarm unacknowledged this long becomes high
    audio_pause_s: 120.0         # chosen: IEC 60601-1-8 audio-paused duration (a common 2 min)
  sensor_fault:                  # from xi_fs_hat + h*theta_dot_hat, per joint (docs/safety.md)
    threshold_rad: 0.03          # chosen: with the motion margin, above every fault-free excursion longer than 0.3 s (docs/safety.md)
    clear_rad: 0.015             # chosen: half the threshold (hysteresis)
    jump_rad: 0.02               # chosen: one-sample step of the estimate that no motion explains
    persistence_s: 0.005         # chosen: confirmation after a measurement jump (5 samples)
    slow_persistence_s: 0.3      # chosen: outlasts the transient booking of an actuator-fault onset (≈ 0.06 s)
    clear_persistence_s: 0.5     # chosen
    motion_margin: 1.0           # chosen: the -h*theta_dot estimate of the delay component may be off by 100 %
    motion_window_s: 0.1         # derived: ≈ period of the first bending mode (2 pi / 59 rad/s)
  actuator_fault:                # from the observer's f_a channel f_a_hat, per joint (docs/safety.md)
    threshold_nm: 0.03           # chosen: above the fault-free transients of f_a_hat with l_fa = 3000 (0.02 N·m after the first step)
    clear_nm: 0.015              # chosen: half the threshold (hysteresis)
    persistence_s: 0.1           # chosen: outlasts a step's transient booking
    clear_persistence_s: 0.5     # chosen
  pt_deadline:                   # |e_y| and |theta_hat - r| at t0 + T_p after each event
    e_y_bound_rad: 0.02          # chosen: = metrics.pt_error_bound_rad
    e_y_clear_rad: 0.01          # chosen: half the bound
    tracking_bound_rad: 0.02     # chosen: = metrics.pt_error_bound_rad
    tracking_clear_rad: 0.01     # chosen: half the bound
    persistence_s: 0.0           # chosen: the sample at t0 + T_p decides
    clear_persistence_s: 0.5     # chosen
  delay:                         # sample age > d_max of the delay model (channels above), or a deadline miss
    margin_s: 0.0                # chosen: d_max is the delay model's own bound
    clear_persistence_s: 1.0     # chosen
    repeat_count: 3              # chosen: 3 violations ...
    repeat_window_s: 1.0         # chosen: ... within 1 s are "repeated" (HOLD, docs/safety.md)
  services:                      # the supervisor's own heartbeat watch (DDS services)
    heartbeat_timeout_s: 0.25    # chosen: a lost service is alarmed within 3 heartbeat periods (10 Hz) of its last beat, with 50 ms for the check and delivery
    startup_timeout_s: 5.0       # chosen
  saturation:                    # |u| > u_max (channels.u_max_nm)
    persistence_s: 0.5           # chosen
    clear_persistence_s: 0.2     # chosen
  invalid_data:                  # non-finite / out-of-range / out-of-order samples
    clear_persistence_s: 1.0     # chosen
