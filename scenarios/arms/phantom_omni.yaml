# Phantom Omni 3-DOF arm: every constant of the arm model, with where it comes from.
#
# The paper (Wan, Pan, Chen, section IV.A) takes its dynamic parameters from its reference [14],
# whose text could not be retrieved. These are the documented stand-in values of
# docs/model.md section 3: the closed-form structure and published masses/inertias of
# Cavusoglu, Feygin and Tendick, "A critical study of the mechanical and electrical properties of
# the PHANToM haptic interface" (Presence, 2002) and its companion report "Kinematics and dynamics
# of Phantom model 1.5 haptic interface", with the Phantom Omni's link lengths. To use [14]'s real
# values, change the numbers here: nothing in the code holds them.

kinematics:
  # Phantom Omni link lengths (upper arm, forearm). Frame: z up, reaching along +y, origin at
  # the tip in the home pose q = 0 (docs/model.md section 3).
  l1_m: 0.135
  l2_m: 0.135

dynamics:
  # Cavusoglu et al. 2002 (Phantom 1.5 masses, inertias and offsets). The constants are
  # consistent only as a set: Ibe* and Idf* are about the joint axis, Ia* and Ic* about their
  # own centres of mass.
  l3_m: 0.0325
  l5_m: -0.0368
  l6_m: 0.0527
  mass_a_kg: 0.0202
  mass_c_kg: 0.0249
  mass_be_kg: 0.2359
  mass_df_kg: 0.1906
  inertia_kg_m2:
    a_xx: 0.4864e-4
    a_yy: 0.001843e-4
    a_zz: 0.4864e-4
    c_xx: 0.959e-4
    c_yy: 0.959e-4
    c_zz: 0.0051e-4
    be_xx: 11.09e-4
    be_yy: 10.06e-4
    be_zz: 0.591e-4
    df_xx: 7.11e-4
    df_yy: 0.629e-4
    df_zz: 6.246e-4
    base_yy: 11.87e-4
  gravity_m_s2: 9.81      # standard gravity, acting along -z of every frame

friction:
  # Paper section IV.A: tau_fv = [0.002, 0.01, 0.01] .* qdot, tau_fc = [0.02, 0.02, 0.002] .* sgn(qdot).
  # The paper prints magnitudes; the model makes friction oppose motion.
  viscous_n_m_s_rad: [0.002, 0.01, 0.01]
  coulomb_n_m: [0.02, 0.02, 0.002]

# Paper section IV.A: |tau|_max = [0.30, 0.29, 0.20] N m.
torque_limits_n_m: [0.30, 0.29, 0.20]

# Paper section IV.A: the plant is simulated with 0.8 M, 0.8 C and 0.8 G; the controllers use
# the nominal model.
plant_model_error_scale: 0.8

# det J = l1 l2 R cos(q2 - q3) [m^3]; along the paper's task it stays above 2.4e-3 (docs/model.md
# section 3: smallest singular value >= 0.099 m). Below this the task-space dynamics are refused
# and the controller falls back to gravity compensation. Chosen three orders of magnitude below
# the task's minimum: a numerical guard, not a tuning knob.
min_jacobian_determinant_m3: 1.0e-6

# The device's mechanical stops on the relative elbow angle q3 - q2 (docs/model.md section 3: about
# [-0.81, 1.25] rad). A waypoint whose grasp needs an elbow outside is outside the workspace.
elbow_relative_range_rad: [-0.81, 1.25]
