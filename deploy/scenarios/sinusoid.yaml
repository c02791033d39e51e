# Section 4.3 (Figs. 7-10): sinusoidal references under the same faults, delays and disturbance as step.yaml.
#
# Every key is written out; each comment gives the value's provenance:
#   "paper ..."  printed in the paper (table / equation / section),
#   "derived"    computed from a printed value,
#   "chosen"     not given by the paper; the reason is in docs/parameters.md.
#
# Run:  ptsurg sim deploy/scenarios/sinusoid.yaml --out out/sinusoid
#       ptsurg compare deploy/scenarios/sinusoid.yaml --out out/sinusoid-compare

name: sinusoid
description: "Section 4.3: r1 = pi/4 + pi/6 sin t, r2 = pi/4 + pi/6 cos t with faults, delays, disturbance"

sim:
  duration_s: 30.0        # chosen (paper's figures span 30 s)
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
  mass_scale: 1.0         # chosen (docs/parameters.md: static mismatch is indistinguishable from a sensor bias)
  stiffness_scale: 1.0    # chosen (idem)
  damping_scale: 1.5      # chosen: the plant is 50 % more damped than the model

initial_theta_rad: [0.0, 0.0]        # chosen: straight robot
initial_theta_dot_rad_s: [0.0, 0.0]  # chosen: at rest

reference:
  kind: sinusoid                          # paper 4.3
  steps:
    - {t_s: 0.0, value_rad: [0.0, 0.0]}   # unused with kind: sinusoid
  sinusoid:
    - {onset_s: 0.0, until_s: .inf, offset: 0.7853981633974483, amplitude: 0.5235987755982988, freq_rad_s: 1.0, phase_rad: 0.0}  # paper 4.3: r1 = pi/4 + pi/6 sin(t)
    - {onset_s: 0.0, until_s: .inf, offset: 0.7853981633974483, amplitude: 0.5235987755982988, freq_rad_s: 1.0, phase_rad: 1.5707963267948966}  # paper 4.3: r2 = pi/4 + pi/6 cos(t)
  shaping: none                           # chosen: unused with kind sinusoid
  max_speed_rad_s: 1.0                    # chosen: unused with shaping none
  max_accel_rad_s2: 10.0                  # chosen: unused with shaping none

# Channels of eq. (9): p(t) = offset + amplitude*sin(freq*t + phase) for onset <= t < until.
channels:
  u_max_nm: [12.0, 12.0]  # chosen: saturation; holding pi/2 needs 8.7 N·m (docs/parameters.md)
  actuator_fault_nm:      # f_a, generalised force (docs/parameters.md)
    - {onset_s: 4.0, until_s: .inf, offset: 0.05, amplitude: 0.025, freq_rad_s: 3.0, phase_rad: 1.5707963267948966}  # chosen: eq. (87) shape, quarter size, from t = 4 s
    - {onset_s: 4.0, until_s: .inf, offset: 0.05, amplitude: 0.025, freq_rad_s: 3.0, phase_rad: 1.5707963267948966}
  sensor_fault_rad:       # f_s
    - {onset_s: 6.0, until_s: .inf, offset: 0.0, amplitude: 0.10471975511965977, freq_rad_s: 1.5707963267948966, phase_rad: 0.0}  # chosen onset 6 s; shape and size of eq. (89)
    - {onset_s: 6.0, until_s: .inf, offset: 0.0, amplitude: 0.10471975511965977, freq_rad_s: 1.5707963267948966, phase_rad: 0.0}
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
    tp_s: 1.0             # paper Table 2 (T_p)
    k_rho: 1.0e-10        # paper Table 2 (k_o)
    exponent: 3.0         # paper Table 2 (g_o)
    rho_max: 1000.0       # chosen: clip of rho_o (design.md)
    after_window: release # chosen: rho_o back to k_o after T_p (docs/control-design.md)
  y_gain: 1.0             # chosen: Y of J = [0; Y]
  l_theta: 60.0           # chosen: L of A_L = H^-1(A - L S), condition (54) checked at start
  l_omega: 1200.0         # chosen
  l_fs: 60.0              # chosen
  l_fa: 30.0             # chosen: actuator-fault channel (docs/control-design.md)
  pi_theta: 0.001         # paper Table 2 (Pi = 1e-3)
  pi_omega: 0.001         # paper Table 2 (Pi = 1e-3)
  pi_fs: 0.0              # chosen
  pt_form: linear         # paper (33): -rho_o Pi s as printed (docs/control-design.md section 0)
  pi_fa: 0.0              # chosen (unused with linear)
  pt_max_rate_dt: 0.1     # derived (unused with linear): nu*dt clip of time_scaled
  initial_estimate:
    from: measurement     # chosen: theta_hat(0) = y(0), theta_dot_hat(0) = 0
    theta_rad: [0.0, 0.0]
    theta_dot_rad_s: [0.0, 0.0]
  restart_at_reference_steps: false  # chosen: one window, at the start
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
      tp_s: 1.0           # paper Table 2 (T_p)
      k_rho: 1.0          # paper Table 2 (k)
      exponent: 3.0       # paper Table 2 (g)
      rho_max: 3.0        # chosen: clip of rho (docs/control-design.md)
      after_window: hold  # chosen
    a_m:                  # paper eq. (86), A_m, as printed (rows 5-6 carry K_I)
      - [0, 0, 1, 0, 0, 0]
      - [0, 0, 0, 1, 0, 0]
      - [-18.27, -3.44e-16, -11.68, -7.03e-16, -10, -4.19]
      - [-3.69e-16, -18.27, -1.58, -11.68, -3.29e-16, -10]
      - [1.0, 0, 0, 0, 0, 0]
      - [0, 1.0, 0, 0, 0, 0]
    a_r:                  # chosen: K_r = [3200, 250, 0] (docs/control-design.md)
      - [0, 0, 1, 0, 0, 0]
      - [0, 0, 0, 1, 0, 0]
      - [-3200, 0, -250, 0, 0, 0]
      - [0, -3200, 0, -250, 0, 0]
      - [1.0, 0, 0, 0, 0, 0]
      - [0, 1.0, 0, 0, 0, 0]
    k_i: 1.0              # paper Table 2 (K_I)
    pt_form: linear       # -rho K_r z as printed in (77)
    pt_max_rate_dt: 0.1   # derived (unused with linear): nu*dt clip of time_scaled
    reference_model: setpoint  # chosen (docs/control-design.md)
    dnn:
      layers: [7, 7, 8, 9, 2]  # paper 4.1 (z (6) + bias, 7/8/9 hidden, 2 outputs)
      activations: [tanh, tanh, logistic, linear]  # paper 4.1
      init_weight_scale: 0.1   # chosen
      seed: 1234               # chosen (fixed)
      zero_initial_output: false  # chosen: all layers drawn
      gamma: 1.0               # paper Table 2 (Gamma_theta_j)
      sigma: 1.0               # paper Table 2 (sigma_theta_j)
      rho_leak: 1.0            # paper (79): the leak is -(sigma + rho) theta
    dnn_input: z               # paper (75): phi(z)
    dnn_output_scale: 1.0      # chosen (unused with z)
    dnn_prediction_gain: 1.0   # chosen (unused with z)
    dnn_tracking_gain: 1.0     # paper (79): g = B'Pz + M e_y
    dnn_quasi_static_rad_s: 0.5  # chosen (unused with z)
    m_gain:               # paper Appendix F (script M)
      - [-0.3373, -0.3444]
      - [-0.3444, -0.3381]
    k_delta: 1.0          # paper Table 2 (K_Delta)
    gamma_delta: 1.0      # paper Table 2 (Gamma_Delta)
    sigma_delta: 1.0      # paper Table 2 (sigma_Delta)
    alpha6: 1.0           # paper Table 2 (alpha_6)
    delta_min: 1.0e-6     # chosen: guard of (78) at |Delta| -> 0
    nominal_feedforward: true  # chosen: M(θ̂)(v + r̈) + C θ̂̇ + K(r) + D θ̂̇
    compensate_actuator_fault: true  # chosen: subtract the observer's f_a estimate from u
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
  smc:                      # gains: ptsurg tune deploy/scenarios/sinusoid.yaml --controller smc --budget 40 --effort-weight 1e-05 (J 0.0845121 -> 0.043354, docs/control-design.md §6)
    lambda: 80            # ptsurg tune (above)
    eta: 141.421          # ptsurg tune (above)
    phi: 90.5097          # ptsurg tune (above)
    velocity_cutoff_hz: 20.0  # chosen
    nominal_feedforward: true # chosen: same nominal load as ptftc
    use_observer: false       # chosen: fed y (compare --baselines-observer feeds the observer's estimate)
  pid:                      # gains: ptsurg tune deploy/scenarios/sinusoid.yaml --controller pid --budget 40 --effort-weight 1e-05 (J 0.0506747 -> 0.042118, docs/control-design.md §6)
    kp: 79.5495           # ptsurg tune (above)
    ki: 250               # ptsurg tune (above)
    kd: 56.5685           # ptsurg tune (above)
    velocity_cutoff_hz: 20.0  # chosen
    nominal_feedforward: true # chosen: same nominal load as ptftc
    use_observer: false       # chosen: fed y (compare --baselines-observer feeds the observer's estimate)

metrics:
  settling_fraction: 0.02     # chosen: 2 % band
  settling_floor_rad: 0.005   # chosen
  recovery_band_rad: 0.02     # chosen: ≈ 3 mm at the tip (docs/parameters.md)
  transient_s: 1.0            # chosen
  pt_error_bound_rad: 0.02    # chosen
  physical_theta_max_rad: 3.141592653589793  # chosen: a segment bent beyond pi is out of range: the run is diverged
  physical_theta_dot_max_rad_s: 1000.0       # chosen: far above any stable run here (docs/control-design.md §6)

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
    threshold_nm: 0.004          # chosen: 1.25x the fault-free peak of f_a_hat (0.0032 N·m); l_fa = 30 makes f_a_hat slow (docs/safety.md)
    clear_nm: 0.002              # chosen: half the threshold (hysteresis)
    persistence_s: 0.05          # chosen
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
