# simulation
