"""Running nodes: all in one process in lockstep with the physics, or each on a real bus."""
