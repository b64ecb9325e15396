"""Push policies of the active exploration (Deng et al. 2019): the local patch around p_M, the
8 x 32 x 32 push action space, the Q-network of 8 parallel tiny U-Nets, the random and DQN
policies, the reward, and the environment-independent DQN learner.

Modules: :mod:`.patch` (observation), :mod:`.actions` (action space and push geometry),
:mod:`.qnet` (network and weight files), :mod:`.policies` (what the cell calls),
:mod:`.reward` (the reward: did Φ rise), :mod:`.replay` (replay buffer), :mod:`.dqn` (learner,
checkpoints).
"""
