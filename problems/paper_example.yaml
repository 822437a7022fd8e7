# The numerical example of the paper: twenty Ø30 mm cords launch 175 kg.
# Units: SI, except elevation (degrees) and accelerations (g).
name: paper example
fidelity: paper
uav:
  mass: 175.0              # kg
  thrust: 250.0            # N, constant (assumption 7)
  drag_coefficient: 0.4    # C_x
  lift_coefficient: 0.05   # C_z
  reference_area: 2.9      # m^2
  stall_speed: 26.087      # m/s; 1.15 * v_stall = 30 m/s
catapult:
  trolley_mass: 20.0       # kg
  elevation: 15.0          # deg
  friction: 0.1            # mu
  pulley_offset: 0.25      # m, d
  brake_force: 4000.0      # N, F_BR
  release_position: -0.6737  # m, past position (1)
cords:
  count: 20
  free_length: 5.0         # m, b0
  stretch: 0.8             # 80 % of b0 at the start: x0 = 8 m
  curve: paper-d30
environment:
  air_density: 1.225       # kg/m^3
requirements:
  max_acceleration: 10.0   # g
  stall_margin: 1.15
