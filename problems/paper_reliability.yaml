# The paper's example (catapult-opt reliability paper_reliability): how often does
# its launch meet the requirements when the inputs scatter? The design is the
# paper's, which releases at 30.11 m/s against the 30.00 m/s needed in calm air.
# Units: SI, except elevation (degrees) and accelerations (g).
name: paper example, reliability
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
uncertainty:               # each in the key's own unit
  cords.force_scale: {uniform: [0.95, 1.05]}                 # cords +-5 %: cold, aged, batch
  uav.mass: {truncated_normal: [175.0, 3.0, 165.0, 185.0]}   # kg: payload and fuel
  environment.headwind: {normal: [0.0, 1.5]}                 # m/s along the launch
