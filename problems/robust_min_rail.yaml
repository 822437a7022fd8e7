# One catapult for every day: the paper's catapult sized for a lighter UAV (120 kg)
# so that it launches with cords 5 % stiffer (a cold morning) or 5 % softer (aged or
# hot cords) and in a 1 m/s tailwind, all under 10 g at 1.15 v_stall of airspeed.
# The rail must take the longest of these launches, so the objective is the worst
# scenario's rail.  catapult-opt optimise robust_min_rail
name: robust shortest rail, 120 kg UAV
fidelity: paper
uav:
  mass: 120.0              # kg
  thrust: 250.0            # N
  drag_coefficient: 0.4
  lift_coefficient: 0.05
  reference_area: 2.9      # m^2
  stall_speed: 26.087      # m/s; 1.15 v_stall = 30 m/s of airspeed
catapult:
  trolley_mass: 20.0       # kg
  elevation: 15.0          # deg
  friction: 0.1
  pulley_offset: 0.25      # m
  brake_force: 4000.0      # N (first guess)
  release_position: -0.6737  # m (first guess)
cords:
  count: 15                # first guess
  free_length: 5.0         # m
  stretch: 0.8             # first guess
  curve: paper-d30
environment:
  air_density: 1.225       # kg/m^3
requirements:
  max_acceleration: 10.0   # g
  stall_margin: 1.15
optimise:
  objective: minimise rail_length
  scenario_objective: worst          # the rail must take the longest launch
  variables:
    cords.count: {min: 1, max: 20}
    catapult.brake_force: {min: 0.0, max: 4000.0}        # N
    catapult.release_position: {min: -3.0, max: -0.5}    # m
    cords.stretch: {min: 0.5, max: 0.8}                  # fraction of b0
scenarios:                 # each overrides the problem above; that is the 'nominal' one
  cold: {cords.force_scale: 1.05}       # rubber is stiffer in the cold
  aged: {cords.force_scale: 0.95}       # aged or hot cords are softer
  tailwind: {environment.headwind: -1.0}  # m/s: 1 m/s of wind from behind
uncertainty:               # how the inputs scatter in service (catapult-opt reliability)
  cords.force_scale: {uniform: [0.95, 1.05]}     # cold to aged, and batch to batch
  environment.headwind: {normal: [0.0, 0.5]}     # m/s: the wind along the rail on launch days
