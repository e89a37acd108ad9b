# sim/: the ODE simulator.
