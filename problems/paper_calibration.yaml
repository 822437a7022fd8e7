# Calibration of the paper's catapult from two launch records (catapult-opt calibrate
# paper_calibration). The records are synthetic: made by calibration/make_records.py
# with the project's simulator from the true values friction 0.12, cord force scale
# 0.95 and drag coefficient 0.5, plus the noise stated in each file; the values below
# (the paper's) are the fit's first guess.
name: paper catapult, calibrated
fidelity: paper
uav:
  mass: 175.0              # kg; each run sets its own
  thrust: 250.0            # N
  drag_coefficient: 0.4    # C_x, fitted
  lift_coefficient: 0.05   # C_z
  reference_area: 2.9      # m^2
  stall_speed: 26.087      # m/s
catapult:
  trolley_mass: 20.0       # kg
  elevation: 15.0          # deg
  friction: 0.1            # mu, fitted
  pulley_offset: 0.25      # m
  brake_force: 4000.0      # N
  release_position: -0.6737  # m
cords:
  count: 20
  free_length: 5.0         # m
  stretch: 0.8
  curve: paper-d30
  force_scale: 1.0         # fitted
environment:
  air_density: 1.225       # kg/m^3
calibrate:
  parameters:              # the keys to fit, in their own units, with bounds
    catapult.friction: {min: 0.0, max: 0.3}
    cords.force_scale: {min: 0.5, max: 1.5}
    uav.drag_coefficient: {min: 0.0, max: 2.0}
  runs:                    # each record (relative to this file) and its run's own values
    calibration/run_175kg.csv: {uav.mass: 175.0}
    calibration/run_120kg.csv: {uav.mass: 120.0}
