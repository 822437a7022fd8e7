# The launch envelope of the paper's catapult (8 m power stroke, 4000 N brake,
# release at -0.6737 m): the heaviest UAV it launches under 10 g against the
# release speed required, stall_margin * v_stall = 20-40 m/s, for 8, 12, 16 and
# 20 cords.  v_stall runs from 20/1.15 to 40/1.15 m/s in 41 steps (0.5 m/s of
# required speed).  catapult-opt sweep study_envelope --plots out
name: launch envelope of the paper's catapult
fidelity: paper
uav:
  mass: 175.0              # kg (first guess)
  thrust: 250.0            # N
  drag_coefficient: 0.4
  lift_coefficient: 0.05
  reference_area: 2.9      # m^2
  stall_speed: 26.087      # m/s (swept)
catapult:
  trolley_mass: 20.0       # kg
  elevation: 15.0          # deg
  friction: 0.1
  pulley_offset: 0.25      # m
  brake_force: 4000.0      # N
  release_position: -0.6737  # m
cords:
  count: 20                # swept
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
    uav.mass: {min: 5.0, max: 2000.0}   # kg; wide, so only the requirements bind
sweep:
  vary:                    # ranges are quoted: YAML would read 1:30:00 as a number
    cords.count: [8, 12, 16, 20]
    uav.stall_speed: "17.391304347826086:34.78260869565217:41"   # m/s
  plot: {x: required_release_speed, y: objective, series: cords.count}
