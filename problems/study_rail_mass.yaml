# The shortest rail against the UAV's mass for the paper's hardware: at most 20
# cords and a 4000 N brake, the release point free, 1.15 v_stall under 10 g.
# catapult-opt sweep study_rail_mass --plots out
name: shortest rail of the paper's hardware
fidelity: paper
uav:
  mass: 175.0              # kg (swept)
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
  objective: minimise rail_length
  variables:
    cords.count: {min: 1, max: 20}
    catapult.brake_force: {min: 0.0, max: 4000.0}        # N
    catapult.release_position: {min: -3.0, max: -0.5}    # m
sweep:
  vary:
    uav.mass: "60:180:25"  # kg, 5 kg steps
  plot: {x: uav.mass, y: objective, series: null}
