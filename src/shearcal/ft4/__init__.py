"""FT4 shear-cell simulation: geometry, phases and analysis (torque and local methods)."""
