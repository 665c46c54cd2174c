"""USV kinematic model (3-DOF, paper Eq. 13-15)."""
