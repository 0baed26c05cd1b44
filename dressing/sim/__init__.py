"""The simulated world: pybullet scene, Baxter, the simulated user, the garment."""
