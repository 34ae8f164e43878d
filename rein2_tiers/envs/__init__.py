"""Environments: the outer env (one parent), the factory (the whole hierarchy), batched inner envs."""
