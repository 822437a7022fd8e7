# The rail's elevation (the paper's range, 7-20 deg) against the heaviest UAV
# the paper's catapult (20 cords, 4000 N brake) launches at 1.15 v_stall under 10 g.
# catapult-opt sweep study_elevation --plots out
name: elevation and launch mass of the paper's catapult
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
  elevation: 15.0          # deg (swept)
  friction: 0.1
  pulley_offset: 0.25      # m
  brake_force: 4000.0      # N
  release_position: -0.6737  # m
cords:
  count: 20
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
    uav.mass: {min: 5.0, max: 2000.0}   # kg
sweep:
  vary:
    catapult.elevation: "7:20:27"   # deg, 0.5 deg steps
