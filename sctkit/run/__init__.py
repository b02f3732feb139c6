"""What a run is, apart from the plant: success checks, the simulated person's measures, the
stream model. No MuJoCo here: these read the plant through small protocols."""
