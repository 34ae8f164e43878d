# The paper's proposed "factory", three tiers deep:
#
#   top (PPO) ──> cartpole_meta (PPO)  ──> cartpole (DQN, CartPole-v1)
#             ├─> acrobot_meta  (A2C)  ──> acrobot  (DQN, Acrobot-v1)
#             └─> mountaincar_meta (PPO) ──> mountaincar (DQN, MountainCar-v0)
#
# Every middle node is a meta-learner that generates one DQN (the paper's two-tier REIN-2,
# three times) and is itself an agent of the factory (trainable: true): it learns from its
# own reward with its own algorithm, while the top node learns to write part of each middle
# node's network. Training is round-robin (train.block_steps meta-steps per agent in turn).
#
# This factory mixes algorithms and unrelated tasks under round-robin training, and its tiers do not
# learn at these budgets (docs/record/factory.md says why). configs/factory_cartpole.yaml is the factory
# that learns: a family of CartPole tasks, every agent learning at every step.
#
# Cost: one factory meta-step scores every leaf once on N = evaluation.episodes episodes,
# i.e. at most 10 x (500 + 500 + 200) = 12,000 inner-env steps; `rein2 validate` prints it.
name: three_tier_factory
seed: 0
hierarchy:
  nodes:
    # -- tier 2: the top meta-learner ----------------------------------------------------
    - id: top
      learner:
        algo: ppo
        # SB3's default [64, 64] MLP. n_steps = block_steps, so every block is one PPO
        # rollout (learn() always finishes whole rollouts). gamma 0.9: the outer state is
        # the last change of weights, so an action barely shapes rewards far ahead.
        kwargs: {n_steps: 16, batch_size: 16, n_epochs: 4, learning_rate: 3.0e-4, gamma: 0.9}
      outer:
        # One factory episode = 16 meta-steps (the top node is the only root, so its
        # horizon is the factory's).
        horizon: 16
        # Its children are meta-learners: their scores are their rewards, which are already
        # normalised (normalize: true below), so the top's mean compares like with like.
        # normalize here would be a no-op: only leaves have (random, solved) references.
        aggregate: mean
        normalize: false
        # The top nudges the middle networks around their initial values instead of
        # replacing them: weight = initial + 0.1 * action. Absolute values in [-1, 1] would
        # swamp PPO's small (gain 0.01) output layer and saturate every generated DQN weight.
        action_mode: offset
        action_scale: 0.1

    # -- tier 1: one meta-learner per inner task ------------------------------------------
    # All three: the tuned two-tier meta-learner settings (offset weights, the default;
    # lr 3e-3, gamma 0, log_std_init -0.5, as in configs/cartpole_ppo_dqn.yaml) and normalize: true, so
    # each reward is (score - random) / (solved - random) with the built-in references
    # (CartPole 22/475, Acrobot -500/-100, MountainCar -200/-110): 0 = random, 1 = solved.
    # horizon only matters if a node is scored on its own (rein2 validate's "if nested").
    - id: cartpole_meta
      learner:
        algo: ppo
        kwargs: {n_steps: 16, batch_size: 16, n_epochs: 10, learning_rate: 3.0e-3, gamma: 0.0,
                 policy_kwargs: {log_std_init: -0.5}}
      trainable: true
      outer: {horizon: 16, normalize: true}
    - id: acrobot_meta
      learner:
        # A2C for contrast (the paper uses both); n_steps 8 divides block_steps.
        algo: a2c
        kwargs: {n_steps: 8, learning_rate: 3.0e-3, gamma: 0.0, policy_kwargs: {log_std_init: -0.5}}
      trainable: true
      outer: {horizon: 16, normalize: true}
    - id: mountaincar_meta
      learner:
        algo: ppo
        kwargs: {n_steps: 16, batch_size: 16, n_epochs: 10, learning_rate: 3.0e-3, gamma: 0.0,
                 policy_kwargs: {log_std_init: -0.5}}
      trainable: true
      outer: {horizon: 16, normalize: true}

    # -- tier 0: the inner DQNs (never trained by gradient; generated, then scored) -------
    # SB3's default DQN Q-net [64, 64]: 4,610 / 4,803 / 4,547 weights; 1 % of them written.
    - {id: cartpole, learner: {algo: dqn}, env: CartPole-v1}
    - {id: acrobot, learner: {algo: dqn}, env: Acrobot-v1}
    - {id: mountaincar, learner: {algo: dqn}, env: MountainCar-v0}
  edges:
    # top -> middle: output_first writes the last tensors of each middle actor first (its
    # output bias, then output weights): the top's handle on "which DQN weights the middle
    # generates", leaving the hidden layers to the middle node's own gradient. 1 % ~ 100
    # weights per middle node, ~300 actions for the top.
    - {parent: top, child: cartpole_meta, strategy: {name: output_first, fraction: 0.01}}
    - {parent: top, child: acrobot_meta, strategy: {name: output_first, fraction: 0.01}}
    - {parent: top, child: mountaincar_meta, strategy: {name: output_first, fraction: 0.01}}
    # middle -> leaf: the paper's RBV, a fixed random 1 % of the Q-net (~46 weights).
    - {parent: cartpole_meta, child: cartpole, strategy: {name: random, fraction: 0.01}}
    - {parent: acrobot_meta, child: acrobot, strategy: {name: random, fraction: 0.01}}
    - {parent: mountaincar_meta, child: mountaincar, strategy: {name: random, fraction: 0.01}}
evaluation:
  backend: vector          # the default: all episodes of a meta-step as one batch
  episodes: 10             # N, the paper's: greedy episodes per generated agent
  recheck_episodes: 20     # fresh episodes that confirm a new best agent
  final_episodes: 100      # fresh episodes that score each exported prepared agent
train:
  # A short default budget: 256 meta-steps = 16 factory episodes; with 4 agents and 16-step
  # blocks each agent trains 4 blocks (64 of its own meta-steps). Raise it for real results.
  meta_steps: 256
  block_steps: 16
  checkpoint_every: 64
  log_formats: [stdout, csv, tensorboard]
