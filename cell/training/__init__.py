"""Training jobs of the cell's learned models: the push Q-network (:mod:`cell.training.push_trainer`,
with its collectors :mod:`cell.training.collectors`) and the affordance ConvNet
(:mod:`cell.training.affordance`).  The commands are ``cell.commands.train``."""
