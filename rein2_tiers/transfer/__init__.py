"""Prepared agents for tasks never seen: a top conditioned on each child's task.

``context``: what the top observes of a task (descriptor or probe); ``vec``: one outer env per
task seen through its context; ``build``: the YAML config and the live parts; ``train``: training
the top and zero-shot generation; ``race``: steps on a new task to a confirmed solver.
"""
