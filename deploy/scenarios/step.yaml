# Multi-step reference of the paper's section 4.2 (Figs. 3-6):
#   r = pi/8 on [0, 10) s, pi/2 on [10, 20) s, pi/4 on [20, 30] s, both joints.
#
# Every key of the schema is written out. Values are the struct defaults of
# core/ (first version of this file); each comment gives the value's provenance:
#   "paper ..."   printed in the paper (table / equation / appendix),
#   "derived"     computed from a printed value,
#   "chosen"      not given by the paper (design.md "Practical choices").
# The values are to be retuned (docs/parameters.md); keep the provenance up to date.
#
# Run:  ptsurg sim deploy/scenarios/step.yaml --out out/step
#       ptsurg compare deploy/scenarios/step.yaml --out out/step-compare

name: step
description: "Section 4.2: multi-step reference pi/8 -> pi/2 (t=10 s) -> pi/4 (t=20 s), 30 s"

sim:
  duration_s: 30.0        # paper 4.2 (t = [0, 30])
  dt_s: 0.001             # chosen: 1 kHz control period
  plant_substeps: 4       # chosen: RK4 substeps of the plant per control period

robot:                    # two-segment PCC robot, paper Table 1
  segment_length_m: [0.15, 0.15]    # derived: Table 1 l = 0.3 m split equally over l1, l2
  disks_per_segment: 5              # chosen (paper gives no disk count)
  disk_mass_kg: 0.01                # paper Table 1 (m)
  disk_inertia_kgm2: 3.06e-7        # paper Table 1 (I_xixi, 3.06e-7)
  youngs_modulus_pa: 2.1e11         # paper Table 1 (E)
  area_moment_m4: 3.97e-12          # paper Table 1 (I_b)
  gravity_mps2: 9.81                # paper Table 1 (g)
  gravity_direction: [-1.0, 0.0]    # chosen: gravity across the base axis, in the bending plane
  damping_nms_per_rad: [0.0, 0.0]   # chosen: no viscous damping

uncertainty:              # true plant = nominal model scaled (paper: "parametric uncertainties")
  mass_scale: 1.0         # chosen (no mismatch yet)
  stiffness_scale: 1.0    # chosen
  damping_scale: 1.0      # chosen

initial_theta_rad: [0.0, 0.0]        # chosen (paper gives no initial condition)
initial_theta_dot_rad_s: [0.0, 0.0]  # chosen

reference:
  kind: steps                             # paper 4.2: multi-step input
  steps:
    - {t_s: 0.0,  value_rad: [0.39269908169872414, 0.39269908169872414]}  # paper 4.2: pi/8
    - {t_s: 10.0, value_rad: [1.5707963267948966, 1.5707963267948966]}    # paper 4.2: pi/2
    - {t_s: 20.0, value_rad: [0.7853981633974483, 0.7853981633974483]}    # paper 4.2: pi/4
  sinusoid:                               # unused with kind: steps (struct default)
    - {onset_s: 0.0, until_s: .inf, offset: 0.0, amplitude: 0.0, freq_rad_s: 0.0, phase_rad: 0.0}
    - {onset_s: 0.0, until_s: .inf, offset: 0.0, amplitude: 0.0, freq_rad_s: 0.0, phase_rad: 0.0}

# Channels of eq. (9). Each profile is p(t) = offset + amplitude*sin(freq*t + phase)
# for onset <= t < until, 0 otherwise. Section 4.2 says faults, delays and
# disturbances are present but prints their profiles only in section 4.4
# (eqs. 87-89); until retuned, every channel is off (struct defaults, chosen).
channels:
  u_max_nm: [12.0, 12.0]  # chosen: saturation level (paper gives none)
  actuator_fault_nm:      # f_a; eq. (87) would be offset pi/15, amplitude pi/30, freq 3, phase pi/2, onset 20
    - {onset_s: 0.0, until_s: .inf, offset: 0.0, amplitude: 0.0, freq_rad_s: 0.0, phase_rad: 0.0}
    - {onset_s: 0.0, until_s: .inf, offset: 0.0, amplitude: 0.0, freq_rad_s: 0.0, phase_rad: 0.0}
  sensor_fault_rad:       # f_s; eq. (89) would be amplitude pi/30, freq pi/2, onset 35
    - {onset_s: 0.0, until_s: .inf, offset: 0.0, amplitude: 0.0, freq_rad_s: 0.0, phase_rad: 0.0}
    - {onset_s: 0.0, until_s: .inf, offset: 0.0, amplitude: 0.0, freq_rad_s: 0.0, phase_rad: 0.0}
  input_delay_s:          # tau; eq. (88) would be offset 0.2, amplitude 0.15, freq 0.5
    - {onset_s: 0.0, until_s: .inf, offset: 0.0, amplitude: 0.0, freq_rad_s: 0.0, phase_rad: 0.0}
    - {onset_s: 0.0, until_s: .inf, offset: 0.0, amplitude: 0.0, freq_rad_s: 0.0, phase_rad: 0.0}
  output_delay_s:         # h: chosen (paper gives no profile)
    - {onset_s: 0.0, until_s: .inf, offset: 0.0, amplitude: 0.0, freq_rad_s: 0.0, phase_rad: 0.0}
    - {onset_s: 0.0, until_s: .inf, offset: 0.0, amplitude: 0.0, freq_rad_s: 0.0, phase_rad: 0.0}
  disturbance_nm:         # omega(t): chosen (paper gives no profile)
    - {onset_s: 0.0, until_s: .inf, offset: 0.0, amplitude: 0.0, freq_rad_s: 0.0, phase_rad: 0.0}
    - {onset_s: 0.0, until_s: .inf, offset: 0.0, amplitude: 0.0, freq_rad_s: 0.0, phase_rad: 0.0}

observer:                 # prescribed-time descriptor observer, eqs. (31)-(47)
  timebase:               # rho_o of (29)
    tp_s: 1.0             # paper Table 2 (T_p)
    k_rho: 1.0e-10        # paper Table 2 (k_o)
    exponent: 3.0         # paper Table 2 (g_o)
    rho_max: 1000.0       # chosen: clip of rho (design.md)
    after_window: release # chosen: rho released to k_o after T_p
  y_gain: 1.0             # chosen (Y of J = [0; Y])
  l_theta: 60.0           # chosen (L of A_L; Appendix F gives A_L only as a whole)
  l_omega: 1200.0         # chosen
  l_fs: 60.0              # chosen
  l_fa: 0.0               # chosen: actuator-fault injection off (the paper's v3 alone)
  pi_theta: 0.001         # paper Table 2 (Pi = 1e-3)
  pi_omega: 0.001         # paper Table 2 (Pi = 1e-3)
  pi_fs: 0.0              # chosen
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

controller:
  kind: ptftc             # the proposed controller; `ptsurg compare` also runs smc and pid
  ptftc:                  # composite-DNN prescribed-time controller, eqs. (56)-(79)
    timebase:             # rho of (29) for the controller
      tp_s: 1.0           # chosen (Table 2 gives T_p for the observer)
      k_rho: 1.0          # paper Table 2 (k)
      exponent: 3.0       # paper Table 2 (g)
      rho_max: 20.0       # chosen: clip of rho (design.md)
      after_window: hold  # chosen
    a_m:                  # paper eq. (86), A_m, as printed
      - [0, 0, 1, 0, 0, 0]
      - [0, 0, 0, 1, 0, 0]
      - [-18.27, -3.44e-16, -11.68, -7.03e-16, -10, -4.19]
      - [-3.69e-16, -18.27, -1.58, -11.68, -3.29e-16, -10]
      - [1, 0, 0, 0, 0, 0]
      - [0, 1, 0, 0, 0, 0]
    a_r:                  # paper Appendix F, A_r, as printed
      - [0, 0, 1, 0, 0, 0]
      - [0, 0, 0, 1, 0, 0]
      - [-6.3333, -5.4499e-16, -4.76094, 2.6892e-16, -3.1622, -3.5162e-16]
      - [-7.3949e-17, -6.3333, -7.7151e-17, -4.7609, 6.7525e-18, -3.1622]
      - [1, 0, 0, 0, 0, 0]
      - [0, 1, 0, 0, 0, 0]
    k_i: 1.0              # paper Table 2 (K_I)
    pt_form: linear       # chosen: -rho K_r z as printed in (77)
    reference_model: setpoint  # chosen (docs/control-design.md)
    dnn:                  # paper 4.1: hidden layers 7, 8, 9; tanh, tanh, logistic, linear output
      layers: [7, 7, 8, 9, 2]  # paper 4.1 (input: z (6) + bias; output: 2 joints)
      activations: [tanh, tanh, logistic, linear]  # paper 4.1
      init_weight_scale: 0.1   # chosen
      seed: 1234               # chosen (fixed)
      gamma: 1.0               # paper Table 2 (Gamma_theta_j)
      sigma: 1.0               # paper Table 2 (sigma_theta_j)
    m_gain:               # paper Appendix F (script M)
      - [-0.3373, -0.3444]
      - [-0.3444, -0.3381]
    k_delta: 1.0          # paper Table 2 (K_Delta)
    gamma_delta: 1.0      # paper Table 2 (Gamma_Delta)
    sigma_delta: 1.0      # paper Table 2 (sigma_Delta)
    alpha6: 1.0           # paper Table 2 (alpha_6)
    delta_min: 1.0e-6     # chosen: guard of (78) at |Delta| -> 0
    nominal_feedforward: true  # chosen
    compensate_actuator_fault: true  # chosen: subtract the observer's f_a estimate from u
  smc:                    # baseline: boundary-layer sliding mode (stands in for [38])
    lambda: 4.0           # chosen
    eta: 30.0             # chosen
    phi: 0.5              # chosen
    velocity_cutoff_hz: 20.0  # chosen
    nominal_feedforward: true # chosen
  pid:                    # baseline: PID with filtered derivative and anti-windup
    kp: 20.0              # chosen
    ki: 20.0              # chosen
    kd: 0.5               # chosen
    velocity_cutoff_hz: 20.0  # chosen
    nominal_feedforward: true # chosen

metrics:
  settling_fraction: 0.02     # chosen: 2 % band
  settling_floor_rad: 0.005   # chosen
  recovery_band_rad: 0.02     # chosen
  transient_s: 1.0            # chosen
  pt_error_bound_rad: 0.02    # chosen
