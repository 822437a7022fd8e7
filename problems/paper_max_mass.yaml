# The paper's hardware as built (20 cords, 4000 N brake, release at -0.6737 m):
# the heaviest UAV it launches at 1.15 v_stall under 10 g.
name: paper example, heaviest UAV
fidelity: paper
uav:
  mass: 175.0              # kg (first guess)
  thrust: 250.0            # N
  drag_coefficient: 0.4
  lift_coefficient: 0.05
  reference_area: 2.9      # m^2
  stall_speed: 26.087      # m/s
catapult:
  trolley_mass: 20.0       # kg
  elevation: 15.0          # deg
  friction: 0.1
  pulley_offset: 0.25      # m
  brake_force: 4000.0      # N (first guess)
  release_position: -0.6737  # m (first guess)
cords:
  count: 20                # first guess
  free_length: 5.0         # m
  stretch: 0.8
  curve: paper-d30
environment:
  air_density: 1.225       # kg/m^3
requirements:
  max_acceleration: 10.0   # g
  stall_margin: 1.15
optimise:
  objective: maximise uav.mass
  variables:
    uav.mass: {min: 50.0, max: 400.0}                    # kg
