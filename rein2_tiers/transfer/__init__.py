"""Prepared agents for tasks never seen: a top conditioned on each child's task.

The top is an ordinary config trained by ``rein2 train`` (its meta-learner's ``context``); here:
``build``: the race's view of that config, the live parts and zero-shot generation; ``race``: steps
on a new task to a confirmed solver; ``adapt``: screened candidates after a failed zero-shot;
``top_file``: a top as plain files (and the bundled tops); ``generate``: ``rein2 generate``, a
prepared agent for a new task; ``commands``: its verbs. ``context``, ``families`` and ``vec`` are
the old import paths of ``inner.context``, ``inner.families`` and ``envs.context_vec``.
"""
