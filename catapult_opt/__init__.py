"""catapult_opt: design optimisation of reeved UAV bungee catapults."""
