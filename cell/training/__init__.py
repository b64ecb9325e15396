"""Training jobs of the cell's learned models (``pickcell train-affordance``, ``pickcell train-push``)."""

from cell.training.affordance import train_affordance_command
from cell.training.push import train_push_command

__all__ = ["train_affordance_command", "train_push_command"]
