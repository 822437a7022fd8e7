# The paper's example under both fidelities (catapult-opt compare paper_vs_full).
# The paper's inputs, plus what its full model needs; the masses are estimates
# in the paper's own terms (assumption 3: "the summable mass of 20 kg" of
# slider, rope and pulleys; assumption 2: "~200 kg for twenty bungees of
# 30 mm"), the thrust decay a fixed-pitch propeller's.
name: paper example, paper vs full model
fidelity: full
corrections:               # every correction on (the default); see the README
  rope_geometry: true
  hysteresis: true
  rope_friction: true
  mirror: true
  thrust_decay: true
  effective_mass: true
  atmosphere: true
uav:
  mass: 175.0              # kg
  thrust: 250.0            # N, T0 at rest
  thrust_zero_speed: 60.0  # m/s, v_S of eq. (20): T = T0 (1 - |v|/v_S); estimate
  drag_coefficient: 0.4
  lift_coefficient: 0.05
  reference_area: 2.9      # m^2
  stall_speed: 26.087      # m/s; 1.15 * v_stall = 30 m/s
catapult:
  trolley_mass: 20.0       # kg
  elevation: 15.0          # deg
  friction: 0.1
  pulley_offset: 0.25      # m, d
  brake_force: 4000.0      # N
  release_position: -0.6737  # m
  slider_mass: 10.0        # kg, estimate
  travelling_pulley_mass: 4.0      # kg, estimate
  travelling_pulley_inertia: 0.02  # kg m^2 (a 4 kg disc of 0.1 m radius)
  travelling_pulley_radius: 0.1    # m
  fixed_pulley_inertia: 0.02       # kg m^2, pulley (9)
  fixed_pulley_radius: 0.1         # m
  rope_mass: 3.0           # kg, the running rope (about 10 m of 8 mm steel rope)
cords:
  count: 20
  free_length: 5.0         # m
  stretch: 0.8             # 80 % at the start
  curve: paper-d30
  mass: 200.0              # kg, the paper's guess for twenty 30 mm cords
  pre_stretch: 0.0         # cords at their free length at position (1)
environment:
  altitude: 0.0            # m, ISA sea level (1.2250 kg/m^3, the paper's rho)
requirements:
  max_acceleration: 10.0   # g
  stall_margin: 1.15
optimise:                  # used by the comparison's launch-mass search
  objective: maximise uav.mass
  variables:
    uav.mass: {min: 50.0, max: 400.0}    # kg
  intervals: {power_stroke: 12, inertial_run: 16, braking: 4}
simulation:
  # the slider's dead centre at pulley (9) makes an acceleration spike a few ms
  # wide; a 0.2 ms output grid resolves its peak to well under 0.1 %
  step: 2.0e-4             # s
