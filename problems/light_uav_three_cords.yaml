# A 40 kg UAV on a small catapult: at most three light cords (0.39 of the paper's
# Ø30 cord's force, 2.6 m long), 10 g, 1.15 v_stall = 23.3 m/s.  No design can
# launch it; catapult-opt optimise light_uav_three_cords says what to change.
name: 40 kg UAV on three light cords
fidelity: paper
uav:
  mass: 40.0               # kg
  thrust: 250.0            # N
  drag_coefficient: 0.4
  lift_coefficient: 0.05
  reference_area: 2.9      # m^2
  stall_speed: 20.26       # m/s; 1.15 v_stall = 23.3 m/s
catapult:
  trolley_mass: 20.0       # kg
  elevation: 15.0          # deg
  friction: 0.1
  pulley_offset: 0.2       # m
  brake_force: 4000.0      # N (first guess)
  release_position: -0.6737  # m (first guess)
cords:
  count: 3
  free_length: 2.6         # m
  stretch: 0.8
  curve: paper-d30
  force_scale: 0.39        # a lighter cord than the paper's Ø30
requirements:
  max_acceleration: 10.0   # g
  stall_margin: 1.15
optimise:
  objective: minimise rail_length
  variables:
    cords.count: {min: 1, max: 3}
    catapult.brake_force: {min: 0.0, max: 4000.0}        # N
    catapult.release_position: {min: -3.0, max: -0.5}    # m
