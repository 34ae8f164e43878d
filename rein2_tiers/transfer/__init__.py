"""Prepared agents for tasks never seen: a top conditioned on each child's task.

``context``: what the top observes of a task (descriptor or probe); ``vec``: one outer env per
task seen through its context; ``build``: the YAML config and the live parts; ``train``: training
the top and zero-shot generation; ``race``: steps on a new task to a confirmed solver; ``adapt``:
screened candidates after a failed zero-shot; ``top_file``: a top as plain files (and the bundled
tops); ``generate``: ``rein2 generate``, a prepared agent for a new task; ``commands``: its verbs.
"""
