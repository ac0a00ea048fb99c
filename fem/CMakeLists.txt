# fem/: Q8 finite-strain FEM; never sees a particle.
